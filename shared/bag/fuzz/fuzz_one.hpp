#pragma once
// One fuzz input through everything that reads a bag: open (footer, summary, CRC), every message
// (chunks decompressed and CRC-checked), the ROS 2 decoders on cdr channels, the holo->ROS mirror
// on raw slots, attachments, metadata and verify(). Shared by the libFuzzer target and the
// corpus-replay test, so both exercise the same paths. Must never crash, hang or leak.

#include <cstddef>
#include <cstdint>

#include "shared/bag/bag.hpp"

namespace holo::bag::fuzz {

inline void fuzz_one(const uint8_t* data, size_t size) {
    auto r = mcap::Reader::from_memory(mcap::ByteSpan(data, size));
    if (!r) return;
    std::vector<mcap::Bytes> parts;
    (void)r->read_messages([&](const mcap::Channel& c, const mcap::MessageView& m) {
        if (c.message_encoding == "cdr") {
            (void)ros2::decode_image(m.data);
            (void)ros2::decode_camera_info(m.data);
            (void)ros2::decode_point_cloud2(m.data);
        } else if (auto t = slot_type(c)) {
            (void)mirror(*t, m.data, parts);
        }
        return true;
    });
    (void)r->attachments();
    (void)r->metadata();
    (void)r->verify();
    (void)read_slots(*r, [](const SlotMessage&) { return true; }, 1);
}

}  // namespace holo::bag::fuzz
