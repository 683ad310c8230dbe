#pragma once
// Foreground masks, optical flow and the filtered foreground frame (paper Section 3.2).

#include "msgs/camera.hpp"

namespace holo::msgs {

/// Foreground mask phi_i of one camera frame, from background_subtractor.
struct MaskFrame {
    static constexpr std::string_view kTypeName = "holo/MaskFrame";
    static constexpr uint32_t kVersion = 1;
    Header header;          ///< seq, stamp and frame_id of the RgbdFrame it belongs to
    CameraInfo info;
    Plane color;            ///< kRgb8, the frame's colour (so the next node needs one input)
    Plane depth;            ///< kDepth32F, the frame's raw depth
    Plane mask;             ///< kMono8, 255 = foreground, 0 = background
    uint32_t camera_index;
    uint32_t flags;         ///< kFlagRestart when the subtractor re-initialised
    uint32_t foreground_pixels;
    uint32_t reserved;
};
static_assert(sizeof(MaskFrame) == 48 + 232 + 24 * 3 + 16);

size_t mask_frame_size(uint32_t width, uint32_t height, MaskFrame* m = nullptr);

/// The filtered foreground RGBD frame from temporal_depth_filter: depth filled and filtered
/// inside the mask, 0 outside it. The box around a mask's foreground: msgs/mask_box.hpp.
struct ForegroundFrame {
    static constexpr std::string_view kTypeName = "holo/ForegroundFrame";
    static constexpr uint32_t kVersion = 1;
    Header header;
    CameraInfo info;
    Plane color;        ///< kRgb8
    Plane depth;        ///< kDepth32F, metres, 0 = invalid / background
    Plane mask;         ///< kMono8
    Plane confidence;   ///< kMono32F, P_alpha of the filter in [0, 1] (0 = most reliable); absent for baselines that have none
    uint32_t camera_index;
    uint32_t flags;
    uint32_t method;    ///< 0 pull_push, 1 none, 2 median, 3 taa, 4 realsense_temporal
    uint32_t reserved;
};
static_assert(sizeof(ForegroundFrame) == 48 + 232 + 24 * 4 + 16);

size_t foreground_frame_size(uint32_t width, uint32_t height, ForegroundFrame* m = nullptr);

/// Dense optical flow lambda_i between frame i-1 and i (for inspection and bags).
struct FlowFrame {
    static constexpr std::string_view kTypeName = "holo/FlowFrame";
    static constexpr uint32_t kVersion = 1;
    Header header;
    Plane flow;         ///< kFlow32F
    uint32_t camera_index;
    uint32_t reserved;
};
static_assert(sizeof(FlowFrame) == 48 + 24 + 8);

}  // namespace holo::msgs
