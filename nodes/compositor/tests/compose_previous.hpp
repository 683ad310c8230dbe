#pragma once
// The compose() that the current one replaced (the same bytes), kept as bench_compositor's
// baseline: view rows tone-mapped a band at a time into sRGB bytes, every canvas pixel written
// byte by byte behind a bounds check, views read packed (w * 12 bytes a row).

#include <algorithm>
#include <array>
#include <cstring>
#include <span>
#include <vector>

#include "nodes/compositor/display_kernels.hpp"

namespace holo::compositor::previous {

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
inline void tone_row(const float* in, int n, float exposure, int32_t* idx) {
    for (int i = 0; i < n; ++i) {
        float f = tone_channel<Op>(in[i], exposure) * 4096.0f + 0.5f;
        f = f == f ? f : 0.0f;
        idx[i] = int32_t(f);
    }
}

// The same loop compiled for AVX2 (eight lanes; no FMA, so every operation rounds as in the SSE2
// build), chosen at run time where the CPU has it.
template <ToneOperator Op>
__attribute__((target("avx2"))) inline void tone_row_avx2(const float* in, int n, float exposure, int32_t* idx) {
    for (int i = 0; i < n; ++i) {
        float f = tone_channel<Op>(in[i], exposure) * 4096.0f + 0.5f;
        f = f == f ? f : 0.0f;
        idx[i] = int32_t(f);
    }
}

// View rows are tone-mapped a band of kBand rows at a time into sRGB bytes, then written out so
// that consecutive writes are neighbours on the canvas: for the views the glass rotates by 90
// degrees a view row is a canvas column, and writing it pixel by pixel touched one cache line per
// pixel, rows 6 KB apart (most of compose()'s time).
inline constexpr int kBand = 32;

template <ToneOperator Op>
inline void compose_views(const Layout& l, std::span<const glm::vec3* const> views, float exposure, uint8_t* canvas,
                   size_t stride, const std::array<uint8_t, 4097>& lut, bool allow_avx2) {
    static const bool cpu_avx2 = __builtin_cpu_supports("avx2");
    const bool avx2 = cpu_avx2 && allow_avx2;
    const int w = l.view_width;
    const size_t band_row = size_t(w) * 3;
    std::vector<int32_t> idx(band_row);
    std::vector<uint8_t> band(band_row * kBand);
    auto put = [&](glm::ivec2 c, const uint8_t* rgb) {
        if (c.x < 0 || c.y < 0 || c.x >= l.width || c.y >= l.height) return;
        uint8_t* p = canvas + size_t(c.y) * stride + size_t(c.x) * 4;
        p[0] = rgb[0];
        p[1] = rgb[1];
        p[2] = rgb[2];
    };
    for (int k = 0; k < 4 && k < int(views.size()); ++k) {
        const glm::vec3* v = views[size_t(k)];
        if (!v) continue;
        // canvas_pixel() is affine in (x, y): m is a signed permutation and the doubled
        // coordinates move by even steps, so one step in x or y moves the canvas pixel by a
        // column of m exactly.
        const glm::ivec2 c00 = canvas_pixel(l, k, 0, 0);
        const glm::ivec2 dx = l.views[size_t(k)].m[0], dy = l.views[size_t(k)].m[1];
        for (int y0 = 0; y0 < l.view_height; y0 += kBand) {
            const int rows = std::min(kBand, l.view_height - y0);
            for (int r = 0; r < rows; ++r) {
                if (avx2)
                    tone_row_avx2<Op>(&v[size_t(y0 + r) * size_t(w)].x, 3 * w, exposure, idx.data());
                else
                    tone_row<Op>(&v[size_t(y0 + r) * size_t(w)].x, 3 * w, exposure, idx.data());
                uint8_t* o = &band[size_t(r) * band_row];
                for (size_t i = 0; i < band_row; ++i) o[i] = lut[size_t(idx[i])];
            }
            const glm::ivec2 c0 = c00 + y0 * dy;
            if (dx.y == 0) {
                // View rows run along canvas rows.
                for (int r = 0; r < rows; ++r) {
                    glm::ivec2 c = c0 + r * dy;
                    const uint8_t* rgb = &band[size_t(r) * band_row];
                    for (int x = 0; x < w; ++x, c += dx, rgb += 3) put(c, rgb);
                }
            } else {
                // View columns run along canvas rows.
                for (int x = 0; x < w; ++x) {
                    glm::ivec2 c = c0 + x * dx;
                    for (int r = 0; r < rows; ++r, c += dy) put(c, &band[size_t(r) * band_row + size_t(x) * 3]);
                }
            }
        }
    }
}

inline void compose(const Layout& l, std::span<const glm::vec3* const> views, float exposure, ToneOperator op,
                    uint8_t* canvas, size_t stride, bool clear_background = true) {
    for (int y = 0; clear_background && y < l.height; ++y) {
        uint8_t* row = canvas + size_t(y) * stride;
        std::memset(row, 0, size_t(l.width) * 4);
        for (int x = 0; x < l.width; ++x) row[4 * x + 3] = 255;
    }
    static const auto lut = [] {
        std::array<uint8_t, 4097> t{};
        for (int i = 0; i <= 4096; ++i) t[size_t(i)] = encode_srgb8(float(i) / 4096.0f);
        return t;
    }();
    switch (op) {
        case ToneOperator::kAces: compose_views<ToneOperator::kAces>(l, views, exposure, canvas, stride, lut, true); break;
        case ToneOperator::kReinhard:
            compose_views<ToneOperator::kReinhard>(l, views, exposure, canvas, stride, lut, true);
            break;
        case ToneOperator::kClamp: compose_views<ToneOperator::kClamp>(l, views, exposure, canvas, stride, lut, true); break;
    }
}

}  // namespace holo::compositor::previous
