#include "shared/image/kawase.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "shared/image/tests/kawase_reference.hpp"

namespace holo::image {
namespace {

// Response of layer `level`, read at every source pixel centre, to an impulse at (px, px).
ImageF impulse_response(int level, int size, int px) {
    ImageF img(size, size, 0.0f);
    img.at(px, px) = 1.0f;
    std::vector<ImageF> layers = build_weight_pyramid(img, level + 1);
    ImageF r(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            r.at(x, y) = sample_layer(layers[size_t(level)], level, x + 0.5f, y + 0.5f);
    return r;
}

struct Moments {
    double sum = 0, mx = 0, my = 0, vx = 0, vy = 0;
};
Moments moments(const ImageF& r) {
    Moments m;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            m.sum += r.at(x, y);
            m.mx += r.at(x, y) * x;
            m.my += r.at(x, y) * y;
        }
    m.mx /= m.sum;
    m.my /= m.sum;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            m.vx += r.at(x, y) * (x - m.mx) * (x - m.mx);
            m.vy += r.at(x, y) * (y - m.my) * (y - m.my);
        }
    m.vx /= m.sum;
    m.vy /= m.sum;
    return m;
}

TEST(Kawase, LevelsHaveTheVarianceTheyStandFor) {
    // Averaged over the impulse's phase within a layer pixel (the read is shift-variant).
    for (int level = 1; level <= 5; ++level) {
        double v = 0;
        int n = 1 << level;
        for (int ph = 0; ph < n; ++ph) {
            Moments m = moments(impulse_response(level, 512, 256 + ph));
            EXPECT_NEAR(m.sum, 1.0, 2e-3) << level;
            v += 0.5 * (m.vx + m.vy);
        }
        v /= n;
        EXPECT_NEAR(v, kawase_variance(level), 0.05 * kawase_variance(level)) << level;
    }
}

TEST(Kawase, LevelsApproximateTheGaussianOfThatWidth) {
    // L1 distance between the response and the Gaussian of the layer's nominal sigma (centred on
    // the response's mean). Measured 0.105-0.116 for levels 1-5; the bound leaves a margin.
    for (int level = 1; level <= 5; ++level) {
        ImageF r = impulse_response(level, 512, 256);
        Moments m = moments(r);
        double s2 = kawase_variance(level), gsum = 0, l1 = 0;
        auto g = [&](int x, int y) {
            return std::exp(-((x - m.mx) * (x - m.mx) + (y - m.my) * (y - m.my)) / (2 * s2));
        };
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) gsum += g(x, y);
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) l1 += std::abs(g(x, y) / gsum - r.at(x, y));
        std::printf("level %d sigma %.2f px L1 %.3f\n", level, std::sqrt(s2), l1);
        EXPECT_LT(l1, 0.15) << "level " << level;
    }
}

TEST(Kawase, LayerForSigmaInvertsTheTable) {
    EXPECT_EQ(layer_for_sigma(0.0f, 6), 0.0f);
    for (int l = 1; l < 6; ++l) EXPECT_NEAR(layer_for_sigma(kawase_sigma(l), 6), float(l), 1e-4f);
    EXPECT_EQ(layer_for_sigma(1e6f, 6), 5.0f);
    float prev = -1.0f;
    for (float s = 0.0f; s < 20.0f; s += 0.25f) {
        float l = layer_for_sigma(s, 8);
        EXPECT_GE(l, prev);
        prev = l;
    }
}

TEST(Kawase, PremultipliedPyramidKeepsBackgroundOut) {
    // Foreground red on the left half, bright green background on the right half: the blurred
    // foreground radiance must stay red even where the weight falls off.
    Image3 color(256, 32);
    ImageF mask(256, 32, 0.0f);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 256; ++x) {
            bool fg = x < 128;
            color.at(x, y) = fg ? glm::vec3(1, 0, 0) : glm::vec3(0, 10, 0);
            mask.at(x, y) = fg ? 1.0f : 0.0f;
        }
    ForegroundPyramid p;
    build_foreground_pyramid(color, mask, 5, p);
    ASSERT_EQ(p.levels(), 5);
    FgSample edge = sample_foreground(p, 128.0f, 16.5f, 4.0f);
    EXPECT_GT(edge.weight, 0.05f);
    EXPECT_LT(edge.weight, 0.95f);
    EXPECT_NEAR(edge.radiance.r, 1.0f, 1e-4f);
    EXPECT_NEAR(edge.radiance.g, 0.0f, 1e-4f);
    FgSample inside = sample_foreground(p, 8.5f, 16.5f, 0.0f);
    EXPECT_FLOAT_EQ(inside.weight, 1.0f);
    FgSample outside = sample_foreground(p, 250.5f, 16.5f, 4.0f);
    EXPECT_EQ(outside.weight, 0.0f);
    // The weight pyramid alone (what the merger builds) is the same arithmetic.
    std::vector<ImageF> alone = build_weight_pyramid(mask, 5);
    ASSERT_EQ(alone.size(), 5u);
    EXPECT_EQ(alone[4].px, p.weight[4].px);
}

