#include "nodes/compositor/display_kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "nodes/compositor/tests/compose_reference.hpp"
#include "nodes/compositor/tests/compose_whole_rows.hpp"

namespace holo::compositor {
namespace {

TEST(ToneMap, OperatorsAreMonotoneAndBounded) {
    for (ToneOperator op : {ToneOperator::kAces, ToneOperator::kReinhard, ToneOperator::kClamp}) {
        float prev = -1.0f;
        for (float x = 0.0f; x < 20.0f; x += 0.05f) {
            float y = tone_map(glm::vec3(x), 1.0f, op).g;
            EXPECT_GE(y, prev);
            EXPECT_LE(y, 1.0f);
            prev = y;
        }
        EXPECT_NEAR(tone_map(glm::vec3(0.0f), 1.0f, op).r, 0.0f, 1e-6f);
    }
    EXPECT_NEAR(tone_map(glm::vec3(1.0f), 1.0f, ToneOperator::kReinhard).r, 0.5f, 1e-6f);
    EXPECT_NEAR(tone_map(glm::vec3(0.5f), 2.0f, ToneOperator::kReinhard).r, 0.5f, 1e-6f);
    EXPECT_NEAR(tone_map(glm::vec3(0.3f), 1.0f, ToneOperator::kClamp).r, 0.3f, 1e-6f);
    // ACES fit at 0.18 (mid grey) is about 0.27 (Narkowicz 2015).
    EXPECT_NEAR(tone_map(glm::vec3(0.18f), 1.0f, ToneOperator::kAces).r, 0.267f, 0.01f);
    EXPECT_EQ(encode_srgb8(1.0f), 255);
    EXPECT_EQ(encode_srgb8(0.0f), 0);
    EXPECT_EQ(encode_srgb8(0.2158605f), 128);  // sRGB 128/255 is linear 0.21586
}

// Independent model of the glass: a visitor at side k looks at face k (apex down at the display
// centre, 45 degrees); returns where the ray through view direction offsets (er right, eu up)
// lands on the display plane z = 0, in world xy.
glm::dvec2 landing(int side, double er, double eu) {
    double a = side * 3.14159265358979 / 2;
    glm::dvec3 s(std::cos(a), std::sin(a), 0), z(0, 0, 1);
    glm::dvec3 r = glm::cross(-s, z);
    glm::dvec3 eye = s * 3.0 + z * 0.15;
    glm::dvec3 d = glm::normalize(-s + er * r + eu * z);
    // Face plane: {p : dot(p, s) = p.z}, i.e. dot(p, n) = 0 with n = (s - z) / sqrt 2.
    glm::dvec3 n = glm::normalize(s - z);
    double t = -glm::dot(eye, n) / glm::dot(d, n);
    glm::dvec3 p = eye + d * t;
    glm::dvec3 refl = d - 2.0 * glm::dot(d, n) * n;
    double t2 = -p.z / refl.z;
    glm::dvec3 q = p + refl * t2;
    return {q.x, q.y};
}

TEST(Layout, GlassTransformFollowsTheReflectedRays) {
    for (int k = 0; k < 4; ++k) {
        glm::dvec2 o = landing(k, 0, 0), right = landing(k, 0.01, 0) - o, up = landing(k, 0, 0.01) - o;
        // Lands on side k's half of the display.
        double a = k * 3.14159265358979 / 2;
        EXPECT_GT(o.x * std::cos(a) + o.y * std::sin(a), 0.0) << k;
        IMat2 m = glass_transform(k);
        // World xy -> canvas (x, -y). View right is +x, view up is -y.
        glm::dvec2 canvas_right(right.x, -right.y), canvas_up(up.x, -up.y);
        glm::dvec2 mr(m[0]), mu(-glm::dvec2(m[1]));
        EXPECT_GT(glm::dot(glm::normalize(canvas_right), mr), 0.999) << "side " << k;
        EXPECT_GT(glm::dot(glm::normalize(canvas_up), mu), 0.999) << "side " << k;
        EXPECT_EQ(m[0][0] * m[1][1] - m[1][0] * m[0][1], -1) << "a mirror, side " << k;
    }
}

TEST(Layout, ViewTransformRotatesCounterClockwiseAndMirrors) {
    IMat2 r90 = view_transform(90, false);
    EXPECT_EQ(r90 * glm::ivec2(1, 0), glm::ivec2(0, -1));  // right -> up on the canvas
    EXPECT_EQ(r90 * glm::ivec2(0, 1), glm::ivec2(1, 0));   // down -> right
    EXPECT_EQ(view_transform(0, true) * glm::ivec2(1, 0), glm::ivec2(-1, 0));
    EXPECT_EQ(view_transform(180, false) * glm::ivec2(1, 2), glm::ivec2(-1, -2));
    EXPECT_EQ(view_transform(-90, false), view_transform(270, false));
}

TEST(Layout, CrossLayoutPlacesEveryViewOnItsSideWithoutOverlap) {
    Layout l = cross_layout(64, 64);
    ASSERT_EQ(l.width, 192);
    std::set<std::pair<int, int>> used;
    for (int k = 0; k < 4; ++k) {
        glm::dvec2 sum(0.0);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                glm::ivec2 c = canvas_pixel(l, k, x, y);
                ASSERT_GE(c.x, 0);
                ASSERT_LT(c.x, l.width);
                ASSERT_GE(c.y, 0);
                ASSERT_LT(c.y, l.height);
                EXPECT_TRUE(used.insert({c.x, c.y}).second) << "overlap at view " << k;
                sum += glm::dvec2(c);
            }
        glm::dvec2 mean = sum / 4096.0 - glm::dvec2(95.5);
        double a = k * 3.14159265358979 / 2;
        EXPECT_NEAR(mean.x, 64 * std::cos(a), 1e-9) << k;
        EXPECT_NEAR(mean.y, -64 * std::sin(a), 1e-9) << k;
        // The top row of the view (the object's top) lies further out than the bottom row.
        glm::dvec2 top(canvas_pixel(l, k, 32, 0)), bottom(canvas_pixel(l, k, 32, 63));
        glm::dvec2 out(std::cos(a), -std::sin(a));
        EXPECT_GT(glm::dot(top - bottom, out), 60.0) << k;
    }
}

TEST(Layout, ComposeWritesTheToneMappedPixelWhereTheLayoutSays) {
    Layout l = cross_layout(8, 8);
    std::vector<glm::vec3> v[4];
    const glm::vec3* ptrs[4];
    for (int k = 0; k < 4; ++k) {
        v[k].assign(64, glm::vec3(0.0f));
        v[k][size_t(1 * 8 + 2)] = glm::vec3(1.0f, 0.5f, 0.25f * float(k));  // pixel (2, 1)
        ptrs[k] = v[k].data();
    }
    std::vector<uint8_t> canvas(size_t(l.width) * l.height * 4, 7);
    compose(l, ptrs, 1.0f, ToneOperator::kClamp, canvas.data(), size_t(l.width) * 4);
    int lit = 0;
    for (size_t i = 0; i < canvas.size(); i += 4) {
        EXPECT_EQ(canvas[i + 3], 255);
        if (canvas[i] > 0) ++lit;
    }
    EXPECT_EQ(lit, 4);
    for (int k = 0; k < 4; ++k) {
        glm::ivec2 c = canvas_pixel(l, k, 2, 1);
        const uint8_t* p = &canvas[(size_t(c.y) * l.width + c.x) * 4];
        EXPECT_EQ(p[0], 255);
        EXPECT_EQ(p[1], encode_srgb8(0.5f));
        EXPECT_EQ(p[2], encode_srgb8(0.25f * float(k)));
    }
}

TEST(Layout, ComposeWithoutClearingRewritesOnlyTheViews) {
    Layout l = cross_layout(8, 8);
    std::vector<glm::vec3> v[4];
    const glm::vec3* ptrs[4];
    for (int k = 0; k < 4; ++k) {
        v[k].assign(64, glm::vec3(0.2f));
        ptrs[k] = v[k].data();
    }
    std::vector<uint8_t> cleared(size_t(l.width) * l.height * 4, 7);
    compose(l, ptrs, 1.0f, ToneOperator::kClamp, cleared.data(), size_t(l.width) * 4);
    // Scribble over everything, then compose new views without clearing: the view pixels are the
    // new tone-mapped values, every other byte keeps the scribble.
    for (int k = 0; k < 4; ++k) v[k].assign(64, glm::vec3(0.8f));
    std::vector<uint8_t> canvas(cleared.size(), 9);
    compose(l, ptrs, 1.0f, ToneOperator::kClamp, canvas.data(), size_t(l.width) * 4, false);
    std::vector<bool> in_view(size_t(l.width) * l.height, false);
    for (int k = 0; k < 4; ++k)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                glm::ivec2 c = canvas_pixel(l, k, x, y);
                in_view[size_t(c.y) * l.width + c.x] = true;
            }
    int views = 0;
    for (size_t i = 0; i < in_view.size(); ++i) {
        const uint8_t* p = &canvas[i * 4];
        if (in_view[i]) {
            ++views;
            EXPECT_EQ(p[0], encode_srgb8(0.8f)) << i;
            EXPECT_EQ(p[3], 9) << "alpha is the background's, not rewritten";
        } else {
            EXPECT_EQ(p[0], 9) << i;
            EXPECT_EQ(p[3], 9) << i;
        }
    }
    EXPECT_EQ(views, 4 * 64);
    // After a clear, composing without clearing gives exactly what a clearing compose gives.
    compose(l, ptrs, 1.0f, ToneOperator::kClamp, cleared.data(), size_t(l.width) * 4, false);
    std::vector<uint8_t> full(cleared.size(), 3);
    compose(l, ptrs, 1.0f, ToneOperator::kClamp, full.data(), size_t(l.width) * 4);
    EXPECT_EQ(cleared, full);
}

