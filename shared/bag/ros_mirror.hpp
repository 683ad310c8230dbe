#pragma once
// Which ROS 2 channels a holo message is mirrored on, and the conversion. A holo message with
// several planes becomes several channels beside its raw-slot channel: an RgbdFrame on topic T
// becomes T/color (Image rgb8), T/depth (Image 32FC1) and T/camera_info (CameraInfo). Types with
// no ROS equivalent (Blob, EyePosition, NodeTiming) keep only the raw slot. docs/bag_format.md
// has the full table.

#include <span>
#include <string>
#include <vector>

#include "shared/bag/ros2.hpp"

namespace holo::bag {

/// A holo message type as rings and bags name it.
struct SlotType {
    std::string name;       ///< "holo/RgbdFrame"
    uint32_t version = 0;
    uint64_t hash = 0;      ///< msgs::type_hash<M>()
    bool operator==(const SlotType&) const = default;
};

template <typename M>
SlotType slot_type_of() {
    return SlotType{std::string(M::kTypeName), M::kVersion, msgs::type_hash<M>()};
}

struct MirrorPart {
    std::string_view suffix;        ///< appended to the topic: "/color"
    const ros2::MsgType* type;
};

/// The ROS parts of a type (empty when the type, its version or its hash is not one this build
/// knows: such slots are kept raw only).
std::span<const MirrorPart> mirror_parts(const SlotType& t);

/// Converts one slot. `out` gets one entry per part; an empty entry means the part is absent in
/// this slot (a plane with offset 0). Returns false when the slot is malformed (shorter than
/// its struct, or a plane/point array outside it); `out` is then unspecified.
bool mirror(const SlotType& t, mcap::ByteSpan slot, std::vector<mcap::Bytes>& out);

}  // namespace holo::bag