TEST(Kawase, EmptyMaskGivesZeroWeightEverywhere) {
    Image3 color(16, 16, glm::vec3(1.0f));
    ImageF mask(16, 16, 0.0f);
    ForegroundPyramid p;
    build_foreground_pyramid(color, mask, 4, p);
    EXPECT_EQ(sample_foreground(p, 8, 8, 3.0f).weight, 0.0f);
}


// A mask of the given kind over w x h and a colour image with a value in every pixel (so that a
// background pixel leaking into the premultiplied colour would show).
struct Input {
    Image3 color;
    ImageF mask;
};
Input make_input(int w, int h, int kind, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Input in{Image3(w, h), ImageF(w, h, 0.0f)};
    for (auto& c : in.color.px) c = glm::vec3(u(rng), 4.0f * u(rng), u(rng) * 1e-3f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float& m = in.mask.at(x, y);
            const float nx = (x + 0.5f) / float(w) - 0.45f, ny = (y + 0.5f) / float(h) - 0.55f;
            switch (kind) {
                case 0: m = nx * nx * 9.0f + ny * ny * 2.5f < 0.1f ? 1.0f : 0.0f; break;  // a figure
                case 1: m = x == w - 1 || y == 0 ? 1.0f : 0.0f; break;                    // on the borders
                case 2: m = u(rng) < 0.01f ? u(rng) : 0.0f; break;                        // speckles, fractional
                case 3: m = 1.0f; break;                                                  // full
                case 4: break;                                                            // empty
                case 5: m = (x == w / 3 && y == h / 2) ? 1.0f : 0.0f; break;              // one pixel
                default: m = u(rng) < 0.5f ? 2.0f * u(rng) - 0.5f : 0.0f; break;          // out of [0, 1]
            }
        }
    return in;
}

// The support-box build against the reference (whole image per layer), value for value, for
// masks inside, on the borders, speckled, full, empty, one pixel and out of range, even and odd
// sizes down to one pixel, and one output reused across all of them (stale layers must be
// overwritten).
TEST(Kawase, SupportBoxBuildEqualsTheWholeImageBuild) {
    ForegroundPyramid reused;
    std::vector<ImageF> reused_weight;
    const int sizes[][2] = {{640, 360}, {641, 361}, {97, 33}, {1, 1}, {1, 7}, {6, 1}, {3, 2}};
    int cases = 0;
    for (const auto& sz : sizes)
        for (int kind = 0; kind <= 6; ++kind)
            for (int levels : {1, 3, 6, 8}) {
                const Input in = make_input(sz[0], sz[1], kind, uint32_t(31 * kind + levels));
                ForegroundPyramid ref, fresh;
                reference::build_foreground_pyramid(in.color, in.mask, levels, ref);
                build_foreground_pyramid(in.color, in.mask, levels, fresh);
                build_foreground_pyramid(in.color, in.mask, levels, reused);
                std::vector<ImageF> ref_w = reference::build_weight_pyramid(in.mask, levels);
                build_weight_pyramid(in.mask, levels, reused_weight);
                ASSERT_EQ(fresh.levels(), ref.levels());
                ASSERT_EQ(reused.levels(), ref.levels());
                ASSERT_EQ(reused_weight.size(), ref_w.size());
                for (int l = 0; l < ref.levels(); ++l) {
                    const auto where = ::testing::Message() << sz[0] << "x" << sz[1] << " kind " << kind
                                                            << " levels " << levels << " layer " << l;
                    ASSERT_EQ(fresh.weight[size_t(l)].width, ref.weight[size_t(l)].width) << where;
                    ASSERT_EQ(fresh.weight[size_t(l)].height, ref.weight[size_t(l)].height) << where;
                    EXPECT_TRUE(fresh.weight[size_t(l)].px == ref.weight[size_t(l)].px) << where;
                    EXPECT_TRUE(fresh.color_premul[size_t(l)].px == ref.color_premul[size_t(l)].px) << where;
                    EXPECT_TRUE(reused.weight[size_t(l)].px == ref.weight[size_t(l)].px) << where;
                    EXPECT_TRUE(reused.color_premul[size_t(l)].px == ref.color_premul[size_t(l)].px) << where;
                    EXPECT_EQ(reused_weight[size_t(l)].width, ref_w[size_t(l)].width) << where;
                    EXPECT_TRUE(reused_weight[size_t(l)].px == ref_w[size_t(l)].px) << where;
                }
                ++cases;
            }
    // The comparison has something to compare: the figure's top layer is not all zero.
    const Input fig = make_input(640, 360, 0, 1);
    ForegroundPyramid p;
    build_foreground_pyramid(fig.color, fig.mask, 6, p);
    EXPECT_GT(*std::max_element(p.weight[5].px.begin(), p.weight[5].px.end()), 0.5f);
    EXPECT_EQ(cases, 7 * 7 * 4);
}

}  // namespace
}  // namespace holo::image