TEST(Layout, FourMonitorStripAppliesEachMonitorsTransform) {
    std::array<IMat2, 4> t{view_transform(0, false), view_transform(0, true),
                                view_transform(180, false), view_transform(90, true)};
    Layout l = four_monitor_layout(16, 16, t);
    EXPECT_EQ(l.width, 64);
    EXPECT_EQ(l.height, 16);
    EXPECT_EQ(canvas_pixel(l, 0, 0, 0), glm::ivec2(0, 0));
    EXPECT_EQ(canvas_pixel(l, 1, 0, 0), glm::ivec2(16 + 15, 0));   // mirrored
    EXPECT_EQ(canvas_pixel(l, 2, 0, 0), glm::ivec2(32 + 15, 15));  // upside down
    // Mirror then 90 CCW: (x, y) -> (-x, y) -> (y, x): the view's top-left stays top-left.
    EXPECT_EQ(canvas_pixel(l, 3, 0, 0), glm::ivec2(48, 0));
    EXPECT_EQ(canvas_pixel(l, 3, 5, 0), glm::ivec2(48, 5));
}

// compose() walks each view by rows of the canvas and tone-maps a band of rows at a time;
// it must write exactly the bytes of the per-pixel reference, for every operator,
// exposure and layout, clipped views, odd sizes and awkward floats (negative, -0, denormal, 1e15;
// not above ~1e19, where ACES overflows to inf / inf and the reference indexes its table with NaN).
TEST(Layout, ComposeEqualsThePerPixelReferenceByteForByte) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.2f, 2.0f);
    const float specials[] = {0.0f, -0.0f, 1e-40f, -1e-40f, 1e15f, -1e30f, 0.999f, 1.0f, 4.0f, 1e-6f};
    struct Case {
        Layout l;
        const char* name;
    };
    std::array<IMat2, 4> mons = {view_transform(0, true), view_transform(90, false), view_transform(180, true),
                                 view_transform(270, true)};
    const Case cases[] = {
        {cross_layout(64, 64), "cross 64"},
        {cross_layout(37, 23), "cross 37x23"},
        {cross_layout(40, 40, 100, 30), "cross clipped by a small canvas"},
        {cross_layout(33, 70, 0, 20), "cross overlapping views"},
        {four_monitor_layout(31, 17, mons), "four monitors, rotated and mirrored"},
    };
    for (const Case& c : cases) {
        const Layout& l = c.l;
        std::vector<std::vector<glm::vec3>> views(4, std::vector<glm::vec3>(size_t(l.view_width) * l.view_height));
        size_t n = 0;
        for (auto& v : views)
            for (auto& p : v)
                for (int ch = 0; ch < 3; ++ch) p[ch] = (++n % 7 == 0) ? specials[n % std::size(specials)] : u(rng);
        const glm::vec3* ptrs[4] = {views[0].data(), nullptr, views[2].data(), views[3].data()};
        const glm::vec3* all[4] = {views[0].data(), views[1].data(), views[2].data(), views[3].data()};
        const size_t stride = size_t(l.width) * 4 + 8;  // rows padded: stride is honoured
        for (ToneOperator op : {ToneOperator::kAces, ToneOperator::kReinhard, ToneOperator::kClamp})
            for (float exposure : {1.0f, 0.37f, 3.0f})
                for (bool clear : {true, false})
                    for (const glm::vec3* const* set : {ptrs, all}) {
                        std::vector<uint8_t> a(stride * l.height, 7), b(stride * l.height, 7), s(b);
                        reference::compose(l, std::span(set, 4), exposure, op, a.data(), stride, clear);
                        compose(l, std::span(set, 4), exposure, op, b.data(), stride, clear);
                        compose(l, std::span(set, 4), exposure, op, s.data(), stride, clear, false);
                        ASSERT_EQ(a, b) << c.name << " op " << int(op) << " exposure " << exposure << " clear "
                                        << clear;
                        ASSERT_EQ(a, s) << c.name << " op " << int(op) << " exposure " << exposure << " clear "
                                        << clear << " (SSE2 rows)";
                    }
    }
}

