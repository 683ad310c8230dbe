#pragma once
// Packing rendered images into msgs::RgbdFrame slots (the camera driver's message) and back.

#include <cstddef>
#include <span>

#include <opencv2/core.hpp>

#include "msgs/camera.hpp"
#include "shared/core/result.hpp"

namespace holo::synth {

/// Writes an RgbdFrame (header, info, planes) for rgb8 (CV_8UC3, RGB) and depth (CV_32FC1) into
/// `slot`, which must hold msgs::rgbd_frame_size(w, h) bytes; returns the bytes used.
/// HOLO_CHECKs the sizes (a caller bug, not a run-time condition).
size_t pack_rgbd_frame(std::span<std::byte> slot, const msgs::CameraInfo& info, const cv::Mat& rgb8,
                       const cv::Mat& depth, uint64_t seq, int64_t stamp_ns, uint32_t camera_index, uint32_t flags);

/// Copies the planes of a received RgbdFrame out (validating plane_fits against `size`).
Result<void> unpack_rgbd_frame(const void* message, size_t size, cv::Mat& rgb8, cv::Mat& depth);

}  // namespace holo::synth
