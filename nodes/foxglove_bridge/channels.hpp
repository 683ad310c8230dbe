#pragma once
// Which Foxglove channels a ring topic becomes, and the CDR of one slot on each. A holo message
// on ring topic T becomes the ROS 2 messages a bag mirrors it on (shared/bag/ros_mirror: T/color,
// T/depth, T/mask, T/camera_info, T/view0..3, T/points, ...), each a channel `/T/<part>` with
// encoding `cdr` and a `ros2msg` schema, encoded by the bag's own encoders. A holo/NodeTiming
// topic becomes one channel `/T` of type holo_msgs/msg/NodeTiming (below), so Foxglove's Plot
// panel draws a node's step times (`/timing/reflection_tracer.step_ms[0]`, `.total_ms`).
//
//   holo_msgs/msg/NodeTiming:
//     std_msgs/Header header
//     string node
//     string[] step_names
//     float64[] step_ms        # step_ms[i] is step_names[i]
//     float64 total_ms
//
// Foxglove's Image panel does not draw 32FC3, the tracer's linear HDR views: with `preview` on, a
// HdrViews topic also gets `/T/view<k>_rgb8` channels (sensor_msgs/Image rgb8: exposure, clamp to
// [0, 1], gamma 1/2.2), after the mirrored ones.

#include <string>
#include <vector>

#include "shared/bag/ros_mirror.hpp"
#include "shared/core/result.hpp"

namespace holo::foxglove {

using Bytes = std::vector<uint8_t>;
using ByteSpan = std::span<const uint8_t>;

struct ChannelSpec {
    std::string topic;        ///< "/cam0/fg/color"
    std::string schema_name;  ///< "sensor_msgs/msg/Image"
    std::string schema;       ///< ros2msg text
};

struct PreviewOptions {
    bool enabled = true;
    float exposure = 1.0f;
};

/// The channels of a ring topic of type `t` (empty: no ROS 2 message for that type).
std::vector<ChannelSpec> channels_of(const bag::SlotType& t, std::string_view ring_topic,
                                     const PreviewOptions& preview = {});

/// Encodes one slot into out[i] per channel (empty: absent in this slot, or a preview channel i
/// whose bit in `wanted` is clear). An error names what is malformed.
Result<void> encode(const bag::SlotType& t, ByteSpan slot, std::vector<Bytes>& out,
                    const PreviewOptions& preview = {}, uint64_t wanted = ~uint64_t{0});

extern const std::string_view kNodeTimingName;
extern const std::string_view kNodeTimingDef;

}  // namespace holo::foxglove