// Views as the tracer writes them: most pixels +0.0 (not covered by the object), rows entirely
// zero, spans of radiance with zero pixels inside and at either end of a row, -0.0 and denormals
// (not zero bytes) among the zeros. compose() tone-maps only each row's non-zero span; the canvas
// equals the per-pixel reference and the kernel that tone-maps every pixel, byte for byte.
TEST(Layout, ComposeOfMostlyZeroViewsEqualsTheReferenceByteForByte) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-0.2f, 2.0f);
    std::array<IMat2, 4> mons = {view_transform(0, true), view_transform(90, false), view_transform(180, true),
                                 view_transform(270, true)};
    const Layout layouts[] = {cross_layout(64, 64), cross_layout(37, 23), cross_layout(40, 40, 100, 30),
                              four_monitor_layout(31, 17, mons), cross_layout(1, 1)};
    for (const Layout& l : layouts) {
        const int w = l.view_width, h = l.view_height;
        std::vector<std::vector<glm::vec3>> views(4, std::vector<glm::vec3>(size_t(w) * h, glm::vec3(0.0f)));
        for (size_t k = 0; k < 4; ++k) {
            auto& v = views[k];
            for (int y = 0; y < h; ++y) {
                if (y % 5 == 1) continue;  // a zero row
                // A span [a, b] of radiance, some zero pixels and channels inside it.
                const int a = int(rng() % unsigned(w)), b = std::min(w - 1, a + int(rng() % unsigned(w)));
                for (int x = a; x <= b; ++x) {
                    glm::vec3& p = v[size_t(y) * w + size_t(x)];
                    const unsigned r = rng() % 9;
                    p = r == 0 ? glm::vec3(0.0f) : r == 1 ? glm::vec3(0.0f, u(rng), 0.0f) : glm::vec3(u(rng), u(rng), u(rng));
                }
                if (y % 7 == 3) v[size_t(y) * w + size_t(w - 1)] = glm::vec3(-0.0f, 0.0f, 0.0f);  // last pixel, -0
                if (y % 11 == 4) v[size_t(y) * w] = glm::vec3(0.0f, 0.0f, 1e-40f);               // first, denormal
            }
        }
        const glm::vec3* all[4] = {views[0].data(), views[1].data(), views[2].data(), views[3].data()};
        const size_t stride = size_t(l.width) * 4 + 4;
        for (ToneOperator op : {ToneOperator::kAces, ToneOperator::kReinhard, ToneOperator::kClamp})
            for (float exposure : {1.0f, 0.37f})
                for (bool clear : {true, false}) {
                    std::vector<uint8_t> a(stride * l.height, 7), b(a), s(a), r(a);
                    reference::compose(l, std::span(all, 4), exposure, op, a.data(), stride, clear);
                    compose(l, std::span(all, 4), exposure, op, b.data(), stride, clear);
                    compose(l, std::span(all, 4), exposure, op, s.data(), stride, clear, false);
                    whole_rows::compose(l, std::span(all, 4), exposure, op, r.data(), stride, clear);
                    ASSERT_EQ(a, b) << l.view_width << "x" << l.view_height << " op " << int(op) << " exposure "
                                    << exposure << " clear " << clear;
                    ASSERT_EQ(a, s) << l.view_width << "x" << l.view_height << " (SSE2 rows)";
                    ASSERT_EQ(a, r) << l.view_width << "x" << l.view_height << " (whole rows)";
                }
    }
}

