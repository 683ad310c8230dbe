#include "nodes/compositor/display_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace holo::compositor {

glm::vec3 tone_map(const glm::vec3& hdr, float exposure, ToneOperator op) {
    glm::vec3 x = glm::max(hdr * exposure, glm::vec3(0.0f));
    switch (op) {
        case ToneOperator::kAces:
            // Narkowicz 2015 fit of the ACES filmic curve.
            x = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
            break;
        case ToneOperator::kReinhard:
            x = x / (glm::vec3(1.0f) + x);
            break;
        case ToneOperator::kClamp:
            break;
    }
    return glm::clamp(x, glm::vec3(0.0f), glm::vec3(1.0f));
}

uint8_t encode_srgb8(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return uint8_t(std::lround(s * 255.0f));
}

IMat2 view_transform(int rotation_deg, bool mirror_x) {
    // Columns are the images of the view's x (right) and y (down) axes on the canvas (x right,
    // y down). Counter-clockwise on screen: right -> up, i.e. (1, 0) -> (0, -1).
    int q = ((rotation_deg / 90) % 4 + 4) % 4;
    IMat2 r(1);
    for (int i = 0; i < q; ++i) r = IMat2(glm::ivec2(0, -1), glm::ivec2(1, 0)) * r;
    IMat2 mir = mirror_x ? IMat2(glm::ivec2(-1, 0), glm::ivec2(0, 1)) : IMat2(1);
    return r * mir;
}

IMat2 glass_transform(int side) {
    static constexpr int kCos[4] = {1, 0, -1, 0};
    static constexpr int kSin[4] = {0, 1, 0, -1};
    glm::ivec2 s(kCos[side & 3], kSin[side & 3]);  // outward, world xy
    glm::ivec2 r(-s.y, s.x);                       // (-s) x z
    // View right (+x) -> r; view down (+y) -> -s. World (wx, wy) -> canvas (wx, -wy).
    return IMat2(glm::ivec2(r.x, -r.y), glm::ivec2(-s.x, s.y));
}

Layout cross_layout(int view_w, int view_h, int canvas_px, int distance_px) {
    Layout l;
    l.view_width = view_w;
    l.view_height = view_h;
    int big = std::max(view_w, view_h);
    l.width = l.height = canvas_px > 0 ? canvas_px : 3 * big;
    int d = distance_px > 0 ? distance_px : big;
    static constexpr int kCos[4] = {1, 0, -1, 0};
    static constexpr int kSin[4] = {0, 1, 0, -1};
    for (int k = 0; k < 4; ++k) {
        l.views[size_t(k)].m = glass_transform(k);
        l.views[size_t(k)].centre_px = glm::ivec2(l.width / 2 + kCos[k] * d, l.height / 2 - kSin[k] * d);
    }
    return l;
}

Layout four_monitor_layout(int view_w, int view_h, const std::array<IMat2, 4>& transforms) {
    Layout l;
    l.view_width = view_w;
    l.view_height = view_h;
    int big = std::max(view_w, view_h);
    l.width = 4 * big;
    l.height = big;
    for (int k = 0; k < 4; ++k) {
        l.views[size_t(k)].m = transforms[size_t(k)];
        l.views[size_t(k)].centre_px = glm::ivec2(k * big + big / 2, big / 2);
    }
    return l;
}

glm::ivec2 canvas_pixel(const Layout& l, int view, int x, int y) {
    // Doubled coordinates keep pixel centres integral: a centre sits at 2i + 1.
    glm::ivec2 d2(2 * x + 1 - l.view_width, 2 * y + 1 - l.view_height);
    glm::ivec2 c2 = l.views[size_t(view)].m * d2 + 2 * l.views[size_t(view)].centre_px;
    return glm::ivec2((c2.x - 1) >> 1, (c2.y - 1) >> 1);
}

