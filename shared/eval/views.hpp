#pragma once
// The four pyramid views of an HdrViews message as matrices, and a digest of them for the
// bit-exact replay regression.
//
// Thread-safety: reentrant.

#include <array>
#include <cstddef>
#include <cstdint>

#include <opencv2/core.hpp>

#include "msgs/render.hpp"
#include "shared/core/result.hpp"

namespace holo::eval {

/// Copies of the four views (CV_32FC3, RGB order, linear radiance) and coverage masks (CV_8UC1).
struct ViewSet {
    uint64_t seq = 0;
    uint32_t method = 0;
    std::array<cv::Mat, msgs::kViewCount> radiance;
    std::array<cv::Mat, msgs::kViewCount> coverage;  ///< empty when the message had none
};

/// Copies the planes of an HdrViews message of `size` bytes starting at `base`. A plane that lies
/// outside the message or has the wrong encoding is an error naming the view.
Result<ViewSet> views_from_message(const void* base, size_t size);

/// FNV-1a 64 over the raw bytes of every radiance and coverage plane (rows only, no padding), in
/// view order: equal digests mean bit-identical views.
uint64_t views_digest(const ViewSet& views);

/// Largest absolute per-channel difference between two view sets (0 when bit-identical up to
/// signed zeros); +inf when their sizes differ.
double max_abs_difference(const ViewSet& a, const ViewSet& b);

}  // namespace holo::eval