// compose() with CanvasSpans over a run of frames into one canvas: every frame's canvas equals the
// reference composed into a canvas of its own over the same frames (views whose spans grow, shrink,
// move, vanish and come back, a view missing in some frames, an exposure change, a clear), on
// cross, clipped, overlapping and four-monitor layouts, on both row paths.
TEST(Layout, ComposeWithSpansOverFramesEqualsTheReferenceByteForByte) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.2f, 2.0f);
    std::array<IMat2, 4> mons = {view_transform(0, true), view_transform(90, false), view_transform(180, true),
                                 view_transform(270, true)};
    const Layout layouts[] = {cross_layout(64, 64), cross_layout(37, 23), cross_layout(40, 40, 100, 30),
                              cross_layout(33, 70, 0, 20), four_monitor_layout(31, 17, mons)};
    for (const Layout& l : layouts)
        for (bool avx2 : {true, false}) {
            const int w = l.view_width, h = l.view_height;
            const size_t stride = size_t(l.width) * 4 + 4;
            std::vector<uint8_t> a(stride * l.height, 7), b(a);
            CanvasSpans spans;
            for (int frame = 0; frame < 24; ++frame) {
                std::vector<std::vector<glm::vec3>> views(4, std::vector<glm::vec3>(size_t(w) * h, glm::vec3(0.0f)));
                for (size_t k = 0; k < 4; ++k)
                    for (int y = 0; y < h; ++y) {
                        if (rng() % 4 == 0) continue;  // a zero row
                        const int c = int(rng() % unsigned(w)), r = int(rng() % unsigned(w / 2 + 1));
                        for (int x = std::max(0, c - r); x <= std::min(w - 1, c + r); ++x)
                            views[k][size_t(y) * w + size_t(x)] =
                                rng() % 6 == 0 ? glm::vec3(0.0f) : glm::vec3(u(rng), u(rng), u(rng));
                    }
                const glm::vec3* ptrs[4] = {views[0].data(), frame % 5 == 2 ? nullptr : views[1].data(), views[2].data(),
                                            views[3].data()};
                const float exposure = frame >= 16 && frame < 19 ? 0.5f : 1.0f;
                const bool clear = frame == 0 || frame == 10;
                reference::compose(l, std::span(ptrs, 4), exposure, ToneOperator::kAces, a.data(), stride, clear);
                compose(l, std::span(ptrs, 4), 0, exposure, ToneOperator::kAces, b.data(), stride, clear, &spans, avx2);
                ASSERT_EQ(a, b) << w << "x" << h << " canvas " << l.width << " frame " << frame << " avx2 " << avx2;
            }
        }
}

