#pragma once
// Pre-serialised CDR over Eclipse Cyclone DDS (C API). ROS 2's messages are encoded once, by
// shared/bag/ros2 (the bag's encoders, XCDR1 little-endian with the 4-byte encapsulation header);
// this layer hands those bytes to Cyclone untouched and gives received samples back as bytes, the
// way rmw_cyclonedds does: a sertype of our own whose serdata is a byte buffer. No type code is
// generated; a topic is a name and a DDS type name (`sensor_msgs::msg::dds_::Image_`).
//
// Entities are RAII handles (deleting a participant deletes its topics, readers and writers, so
// Writer/Reader must not outlive their Participant). Thread-safety: one thread uses a Writer or
// Reader at a time; Cyclone's own threads release sent buffers.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::dds {

using Bytes = std::vector<uint8_t>;

/// QoS of a topic's readers and writers.
enum class QosProfile {
    kSensor,    ///< ROS 2's sensor data QoS: best effort, keep last `depth`, volatile
    kLockstep,  ///< reliable, keep all, volatile: no sample is lost. The reader's history is not
                ///< bounded here: a full KEEP_ALL history makes Cyclone stall its one delivery
                ///< thread, i.e. every topic of the domain, so flow control is the caller's
                ///< (dds_bridge's credits)
};

struct Qos {
    QosProfile profile = QosProfile::kSensor;
    uint32_t depth = 5;
    /// kLockstep: how long one write may block (writer history above its high watermark) before
    /// it returns a timeout.
    std::chrono::milliseconds max_blocking{1000};
};

/// "sensor_msgs/msg/Image" -> "sensor_msgs::msg::dds_::Image_" (ROS 2's DDS type names).
Result<std::string> dds_type_name(std::string_view ros_type);
/// "cam0/rgbd/color" -> "rt/cam0/rgbd/color"; an error for names ROS 2 does not allow.
Result<std::string> dds_topic_name(std::string_view name);

/// A domain participant with its own configuration (a Cyclone XML, not CYCLONEDDS_URI: the bridge
/// never falls back to Cyclone's defaults, which would use every network interface).
class Participant {
public:
    /// `config`: XML text or a `file://` URI list as CYCLONEDDS_URI takes it.
    static Result<Participant> create(uint32_t domain_id, const std::string& config);
    Participant(Participant&& o) noexcept : id_(o.id_), domain_(o.domain_) { o.id_ = o.domain_ = 0; }
    Participant& operator=(Participant&& o) noexcept;
    ~Participant();
    int32_t id() const { return id_; }

private:
    Participant(int32_t id, int32_t domain) : id_(id), domain_(domain) {}
    int32_t id_ = 0;
    int32_t domain_ = 0;
};

class Writer {
public:
    static Result<Writer> create(Participant& p, std::string_view topic, std::string_view type_name,
                                 const Qos& qos);
    Writer(Writer&& o) noexcept : id_(o.id_), sertype_(o.sertype_), topic_(std::move(o.topic_)) { o.id_ = 0; }
    Writer& operator=(Writer&& o) noexcept;
    ~Writer();
    /// Publishes one serialised sample (encapsulation header first); the buffer moves into DDS.
    /// kLockstep: an error when no reader took it within max_blocking (the caller retries or drops).
    Result<void> write(Bytes&& cdr);
    /// Readers matched right now.
    uint32_t matched() const;
    const std::string& topic() const { return topic_; }

private:
    Writer(int32_t id, const void* sertype, std::string topic) : id_(id), sertype_(sertype), topic_(std::move(topic)) {}
    int32_t id_ = 0;
    const void* sertype_ = nullptr;  ///< the topic's ddsi_sertype (owned by the domain)
    std::string topic_;
};

class Reader {
public:
    static Result<Reader> create(Participant& p, std::string_view topic, std::string_view type_name,
                                 const Qos& qos);
    Reader(Reader&& o) noexcept : id_(o.id_), topic_(std::move(o.topic_)) { o.id_ = 0; }
    Reader& operator=(Reader&& o) noexcept;
    ~Reader();
    /// The oldest unread sample's bytes (encapsulation header first), or nullopt when none.
    std::optional<Bytes> take();
    /// Writers matched right now.
    uint32_t matched() const;
    /// Samples DDS dropped before this reader saw them (best effort: lost fragments; keep last: history full).
    uint64_t lost() const;
    int32_t id() const { return id_; }
    const std::string& topic() const { return topic_; }

private:
    Reader(int32_t id, std::string topic) : id_(id), topic_(std::move(topic)) {}
    int32_t id_ = 0;
    std::string topic_;
};

/// Sleeps until any of `readers` has data or `timeout` passes (a DDS waitset; no polling).
class WaitSet {
public:
    static Result<WaitSet> create(Participant& p, const std::vector<const Reader*>& readers);
    WaitSet(WaitSet&& o) noexcept : id_(o.id_) { o.id_ = 0; }
    WaitSet& operator=(WaitSet&& o) noexcept;
    ~WaitSet();
    /// True when something became readable before the deadline.
    bool wait(std::chrono::nanoseconds timeout);

private:
    explicit WaitSet(int32_t id) : id_(id) {}
    int32_t id_ = 0;
};

}  // namespace holo::dds
