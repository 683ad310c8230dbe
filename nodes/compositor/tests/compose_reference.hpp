#pragma once
// compose() one pixel at a time (one canvas_pixel() and one tone_map() call per view pixel),
// kept as the reference the faster compose() must equal byte for byte (display_kernels_test) and
// as the baseline of bench_compositor.

#include <array>
#include <cstring>
#include <span>

#include "nodes/compositor/display_kernels.hpp"

namespace holo::compositor::reference {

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
    for (int k = 0; k < 4 && k < int(views.size()); ++k) {
        const glm::vec3* v = views[size_t(k)];
        if (!v) continue;
        for (int y = 0; y < l.view_height; ++y)
            for (int x = 0; x < l.view_width; ++x) {
                glm::ivec2 c = canvas_pixel(l, k, x, y);
                if (c.x < 0 || c.y < 0 || c.x >= l.width || c.y >= l.height) continue;
                glm::vec3 t = tone_map(v[size_t(y) * size_t(l.view_width) + size_t(x)], exposure, op);
                uint8_t* p = canvas + size_t(c.y) * stride + size_t(c.x) * 4;
                p[0] = lut[size_t(t.r * 4096.0f + 0.5f)];
                p[1] = lut[size_t(t.g * 4096.0f + 0.5f)];
                p[2] = lut[size_t(t.b * 4096.0f + 0.5f)];
            }
    }
}

}  // namespace holo::compositor::reference
