#pragma once
// OpenCV views of a message's image planes (msgs::Plane: offset, step, size inside a ring slot),
// for the nodes whose kernels are OpenCV's. Header-only, so msgs itself does not link OpenCV.

#include <cstddef>

#include <opencv2/core.hpp>

#include "msgs/message.hpp"

namespace holo::msgs {

/// Plane `p` of the message at `base` as a cv::Mat header of `type` (no copy; treat as read only:
/// the slot belongs to the ring). The caller has checked the plane (plane_fits).
inline cv::Mat plane_mat(const void* base, const Plane& p, int type) {
    return cv::Mat(int(p.height), int(p.width), type,
                   const_cast<std::byte*>(static_cast<const std::byte*>(base) + p.offset), p.step);
}

/// Copies `src` (p.width x p.height, the plane's type) into plane `p` of the message at `base`.
inline void copy_to_plane(const cv::Mat& src, void* base, const Plane& p) {
    cv::Mat dst(int(p.height), int(p.width), src.type(), static_cast<std::byte*>(base) + p.offset, p.step);
    src.copyTo(dst);
}

}  // namespace holo::msgs