namespace {

// One channel of tone_map(), the same float operations in the same order as its glm::vec3 form
// (glm's max and clamp are these ternaries per component), so compose() stays byte-identical
// to tone_map() per pixel while the compiler can vectorise it over a row.
template <ToneOperator Op>
inline float tone_channel(float hdr, float exposure) {
    float x = glm::max(hdr * exposure, 0.0f);
    if constexpr (Op == ToneOperator::kAces)
        x = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
    else if constexpr (Op == ToneOperator::kReinhard)
        x = x / (1.0f + x);
    return glm::clamp(x, 0.0f, 1.0f);
}

// Tone-maps one view row (3 * n floats) into sRGB-table indices 0..4096. A NaN (from a NaN or
// infinite radiance) has no index; it gets 0 (black).
template <ToneOperator Op>
void tone_row(const float* in, int n, float exposure, int32_t* idx) {
    for (int i = 0; i < n; ++i) {
        float f = tone_channel<Op>(in[i], exposure) * 4096.0f + 0.5f;
        f = f == f ? f : 0.0f;
        idx[i] = int32_t(f);
    }
}

// The same loop compiled for AVX2 (eight lanes; no FMA, so every operation rounds as in the SSE2
// build), chosen at run time where the CPU has it.
template <ToneOperator Op>
__attribute__((target("avx2"))) void tone_row_avx2(const float* in, int n, float exposure, int32_t* idx) {
    for (int i = 0; i < n; ++i) {
        float f = tone_channel<Op>(in[i], exposure) * 4096.0f + 0.5f;
        f = f == f ? f : 0.0f;
        idx[i] = int32_t(f);
    }
}

// View rows are tone-mapped a band of kBand rows at a time into packed RGB pixels (R in the low
// byte), then written out so that consecutive writes are neighbours on the canvas: for the views
// the glass rotates by 90 degrees a view row is a canvas column, and writing it pixel by pixel
// touched one cache line per pixel, rows 6 KB apart. The clipping to the canvas is worked out once
// per canvas run, not per pixel, and a pixel is one 32-bit read-modify-write that keeps the
// canvas's alpha byte.
constexpr int kBand = 32;

inline void put_rgb(uint8_t* p, uint32_t rgb) {
    uint32_t old;
    std::memcpy(&old, p, 4);
    old = (old & 0xff000000u) | rgb;
    std::memcpy(p, &old, 4);
}

// The indices i in [0, n) for which start + i * step lies in [0, limit); step is -1, 0 or 1.
inline void clip_run(int start, int step, int n, int limit, int& i0, int& i1) {
    i0 = 0;
    i1 = n;
    if (step > 0) {
        i0 = std::max(0, -start);
        i1 = std::min(n, limit - start);
    } else if (step < 0) {
        i0 = std::max(0, start - limit + 1);
        i1 = std::min(n, start + 1);
    } else if (start < 0 || start >= limit) {
        i1 = 0;
    }
    if (i1 < i0) i1 = i0;
}

// The first and last pixel of a row of n RGB float pixels whose twelve bytes are not all zero
// (lo > hi: none). The tracer leaves every pixel the object does not cover at +0.0 in all three
// channels, most of a view; those pixels all tone-map to the value of a zero pixel, so only the
// span between these two is tone-mapped (-0.0 and denormals are not zero bytes: they go through
// the tone map as before). Eight bytes are tested at a time from either end.
inline void nonzero_span(const float* in, int n, int& lo, int& hi) {
    const auto* b = reinterpret_cast<const uint8_t*>(in);
    const size_t bytes = size_t(n) * 12;
    size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
        uint64_t v;
        std::memcpy(&v, b + i, 8);
        if (v) break;
    }
    while (i < bytes && b[i] == 0) ++i;
    if (i == bytes) {
        lo = 0;
        hi = -1;
        return;
    }
    size_t j = bytes;  // one past the last non-zero byte
    for (; j >= i + 8; j -= 8) {
        uint64_t v;
        std::memcpy(&v, b + j - 8, 8);
        if (v) break;
    }
    while (j > i && b[j - 1] == 0) --j;
    lo = int(i / 12);
    hi = int((j - 1) / 12);
}

