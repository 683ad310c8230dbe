#pragma once
// The four pyramid views, eye positions and per-node timings.

#include "msgs/message.hpp"

namespace holo::msgs {

inline constexpr int kViewCount = 4;

/// The four HDR views of the virtual object, one per pyramid face, from reflection_tracer.
struct HdrViews {
    static constexpr std::string_view kTypeName = "holo/HdrViews";
    static constexpr uint32_t kVersion = 1;
    Header header;                 ///< seq of the PointCloud it was rendered from
    Plane views[kViewCount];       ///< kRgb32F linear radiance; view k looks at the object from side k
    Plane coverage[kViewCount];    ///< kMono8: 255 where the virtual object covers the pixel
    float eye_world[kViewCount][3];///< eye position E of each view, metres, MR world frame
    uint32_t method;               ///< 0 ours, 1 ibl, 2 ssrt, 3 mcpt
    uint32_t source_seq;           ///< low 32 bits of the PointCloud seq
};
static_assert(sizeof(HdrViews) == 48 + 24 * 8 + 48 + 8);

size_t hdr_views_size(uint32_t width, uint32_t height, HdrViews* m = nullptr);

/// The tone-mapped display image(s) from compositor, ready for screens or files.
struct DisplayFrame {
    static constexpr std::string_view kTypeName = "holo/DisplayFrame";
    static constexpr uint32_t kVersion = 1;
    Header header;
    Plane image;            ///< kRgba8, the laid-out display (cross layout or four-monitor strip)
    uint32_t layout;        ///< 0 cross (one screen under the pyramid), 1 four monitors
    uint32_t stale_mask;    ///< bit k: view k is older than the stale timeout
};
static_assert(sizeof(DisplayFrame) == 48 + 24 + 8);

/// Where the visitor's eye is, for the view on one side (from eye_tracker).
struct EyePosition {
    static constexpr std::string_view kTypeName = "holo/EyePosition";
    static constexpr uint32_t kVersion = 1;
    Header header;
    float position_world[3];   ///< metres, MR world frame
    float confidence;          ///< 0..1
    uint32_t view_index;       ///< which pyramid view this eye drives
    uint32_t tracking;         ///< 1 tracked, 0 detection only
};
static_assert(sizeof(EyePosition) == 48 + 24);

/// Per-step timings of one node for one frame (the paper's Table 3 steps).
struct NodeTiming {
    static constexpr std::string_view kTypeName = "holo/NodeTiming";
    static constexpr uint32_t kVersion = 1;
    static constexpr int kMaxSteps = 12;
    Header header;
    char node[32];
    uint32_t step_count;
    uint32_t reserved;
    char step_name[kMaxSteps][24];
    double step_ms[kMaxSteps];
    double total_ms;
};
static_assert(sizeof(NodeTiming) == 48 + 32 + 8 + 24 * 12 + 8 * 12 + 8);

}  // namespace holo::msgs
