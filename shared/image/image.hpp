#pragma once
// A small owning 2-D array for image kernels (the tracer's pyramids, panoramas, framebuffers; the
// merger's mask pyramid). Row-major,
// origin top-left, pixel (x, y) has its centre at (x + 0.5, y + 0.5) in continuous coordinates.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace holo::image {

template <typename T>
struct Image {
    int width = 0;
    int height = 0;
    std::vector<T> px;

    Image() = default;
    Image(int w, int h, T fill = T{}) : width(w), height(h), px(size_t(w) * size_t(h), fill) {}
    T& at(int x, int y) { return px[size_t(y) * size_t(width) + size_t(x)]; }
    const T& at(int x, int y) const { return px[size_t(y) * size_t(width) + size_t(x)]; }
    bool empty() const { return px.empty(); }
};

using ImageF = Image<float>;
using Image3 = Image<glm::vec3>;

namespace detail {
// Bilinear sample at (x, y) with the columns mapped by `col` (clamp or wrap) and rows clamped.
template <typename T, typename ColumnMap>
T sample_bilinear_with(const Image<T>& img, float x, float y, ColumnMap col) {
    float fx = x - 0.5f, fy = y - 0.5f;
    float x0f = std::floor(fx), y0f = std::floor(fy);
    float ax = fx - x0f, ay = fy - y0f;
    int x0 = int(x0f), y0 = int(y0f);
    int xa = col(x0), xb = col(x0 + 1);
    int ya = std::clamp(y0, 0, img.height - 1), yb = std::clamp(y0 + 1, 0, img.height - 1);
    T top = img.at(xa, ya) * (1.0f - ax) + img.at(xb, ya) * ax;
    T bot = img.at(xa, yb) * (1.0f - ax) + img.at(xb, yb) * ax;
    return top * (1.0f - ay) + bot * ay;
}
}  // namespace detail

/// Bilinear sample at continuous coordinates (x, y), clamped to the border.
template <typename T>
T sample_bilinear(const Image<T>& img, float x, float y) {
    return detail::sample_bilinear_with(img, x, y, [w = img.width](int v) { return std::clamp(v, 0, w - 1); });
}

/// Bilinear sample with wrap-around in x (longitude of an equirectangular map), clamp in y.
template <typename T>
T sample_bilinear_wrap_x(const Image<T>& img, float x, float y) {
    return detail::sample_bilinear_with(img, x, y, [w = img.width](int v) {
        v %= w;
        return v < 0 ? v + w : v;
    });
}

/// sRGB transfer function decode of an 8-bit value to linear [0, 1].
inline float srgb_to_linear(uint8_t v) {
    static const auto lut = [] {
        std::vector<float> t(256);
        for (int i = 0; i < 256; ++i) {
            float c = float(i) / 255.0f;
            t[size_t(i)] = c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
        }
        return t;
    }();
    return lut[v];
}

}  // namespace holo::image
