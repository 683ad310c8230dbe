#pragma once
// A bag for ROS 2 tools (docs/bag_format.md, "The ros2 profile"): MCAP profile `ros2`, every
// channel `cdr` with a `ros2msg` schema, as rosbag2 takes a bag (it reads each topic's
// serialization format from its channel and refuses a bag that mixes formats). A holo slot
// becomes the same ROS 2 messages as the x-holo bag's mirror, with
//  - header stamps and log times on the wall clock (CLOCK_MONOTONIC + a recorded offset),
//  - NaN for unknown depth in 32FC1 depth images (REP 118; holo writes 0),
//  - /tf_static (tf2_msgs/TFMessage) with every camera's pose (CameraInfo::world_from_camera,
//    world -> cam<k>), written again whenever a camera's pose changes, and
//  - /tf with the eye positions (EyePosition: world -> eye<k>; HdrViews: world -> view<k>_eye).
// There are no raw slots, so such a bag does not play back through `holo bag play`: record the
// x-holo profile for lockstep replay and `holo bag export` it.
// Thread-safety: none; one thread owns a Ros2BagWriter.

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "shared/bag/mcap_reader.hpp"
#include "shared/bag/mcap_writer.hpp"
#include "shared/bag/ros_mirror.hpp"

namespace holo::bag {

inline constexpr std::string_view kRos2Profile = "ros2";
/// Metadata record a recorder writes when it starts: the offset from its monotonic clock (log
/// times, stamps) to the wall clock, so a later export can turn the stamps into wall-clock ones.
inline constexpr std::string_view kClockMetadata = "holo.clock";
inline constexpr std::string_view kKeyRealtimeMinusMonotonic = "realtime_minus_monotonic_ns";

/// CLOCK_REALTIME - CLOCK_MONOTONIC, nanoseconds, now.
int64_t realtime_minus_monotonic_ns();
/// The holo.clock metadata values for an offset read now.
mcap::StringMap clock_metadata(int64_t realtime_minus_monotonic);

struct Ros2TopicStats {
    uint64_t slots = 0;        ///< slots given to write_slot
    uint64_t messages = 0;     ///< ROS messages written from them (images, infos, clouds, tf)
    uint64_t malformed = 0;    ///< slots whose planes do not fit: nothing written
    uint64_t no_ros_type = 0;  ///< slots of a type with no ROS 2 message (Blob, NodeTiming): nothing written
    uint64_t nan_pixels = 0;   ///< unknown depth pixels written as NaN
    uint64_t no_pose = 0;      ///< camera poses that were not rigid transforms (no /tf_static entry)
};

class Ros2BagWriter {
public:
    struct Options {
        mcap::WriterOptions mcap;      ///< profile and library are set by create
        int64_t wall_offset_ns = 0;    ///< added to every stamp and log time
    };
    static Result<std::unique_ptr<Ros2BagWriter>> create(const std::string& path, Options options);

    /// Declares a ring topic; its ROS channels (`/<topic>/<part>`, as the x-holo mirror names
    /// them) are written now. A type with no ROS message gets none (its slots are counted).
    Result<size_t> add_topic(const std::string& topic, const SlotType& type);
    /// Converts one slot logged at `log_time_ns` (CLOCK_MONOTONIC).
    Result<void> write_slot(size_t topic, uint64_t log_time_ns, mcap::ByteSpan slot);
    Result<void> attach_file(const std::string& path, const std::string& name = "");
    Result<void> attach(const mcap::Attachment& attachment);
    Result<void> add_metadata(const std::string& name, mcap::StringMap values);
    Result<void> close();

    const Ros2TopicStats& stats(size_t topic) const { return topics_[topic].stats; }
    bool has_ros_type(size_t topic) const { return !topics_[topic].channels.empty() || topics_[topic].eyes; }
    uint64_t tf_static_messages() const { return tf_static_count_; }
    uint64_t tf_messages() const { return tf_count_; }
    const mcap::Writer& mcap() const { return *w_; }

private:
    struct Topic {
        std::string name;
        SlotType type;
        std::vector<uint16_t> channels;
        std::vector<bool> depth;  ///< parts whose unknown depth becomes NaN
        bool camera = false;      ///< carries a CameraInfo with the camera's pose
        bool eyes = false;        ///< EyePosition or HdrViews: eye positions on /tf
        Ros2TopicStats stats;
    };
    Result<uint16_t> schema_for(const ros2::MsgType& type);
    Result<uint16_t> channel(std::string topic, const ros2::MsgType& type, bool transient_local,
                             const std::string& source);
    Result<void> write(uint16_t channel, uint64_t log_time, uint64_t publish_time, uint32_t seq,
                       mcap::ByteSpan data);
    Result<void> camera_pose(Topic& t, const msgs::Header& h, const double* world_from_camera,
                             uint64_t log_time);
    Result<void> eyes(Topic& t, mcap::ByteSpan slot, const msgs::Header& h, uint64_t log_time);

    std::unique_ptr<mcap::Writer> w_;
    int64_t offset_ = 0;
    std::vector<Topic> topics_;
    std::map<std::string, uint16_t> schema_ids_;
    std::optional<uint16_t> tf_static_, tf_;
    std::map<std::string, std::array<double, 16>> poses_;   ///< last pose seen per camera frame
    std::map<std::string, ros2::TransformStamped> statics_;  ///< what /tf_static holds
    uint64_t tf_static_count_ = 0, tf_count_ = 0;
    std::vector<mcap::Bytes> parts_;
    mcap::Bytes scratch_;
};

struct ExportOptions {
    mcap::Compression compression = mcap::Compression::kZstd;
    uint64_t chunk_size = 4u << 20;
    /// The monotonic-to-wall offset to use; unset: the bag's holo.clock record, else an estimate.
    std::optional<int64_t> wall_offset_ns;
};
struct ExportReport {
    int64_t wall_offset_ns = 0;
    std::string clock_source;  ///< where the offset came from, for the user
    uint64_t slots = 0, messages = 0, tf_static = 0, tf = 0, attachments = 0;
    std::vector<std::pair<std::string, Ros2TopicStats>> topics;
};
/// Writes the ros2-profile bag of an x-holo bag's raw slots (`holo bag export`). The clock offset
/// is the bag's holo.clock record; a bag without one (recorded before it existed, or written by
/// another tool) gets the file's modification time minus its last monotonic time (the recording's
/// end_ns, else the last log time), and the report says so.
Result<ExportReport> export_ros2(const std::string& in, const std::string& out,
                                 const ExportOptions& options);

}  // namespace holo::bag
