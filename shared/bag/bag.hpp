#pragma once
// A holo bag: an MCAP file in which every recorded ring topic has
//  - one raw channel (message encoding "x-holo-slot") holding each slot byte for byte, so playback
//    reproduces the slots exactly and nothing recorded is lost, and
//  - its ROS 2 mirror channels (ros2msg / cdr; shared/bag/ros_mirror.hpp) for Foxglove and ROS
//    tools.
// Calibration and launch files travel as attachments, the recording's context as metadata.
// docs/bag_format.md is the format's description.
// Thread-safety: none; one thread owns a BagWriter.

#include <memory>
#include <optional>
#include <string>

#include "shared/bag/mcap_reader.hpp"
#include "shared/bag/mcap_writer.hpp"
#include "shared/bag/ros_mirror.hpp"

namespace holo::bag {

inline constexpr std::string_view kSlotEncoding = "x-holo-slot";
/// The MCAP header profile of a holo bag.
inline constexpr std::string_view kProfile = "x-holo";
/// Channel metadata keys of a raw channel.
inline constexpr std::string_view kKeyTopic = "holo.topic";
inline constexpr std::string_view kKeyType = "holo.type";
inline constexpr std::string_view kKeyVersion = "holo.version";
inline constexpr std::string_view kKeyHash = "holo.hash";
inline constexpr std::string_view kKeySlotBytes = "holo.slot_bytes";
/// Metadata key of a ROS mirror channel naming its raw topic.
inline constexpr std::string_view kKeySource = "holo.source";

struct TopicStats {
    uint64_t slots = 0;
    uint64_t bytes = 0;
    uint64_t malformed = 0;  ///< slots whose ROS mirror could not be written (raw kept)
};

class BagWriter {
public:
    struct Options {
        mcap::WriterOptions mcap;
        bool ros_mirror = true;  ///< also write the ROS 2 channels
    };
    static Result<std::unique_ptr<BagWriter>> create(const std::string& path, Options options);

    /// Declares a recorded ring topic ("cam0/rgbd"); `slot_bytes` is the ring's slot size, which
    /// playback needs to create the ring again. Returns a handle for write_slot.
    Result<size_t> add_topic(const std::string& topic, const SlotType& type, uint64_t slot_bytes);
    /// Records one slot at `log_time_ns` (the recorder's CLOCK_MONOTONIC receive time).
    /// A slot that cannot be mirrored to ROS is still recorded raw and counted as malformed.
    Result<void> write_slot(size_t topic, uint64_t log_time_ns, mcap::ByteSpan slot);
    /// Attaches a file's bytes under `name` (default: the path as given).
    Result<void> attach_file(const std::string& path, const std::string& name = "");
    Result<void> attach(const std::string& name, const std::string& content_type, mcap::Bytes data);
    Result<void> add_metadata(const std::string& name, mcap::StringMap values);
    Result<void> close();

    const TopicStats& stats(size_t topic) const { return topics_[topic].stats; }
    const mcap::Writer& mcap() const { return *w_; }

private:
    struct Topic {
        std::string name;
        SlotType type;
        uint16_t raw_channel = 0;
        std::vector<uint16_t> ros_channels;
        TopicStats stats;
    };
    Result<uint16_t> schema_for(std::string_view name, std::string_view encoding,
                                std::string_view data);

    std::unique_ptr<mcap::Writer> w_;
    Options opt_;
    std::vector<Topic> topics_;
    std::map<std::string, uint16_t> schema_ids_;
    std::vector<mcap::Bytes> parts_;
};

/// The holo type a raw channel carries (nullopt for other channels).
std::optional<SlotType> slot_type(const mcap::Channel& c);
/// The ring topic of a raw channel.
std::string slot_topic(const mcap::Channel& c);
/// The slot size recorded for a raw channel (0 when absent).
uint64_t slot_bytes(const mcap::Channel& c);

/// A slot read back, valid during the callback only.
struct SlotMessage {
    const mcap::Channel* channel;
    SlotType type;
    std::string_view topic;
    uint64_t log_time;
    uint64_t publish_time;
    uint32_t sequence;
    mcap::ByteSpan slot;
};
/// Visits the raw slots of a bag in file (= log time) order from `start_time`.
Result<void> read_slots(mcap::Reader& r, const std::function<bool(const SlotMessage&)>& fn,
                        uint64_t start_time = 0);

}  // namespace holo::bag