template <ToneOperator Op>
void compose_views(const Layout& l, std::span<const glm::vec3* const> views, size_t view_stride, float exposure,
                   uint8_t* canvas, size_t stride, const std::array<uint8_t, 4097>& lut, bool allow_avx2,
                   CanvasSpans* spans, bool known) {
    static const bool cpu_avx2 = __builtin_cpu_supports("avx2");
    const bool avx2 = cpu_avx2 && allow_avx2;
    const int w = l.view_width;
    std::vector<int32_t> idx(size_t(w) * 3);
    std::vector<uint32_t> band(size_t(w) * kBand);
    // The packed pixel of a zero radiance, through the same row kernel as every other pixel.
    uint32_t zero_px;
    {
        const float zero[3] = {0.0f, 0.0f, 0.0f};
        int32_t q[3];
        if (avx2)
            tone_row_avx2<Op>(zero, 3, exposure, q);
        else
            tone_row<Op>(zero, 3, exposure, q);
        zero_px = uint32_t(lut[size_t(q[0])]) | uint32_t(lut[size_t(q[1])]) << 8 | uint32_t(lut[size_t(q[2])]) << 16;
    }
    // Per band row: the view pixels that must be written to the canvas (inclusive; empty: lo > hi).
    std::array<int, kBand> wlo{}, whi{};
    for (int k = 0; k < 4 && k < int(views.size()); ++k) {
        const auto* v = reinterpret_cast<const uint8_t*>(views[size_t(k)]);
        int32_t* slo = spans ? &spans->lo[size_t(k) * size_t(l.view_height)] : nullptr;
        int32_t* shi = spans ? &spans->hi[size_t(k) * size_t(l.view_height)] : nullptr;
        if (!v) {
            // Nothing written: the next compose into this canvas cannot assume anything here.
            if (spans)
                for (int y = 0; y < l.view_height; ++y) slo[y] = 0, shi[y] = w - 1;
            continue;
        }
        // canvas_pixel() is affine in (x, y): m is a signed permutation and the doubled
        // coordinates move by even steps, so one step in x or y moves the canvas pixel by a
        // column of m exactly.
        const glm::ivec2 c00 = canvas_pixel(l, k, 0, 0);
        const glm::ivec2 dx = l.views[size_t(k)].m[0], dy = l.views[size_t(k)].m[1];
        for (int y0 = 0; y0 < l.view_height; y0 += kBand) {
            const int rows = std::min(kBand, l.view_height - y0);
            const glm::ivec2 c0 = c00 + y0 * dy;
            // Rows of the band that land on the canvas at all (a clipped view skips the others).
            int r0, r1;
            if (dx.y == 0)
                clip_run(c0.y, dy.y, rows, l.height, r0, r1);
            else
                clip_run(c0.x, dy.x, rows, l.width, r0, r1);
            // The band's union of the rows' write ranges, for the rotated views' column order.
            int blo = w, bhi = -1, rlo = r1, rhi = r0 - 1;
            for (int r = 0; r < rows; ++r) {
                const float* in = reinterpret_cast<const float*>(v + size_t(y0 + r) * view_stride);
                int lo, hi;
                nonzero_span(in, w, lo, hi);
                // Outside the span the previous compose left (when known) the canvas already holds
                // the zero pixel; inside it, or everywhere when unknown, it is written.
                int plo = 0, phi = w - 1;
                if (known) plo = slo[y0 + r], phi = shi[y0 + r];
                if (spans) slo[y0 + r] = lo, shi[y0 + r] = hi;
                if (r < r0 || r >= r1) continue;
                const bool has_new = lo <= hi, has_old = plo <= phi;
                wlo[size_t(r)] = !has_old ? lo : !has_new ? plo : std::min(lo, plo);
                whi[size_t(r)] = !has_old ? hi : !has_new ? phi : std::max(hi, phi);
                if (wlo[size_t(r)] > whi[size_t(r)]) continue;
                blo = std::min(blo, wlo[size_t(r)]);
                bhi = std::max(bhi, whi[size_t(r)]);
                rlo = std::min(rlo, r);
                rhi = std::max(rhi, r);
                uint32_t* o = &band[size_t(r) * size_t(w)];
                if (hi < lo) {
                    std::fill(o + wlo[size_t(r)], o + whi[size_t(r)] + 1, zero_px);
                    continue;
                }
                const int n = hi - lo + 1;
                if (avx2)
                    tone_row_avx2<Op>(in + 3 * size_t(lo), 3 * n, exposure, idx.data());
                else
                    tone_row<Op>(in + 3 * size_t(lo), 3 * n, exposure, idx.data());
                std::fill(o + wlo[size_t(r)], o + lo, zero_px);
                const int32_t* q = idx.data();
                for (int x = lo; x <= hi; ++x, q += 3)
                    o[x] = uint32_t(lut[size_t(q[0])]) | uint32_t(lut[size_t(q[1])]) << 8 |
                           uint32_t(lut[size_t(q[2])]) << 16;
                if (whi[size_t(r)] > hi) std::fill(o + hi + 1, o + whi[size_t(r)] + 1, zero_px);
            }
            if (rlo > rhi) continue;  // nothing of this band to write
            if (dx.y == 0) {
                // View rows run along canvas rows.
                int x0, x1;
                clip_run(c0.x, dx.x, w, l.width, x0, x1);
                for (int r = rlo; r <= rhi; ++r) {
                    const int a = std::max(x0, wlo[size_t(r)]), b = std::min(x1, whi[size_t(r)] + 1);
                    if (a >= b) continue;
                    const glm::ivec2 c = c0 + r * dy;
                    uint8_t* row = canvas + size_t(c.y) * stride;
                    const uint32_t* px = &band[size_t(r) * size_t(w)];
                    for (int x = a; x < b; ++x) put_rgb(row + size_t(c.x + x * dx.x) * 4, px[x]);
                }
            } else {
                // View columns run along canvas rows; each band row is written over its own range
                // only (band[] holds this frame's pixels there alone).
                int x0, x1;
                clip_run(c0.y, dx.y, w, l.height, x0, x1);
                x0 = std::max(x0, blo);
                x1 = std::min(x1, bhi + 1);
                for (int x = x0; x < x1; ++x) {
                    uint8_t* row = canvas + size_t(c0.y + x * dx.y) * stride;
                    for (int r = rlo; r <= rhi; ++r)
                        if (x >= wlo[size_t(r)] && x <= whi[size_t(r)])
                            put_rgb(row + size_t(c0.x + r * dy.x) * 4, band[size_t(r) * size_t(w) + size_t(x)]);
                }
            }
        }
    }
}

}  // namespace

