#pragma once
// The compose() that the current one replaced (the same bytes), kept as bench_compositor's
// baseline and a second reference of the tests: every view row tone-mapped in full, the pixels
// of zero radiance too (the current kernel tone-maps only the span between a row's first and
// last non-zero pixel and writes the zero pixel's value outside it).

#include <algorithm>
#include <array>
#include <cstring>
#include <span>
#include <vector>

#include "nodes/compositor/display_kernels.hpp"

namespace holo::compositor::whole_rows {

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

template <ToneOperator Op>
void compose_views(const Layout& l, std::span<const glm::vec3* const> views, size_t view_stride, float exposure,
                   uint8_t* canvas, size_t stride, const std::array<uint8_t, 4097>& lut, bool allow_avx2) {
    static const bool cpu_avx2 = __builtin_cpu_supports("avx2");
    const bool avx2 = cpu_avx2 && allow_avx2;
    const int w = l.view_width;
    std::vector<int32_t> idx(size_t(w) * 3);
    std::vector<uint32_t> band(size_t(w) * kBand);
    for (int k = 0; k < 4 && k < int(views.size()); ++k) {
        const auto* v = reinterpret_cast<const uint8_t*>(views[size_t(k)]);
        if (!v) continue;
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
            for (int r = r0; r < r1; ++r) {
                const float* in = reinterpret_cast<const float*>(v + size_t(y0 + r) * view_stride);
                if (avx2)
                    tone_row_avx2<Op>(in, 3 * w, exposure, idx.data());
                else
                    tone_row<Op>(in, 3 * w, exposure, idx.data());
                uint32_t* o = &band[size_t(r) * size_t(w)];
                const int32_t* q = idx.data();
                for (int x = 0; x < w; ++x, q += 3)
                    o[x] = uint32_t(lut[size_t(q[0])]) | uint32_t(lut[size_t(q[1])]) << 8 |
                           uint32_t(lut[size_t(q[2])]) << 16;
            }
            if (dx.y == 0) {
                // View rows run along canvas rows.
                int x0, x1;
                clip_run(c0.x, dx.x, w, l.width, x0, x1);
                for (int r = r0; r < r1; ++r) {
                    const glm::ivec2 c = c0 + r * dy;
                    uint8_t* row = canvas + size_t(c.y) * stride;
                    const uint32_t* px = &band[size_t(r) * size_t(w)];
                    for (int x = x0; x < x1; ++x) put_rgb(row + size_t(c.x + x * dx.x) * 4, px[x]);
                }
            } else {
                // View columns run along canvas rows.
                int x0, x1;
                clip_run(c0.y, dx.y, w, l.height, x0, x1);
                for (int x = x0; x < x1; ++x) {
                    uint8_t* row = canvas + size_t(c0.y + x * dx.y) * stride;
                    for (int r = r0; r < r1; ++r)
                        put_rgb(row + size_t(c0.x + r * dy.x) * 4, band[size_t(r) * size_t(w) + size_t(x)]);
                }
            }
        }
    }
}

}  // namespace

inline void compose_strided(const Layout& l, std::span<const glm::vec3* const> views, size_t view_stride,
                            float exposure, ToneOperator op, uint8_t* canvas, size_t stride, bool clear_background,
                            bool allow_avx2) {
    if (clear_background) {
        const uint32_t black = 0xff000000u;  // RGBA 0, 0, 0, 255 in memory order
        for (int y = 0; y < l.height; ++y) {
            uint8_t* row = canvas + size_t(y) * stride;
            for (int x = 0; x < l.width; ++x) std::memcpy(row + size_t(x) * 4, &black, 4);
        }
    }
    if (view_stride == 0) view_stride = size_t(l.view_width) * sizeof(glm::vec3);
    // A 4096-entry table of the sRGB curve keeps the per-pixel cost at a lookup.
    static const auto lut = [] {
        std::array<uint8_t, 4097> t{};
        for (int i = 0; i <= 4096; ++i) t[size_t(i)] = encode_srgb8(float(i) / 4096.0f);
        return t;
    }();
    switch (op) {
        case ToneOperator::kAces:
            compose_views<ToneOperator::kAces>(l, views, view_stride, exposure, canvas, stride, lut, allow_avx2);
            break;
        case ToneOperator::kReinhard:
            compose_views<ToneOperator::kReinhard>(l, views, view_stride, exposure, canvas, stride, lut, allow_avx2);
            break;
        case ToneOperator::kClamp:
            compose_views<ToneOperator::kClamp>(l, views, view_stride, exposure, canvas, stride, lut, allow_avx2);
            break;
    }
}

inline void compose(const Layout& l, std::span<const glm::vec3* const> views, float exposure, ToneOperator op,
                    uint8_t* canvas, size_t stride, bool clear_background = true, bool allow_avx2 = true) {
    compose_strided(l, views, 0, exposure, op, canvas, stride, clear_background, allow_avx2);
}

}  // namespace holo::compositor::whole_rows
