#pragma once
// A smooth random image for kernel tests (a textured wall, a figure's colour or radiance):
// uniform noise at 1/coarse of the size, scaled up bilinearly. Header-only (OpenCV only), so a
// kernel test includes it without linking holo::testing.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace holo::testing {

/// w x h of `type` (e.g. CV_8UC3, CV_32FC3), values uniform in [lo, hi) on a (w / coarse) x
/// (h / coarse) grid, interpolated between; the same seed gives the same image.
inline cv::Mat smooth_noise(int w, int h, int type, int seed, double lo, double hi, int coarse) {
    cv::Mat small(h / coarse, w / coarse, type);
    cv::RNG rng(seed);
    rng.fill(small, cv::RNG::UNIFORM, lo, hi);
    cv::Mat out;
    cv::resize(small, out, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
    return out;
}

}  // namespace holo::testing