namespace {

// Whether two views' regions on the canvas share a pixel: then a later view overwrites an earlier
// one, and skipping its unchanged pixels would leave the earlier view's new pixels in its place.
bool views_overlap(const Layout& l) {
    glm::ivec2 lo[4], hi[4];
    for (int k = 0; k < 4; ++k) {
        const glm::ivec2 a = canvas_pixel(l, k, 0, 0), b = canvas_pixel(l, k, l.view_width - 1, l.view_height - 1);
        lo[k] = glm::min(a, b);
        hi[k] = glm::max(a, b);
    }
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
            if (lo[i].x <= hi[j].x && lo[j].x <= hi[i].x && lo[i].y <= hi[j].y && lo[j].y <= hi[i].y) return true;
    return false;
}

}  // namespace

void compose(const Layout& l, std::span<const glm::vec3* const> views, size_t view_stride, float exposure,
             ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background, CanvasSpans* spans,
             bool allow_avx2) {
    if (clear_background) {
        const uint32_t black = 0xff000000u;  // RGBA 0, 0, 0, 255 in memory order
        for (int y = 0; y < l.height; ++y) {
            uint8_t* row = canvas + size_t(y) * stride;
            for (int x = 0; x < l.width; ++x) std::memcpy(row + size_t(x) * 4, &black, 4);
        }
    }
    if (view_stride == 0) view_stride = size_t(l.view_width) * sizeof(glm::vec3);
    // What the canvas holds from the previous compose into it: usable when that one had the same
    // view size, exposure (bit for bit) and operator and nothing cleared the canvas since.
    bool known = false;
    if (spans) {
        const size_t n = 4 * size_t(std::max(l.view_height, 0));
        known = spans->valid && !clear_background && spans->view_width == l.view_width &&
                spans->view_height == l.view_height && spans->op == op &&
                std::memcmp(&spans->exposure, &exposure, sizeof(float)) == 0 && spans->lo.size() == n &&
                !views_overlap(l);
        spans->lo.resize(n);
        spans->hi.resize(n);
        spans->view_width = l.view_width;
        spans->view_height = l.view_height;
        spans->exposure = exposure;
        spans->op = op;
        spans->valid = true;
    }
    // A 4096-entry table of the sRGB curve keeps the per-pixel cost at a lookup.
    static const auto lut = [] {
        std::array<uint8_t, 4097> t{};
        for (int i = 0; i <= 4096; ++i) t[size_t(i)] = encode_srgb8(float(i) / 4096.0f);
        return t;
    }();
    switch (op) {
        case ToneOperator::kAces:
            compose_views<ToneOperator::kAces>(l, views, view_stride, exposure, canvas, stride, lut, allow_avx2, spans, known);
            break;
        case ToneOperator::kReinhard:
            compose_views<ToneOperator::kReinhard>(l, views, view_stride, exposure, canvas, stride, lut, allow_avx2, spans,
                                                   known);
            break;
        case ToneOperator::kClamp:
            compose_views<ToneOperator::kClamp>(l, views, view_stride, exposure, canvas, stride, lut, allow_avx2, spans, known);
            break;
    }
}

void compose(const Layout& l, std::span<const glm::vec3* const> views, size_t view_stride, float exposure,
             ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background, bool allow_avx2) {
    compose(l, views, view_stride, exposure, op, canvas, stride, clear_background, nullptr, allow_avx2);
}

void compose(const Layout& l, std::span<const glm::vec3* const> views, float exposure, ToneOperator op,
             uint8_t* canvas, size_t stride, bool clear_background, bool allow_avx2) {
    compose(l, views, 0, exposure, op, canvas, stride, clear_background, nullptr, allow_avx2);
}

}  // namespace holo::compositor
