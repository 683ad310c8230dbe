#include "shared/image/kawase.hpp"

#include <algorithm>

namespace holo::image {

float kawase_variance(int level) {
    if (level <= 0) return 0.0f;
    float v = 0.0f;
    for (int j = 1; j <= level; ++j) {
        float s = float(1 << (j - 1));
        v += s * s / 4.0f + 2.0f * s * s;
    }
    float big = float(1 << level);
    return v + (big * big - 1.0f) / 6.0f;  // bilinear read, sampled at unit steps
}

float layer_for_sigma(float sigma_px, int levels) {
    if (levels <= 1 || !(sigma_px > 0.0f)) return 0.0f;
    float prev = 0.0f;
    for (int l = 1; l < levels; ++l) {
        float s = kawase_sigma(l);
        if (sigma_px <= s) return float(l - 1) + (sigma_px - prev) / (s - prev);
        prev = s;
    }
    return float(levels - 1);
}

namespace {

template <typename T>
void pass_rows(const Image<T>& src, Image<T>& dst, int k) {
    const int w = src.width;
    for (int y = 0; y < src.height; ++y) {
        const T* s = &src.px[size_t(y) * size_t(w)];
        T* d = &dst.px[size_t(y) * size_t(w)];
        for (int x = 0; x < w; ++x) {
            int a = std::max(x - k - 1, 0), b = std::max(x - k, 0);
            int c = std::min(x + k, w - 1), e = std::min(x + k + 1, w - 1);
            d[x] = (s[a] + s[b] + s[c] + s[e]) * 0.25f;
        }
    }
}

template <typename T>
void pass_cols(const Image<T>& src, Image<T>& dst, int k) {
    const int w = src.width, h = src.height;
    for (int y = 0; y < h; ++y) {
        const T* a = &src.px[size_t(std::max(y - k - 1, 0)) * size_t(w)];
        const T* b = &src.px[size_t(std::max(y - k, 0)) * size_t(w)];
        const T* c = &src.px[size_t(std::min(y + k, h - 1)) * size_t(w)];
        const T* e = &src.px[size_t(std::min(y + k + 1, h - 1)) * size_t(w)];
        T* d = &dst.px[size_t(y) * size_t(w)];
        for (int x = 0; x < w; ++x) d[x] = (a[x] + b[x] + c[x] + e[x]) * 0.25f;
    }
}

}  // namespace

template <typename T>
void kawase_pass(const Image<T>& src, Image<T>& dst, int k, Image<T>& scratch) {
    if (dst.width != src.width || dst.height != src.height) dst = Image<T>(src.width, src.height);
    if (scratch.width != src.width || scratch.height != src.height)
        scratch = Image<T>(src.width, src.height);
    pass_rows(src, scratch, k);
    pass_cols(scratch, dst, k);
}
template void kawase_pass(const ImageF&, ImageF&, int, ImageF&);
template void kawase_pass(const Image3&, Image3&, int, Image3&);

template <typename T>
Image<T> halve(const Image<T>& s) {
    Image<T> d((s.width + 1) / 2, (s.height + 1) / 2);
    for (int y = 0; y < d.height; ++y) {
        int y0 = 2 * y, y1 = std::min(2 * y + 1, s.height - 1);
        for (int x = 0; x < d.width; ++x) {
            int x0 = 2 * x, x1 = std::min(2 * x + 1, s.width - 1);
            d.at(x, y) = (s.at(x0, y0) + s.at(x1, y0) + s.at(x0, y1) + s.at(x1, y1)) * 0.25f;
        }
    }
    return d;
}
template ImageF halve(const ImageF&);
template Image3 halve(const Image3&);

namespace {
template <typename T>
void build_chain(std::vector<Image<T>>& layers, int levels) {
    Image<T> scratch;
    for (int l = 1; l < levels; ++l) {
        Image<T> half = halve(layers[size_t(l - 1)]);
        kawase_pass(half, layers[size_t(l)], 0, scratch);
    }
}
}  // namespace

void build_foreground_pyramid(const Image3& color_linear, const ImageF& mask, int levels,
                              ForegroundPyramid& out) {
    levels = std::max(levels, 1);
    out.color_premul.resize(size_t(levels));
    out.weight.resize(size_t(levels));
    Image3& c0 = out.color_premul[0];
    ImageF& m0 = out.weight[0];
    c0 = Image3(mask.width, mask.height);
    m0 = ImageF(mask.width, mask.height);
    for (size_t i = 0; i < mask.px.size(); ++i) {
        float m = std::clamp(mask.px[i], 0.0f, 1.0f);
        m0.px[i] = m;
        c0.px[i] = m > 0.0f ? color_linear.px[i] * m : glm::vec3(0.0f);
    }
    build_chain(out.color_premul, levels);
    build_chain(out.weight, levels);
}

std::vector<ImageF> build_weight_pyramid(const ImageF& mask, int levels) {
    std::vector<ImageF> layers(size_t(std::max(levels, 1)));
    layers[0] = mask;
    build_chain(layers, int(layers.size()));
    return layers;
}

FgSample sample_foreground(const ForegroundPyramid& p, float x, float y, float layer) {
    FgSample s;
    if (p.levels() == 0) return s;
    int l0 = std::clamp(int(layer), 0, p.levels() - 1);
    int l1 = std::min(l0 + 1, p.levels() - 1);
    float f = std::clamp(layer - float(l0), 0.0f, 1.0f);
    glm::vec3 c = sample_layer(p.color_premul[size_t(l0)], l0, x, y);
    float wgt = sample_layer(p.weight[size_t(l0)], l0, x, y);
    if (f > 0.0f && l1 != l0) {
        c = c * (1.0f - f) + sample_layer(p.color_premul[size_t(l1)], l1, x, y) * f;
        wgt = wgt * (1.0f - f) + sample_layer(p.weight[size_t(l1)], l1, x, y) * f;
    }
    s.weight = std::clamp(wgt, 0.0f, 1.0f);
    s.radiance = wgt > 1e-6f ? c / wgt : glm::vec3(0.0f);
    return s;
}

}  // namespace holo::image
