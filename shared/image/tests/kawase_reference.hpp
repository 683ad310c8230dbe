#pragma once
// The Kawase pyramids as first written (every layer over the whole image, through the public
// halve() and kawase_pass(), new images per layer): the reference that kawase_test compares the
// support-box build with and bench_kawase times it against.

#include <algorithm>
#include <vector>

#include "shared/image/kawase.hpp"

namespace holo::image::reference {

template <typename T>
void build_chain(std::vector<Image<T>>& layers, int levels) {
    Image<T> scratch;
    for (int l = 1; l < levels; ++l) {
        Image<T> half = halve(layers[size_t(l - 1)]);
        kawase_pass(half, layers[size_t(l)], 0, scratch);
    }
}

inline void build_foreground_pyramid(const Image3& color_linear, const ImageF& mask, int levels,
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

inline std::vector<ImageF> build_weight_pyramid(const ImageF& mask, int levels) {
    std::vector<ImageF> layers(size_t(std::max(levels, 1)));
    layers[0] = mask;
    build_chain(layers, int(layers.size()));
    return layers;
}

}  // namespace holo::image::reference