// A NaN or infinite radiance has no tone-mapped value (ACES of infinity is NaN): such a pixel is
// black, its neighbours unaffected (the reference indexed its table with a NaN).
TEST(Layout, ComposeDrawsNanAndInfinityBlack) {
    Layout l = cross_layout(8, 8);
    std::vector<glm::vec3> v(64, glm::vec3(0.5f));
    v[9] = glm::vec3(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 0.5f);
    const glm::vec3* ptrs[4] = {v.data(), nullptr, nullptr, nullptr};
    std::vector<uint8_t> canvas(size_t(l.width) * l.height * 4);
    compose(l, ptrs, 1.0f, ToneOperator::kAces, canvas.data(), size_t(l.width) * 4);
    auto px = [&](int x, int y) {
        glm::ivec2 c = canvas_pixel(l, 0, x, y);
        return &canvas[(size_t(c.y) * l.width + c.x) * 4];
    };
    EXPECT_EQ(px(1, 1)[0], 0);
    EXPECT_EQ(px(1, 1)[1], 0);
    EXPECT_EQ(px(1, 1)[2], px(0, 0)[2]);
    EXPECT_GT(px(0, 0)[0], 100);
    EXPECT_EQ(px(2, 1)[0], px(0, 0)[0]);
}

}  // namespace
}  // namespace holo::compositor
