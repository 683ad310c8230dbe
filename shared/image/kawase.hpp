#pragma once
// Kawase blur pyramids rho_gamma (foreground colour) and rho_g (foreground mask weight), paper
// Section 3.3. Layer 0 is the source image. Layer l halves layer l-1 (2x2 box) and then applies one
// Kawase pass at offset 0: four bilinear taps at (+-0.5, +-0.5), i.e. the [1 2 1] / 4 binomial on
// each axis. The half-resolution chain (the "dual Kawase" arrangement) is chosen over keeping
// every layer at full resolution because a rough lobe reflected 1-2 m away spans tens of camera
// pixels: a full-resolution chain would need ~25 passes to get there, this one needs 6.
//
// Layer l therefore stands for a Gaussian whose variance per axis, in source pixels, is
//   var_l = sum_{j=1..l} (s_j^2 / 4 + 2 s_j^2)   with s_j = 2^(j-1)   (box halving + binomial)
//         + (S_l^2 - 1) / 6                        with S_l = 2^l        (the bilinear read).
// Both pyramids keep the same size per layer, so one coordinate indexes both (rho_g has the size of
// rho_gamma, as in the paper).
//
// The colour pyramid is built premultiplied by the mask and divided back by the blurred mask
// (normalised convolution), so background pixels of the camera image never bleed into the
// foreground's radiance; the blurred mask itself is the weight w of the composite.

#include <span>
#include <vector>

#include "shared/image/image.hpp"

namespace holo::image {

/// Variance per axis (pixels^2) that layer `level` of a Kawase pyramid stands for.
float kawase_variance(int level);
inline float kawase_sigma(int level) { return std::sqrt(kawase_variance(level)); }

/// One Kawase pass with offset k (clamped borders): four bilinear taps at (+-(k+0.5), +-(k+0.5)),
/// computed as the separable 4-tap filter they equal. dst is resized; src and dst must differ.
template <typename T>
void kawase_pass(const Image<T>& src, Image<T>& dst, int k, Image<T>& scratch);

/// 2x2 box halving (odd sizes round up, the last column/row is clamped).
template <typename T>
Image<T> halve(const Image<T>& src);

/// Fractional layer whose Gaussian width matches sigma_px (0 for sigma below layer 1's, clamped to
/// levels-1); layers l and l+1 are blended by the fraction.
float layer_for_sigma(float sigma_px, int levels);

/// A foreground pyramid pair of one camera: premultiplied colour and mask weight per layer
/// (layer l has the source size / 2^l).
struct ForegroundPyramid {
    std::vector<Image3> color_premul;  ///< layer l: blur_l(colour * mask), linear radiance
    std::vector<ImageF> weight;        ///< layer l: blur_l(mask) in [0, 1]
    int levels() const { return int(weight.size()); }
};

/// Builds both pyramids from linear colour and a [0, 1] mask of the same size. Only the box of the
/// mask's non-zero pixels (grown by the blur per layer) is computed, the rest is written as the
/// zeros it is; `out`'s layers are reused, so a pyramid rebuilt at the same size allocates nothing.
void build_foreground_pyramid(const Image3& color_linear, const ImageF& mask, int levels,
                              ForegroundPyramid& out);

/// The weight pyramid alone (the merger's d_bor expansion reads its top layer), same arithmetic.
std::vector<ImageF> build_weight_pyramid(const ImageF& mask, int levels);
/// The same into `layers`, reusing their storage.
void build_weight_pyramid(const ImageF& mask, int levels, std::vector<ImageF>& layers);

/// Bilinear read of layer l at source-pixel coordinates (x, y).
template <typename T>
T sample_layer(const Image<T>& layer, int l, float x, float y) {
    float s = 1.0f / float(1 << l);
    return sample_bilinear(layer, x * s, y * s);
}

/// Radiance and weight at continuous pixel (x, y) and fractional layer.
struct FgSample {
    glm::vec3 radiance{0.0f};  ///< un-premultiplied colour (0 where the weight is 0)
    float weight = 0.0f;
};
FgSample sample_foreground(const ForegroundPyramid& p, float x, float y, float layer);

}  // namespace holo::image
