#pragma once
// A ring slot as DDS samples and back. A holo message on topic T crosses as the ROS 2 messages a
// bag mirrors it on (shared/bag/ros_mirror: T/color, T/depth, T/camera_info as sensor_msgs/Image
// and CameraInfo, T/points as PointCloud2, ...), encoded by the bag's own encoders, plus one
// `T/holo_meta` sample (holo_msgs/msg/SlotMeta) with what ROS 2's messages have no field for: the
// fixed struct (seq, extrinsics, flags, plane records). The receiver rebuilds the slot from the
// meta and the decoded images / point cloud, so a downstream node reads the same message it would
// have read from the sender's ring. Types with no ROS 2 mirror (Blob, EyePosition, NodeTiming)
// cross as the meta alone, carrying the whole slot.
//
//   holo_msgs/msg/SlotMeta:
//     std_msgs/Header header      # the message's stamp and frame_id (every part carries the same)
//     string type_name            # "holo/RgbdFrame"
//     uint32 type_version
//     uint32 type_hash_lo         # msgs::type_hash<M>(), low and high 32 bits
//     uint32 type_hash_hi
//     uint32 slot_bytes           # the size of the message in its ring slot
//     uint32 parts_mask           # bit i: part i was sent in this frame (an absent plane is not)
//     uint8[] fixed               # the fixed struct; the whole slot for types without a mirror
//     uint32 sender_frame_lo      # frames the sending bridge sent on this topic before this one,
//     uint32 sender_frame_hi      #   low and high 32 bits: a gap is frames DDS lost whole

#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "shared/bag/ros_mirror.hpp"
#include "shared/core/result.hpp"

namespace holo::dds_bridge {

using Bytes = std::vector<uint8_t>;
using ByteSpan = std::span<const uint8_t>;

inline constexpr std::string_view kMetaSuffix = "/holo_meta";
inline constexpr std::string_view kMetaType = "holo_msgs/msg/SlotMeta";

/// One DDS topic of a bridged ring topic.
struct Part {
    std::string suffix;    ///< "/color"; kMetaSuffix for the meta
    std::string ros_type;  ///< "sensor_msgs/msg/Image"
    bool needed = true;    ///< the receiver reads it (camera_info is for ROS tools: the meta has it)
};

/// The parts of a type, the meta last. A type this build cannot rebuild from ROS messages crosses
/// as the meta alone.
std::vector<Part> parts_of(const bag::SlotType& t);

/// Encodes one slot into out[i] per part (empty: absent in this slot, nothing to send).
/// An error names what is malformed (a plane or point array outside the slot).
Result<void> encode(const bag::SlotType& t, ByteSpan slot, std::vector<Bytes>& out, uint64_t sender_frame = 0);

struct Meta {
    int64_t stamp_ns = 0;
    std::string frame_id;
    bag::SlotType type;
    uint32_t slot_bytes = 0;
    uint32_t parts_mask = 0;
    ByteSpan fixed;  ///< into the CDR the meta was decoded from
    uint64_t sender_frame = 0;
};
Result<Meta> decode_meta(ByteSpan cdr);

/// Rebuilds a slot from its parts' CDR (`parts[i]` for part i, nullptr when absent; the meta
/// last) into `slot`. `ring_type` is the receiving ring's type: a meta of another type is an error.
/// Returns the message size to commit.
Result<size_t> decode(const bag::SlotType& ring_type, std::span<const Bytes* const> parts,
                      std::span<std::byte> slot);

/// The stamp every part's CDR starts with (std_msgs/Header after the encapsulation header).
std::optional<int64_t> part_stamp(ByteSpan cdr);

/// Lockstep flow control. DDS gives no back-pressure across processes without stalling every
/// topic (dds_cdr.hpp, kLockstep), so the receiving bridge tells the sender, per topic, how many
/// frames it has written into its ring, and the sender keeps at most `depth` frames in flight:
///   holo_msgs/msg/Credit on rt/<name>/holo_credit:
///     uint32 frames_lo           # frames written, low and high 32 bits
///     uint32 frames_hi
inline constexpr std::string_view kCreditSuffix = "/holo_credit";
inline constexpr std::string_view kCreditType = "holo_msgs/msg/Credit";
Bytes encode_credit(uint64_t frames);
std::optional<uint64_t> decode_credit(ByteSpan cdr);

/// Collects the parts of each frame (matched by stamp; DDS delivers each topic in order but the
/// topics of one frame in any order) until the meta and every part it announces have arrived.
/// A frame older than one that completes is dropped as incomplete (best effort lost a part).
class Assembler {
public:
    explicit Assembler(std::vector<Part> parts, size_t max_pending = 16);
    /// Adds part `i`. Returns the completed frame's parts (meta last; empty = absent) when this
    /// part completed one.
    std::optional<std::vector<Bytes>> add(size_t i, Bytes&& cdr);
    /// Frames waiting that already hold part `i` (to stop taking from a part that is ahead).
    size_t holding(size_t i) const;
    uint64_t incomplete() const { return incomplete_; }  ///< frames dropped with parts missing
    uint64_t malformed() const { return malformed_; }    ///< parts whose header did not decode

private:
    struct Pending {
        int64_t stamp;
        std::vector<std::optional<Bytes>> parts;
        uint32_t mask = 0;       ///< from the meta once it arrived
        bool have_meta = false;
    };
    bool complete(const Pending& p) const;
    std::vector<Part> parts_;
    size_t max_pending_;
    std::deque<Pending> pending_;  ///< oldest first
    uint64_t incomplete_ = 0;
    uint64_t malformed_ = 0;
};

}  // namespace holo::dds_bridge
