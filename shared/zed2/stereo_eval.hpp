#pragma once
// Scoring a disparity map against ground truth (Middlebury-style bad-pixel rates), and loading
// the two ground-truth formats used here: Middlebury 8-bit PNG (value = disparity, 0 = unknown,
// as OpenCV's samples ship aloeGT.png) and NumPy .npy float32 (scikit-image's motorcycle, inf =
// unknown).

#include <string>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace holo::zed2 {

struct DisparityScore {
    double bad1 = 0;        ///< fraction of GT pixels with |d - gt| > 1 px (invalid estimates count as bad)
    double bad2 = 0;        ///< > 2 px
    double bad4 = 0;        ///< > 4 px
    double mean_abs = 0;    ///< mean |d - gt| over pixels where both are valid, px
    double density = 0;     ///< fraction of GT pixels with a valid estimate
    int evaluated = 0;      ///< GT pixels scored
};

/// `disparity`, `gt`: CV_32F of the same size in pixels at that size; gt <= 0 or non-finite =
/// unknown; disparity <= 0 = no estimate. `border` pixels on the left are skipped (where the
/// matcher cannot search: num_disparities).
DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& gt, int border = 0);

/// Loads a ground-truth disparity as CV_32F (unknown = 0): .png (8 or 16 bit, value / `png_scale`)
/// or .npy (little-endian float32, C order).
Result<cv::Mat> load_ground_truth(const std::string& path, double png_scale = 1.0);

}  // namespace holo::zed2
