#pragma once
// Self-checking frames for ring tests and benchmarks: a msgs::Blob header followed by a payload
// whose every 64-bit word depends on the frame number, plus a checksum over the payload. A frame
// mixed from two writes (torn), cut short or stale fails verify_frame(). Not used by nodes.

#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "msgs/test_pattern.hpp"

namespace holo::ring::testing {

inline constexpr size_t kPayloadOffset = 128;  ///< payload starts here (after the Blob)
static_assert(sizeof(msgs::Blob) <= kPayloadOffset);

inline uint64_t pattern_word(uint64_t frame, size_t i) {
    return (frame + 1) * 0x9E3779B97F4A7C15ull ^ (uint64_t{i} * 0xBF58476D1CE4E5B9ull);
}

/// Order-sensitive 64-bit checksum, 8 bytes per step (fast enough for 6 MB frames).
inline uint64_t checksum(const std::byte* p, size_t n) {
    uint64_t h = 0xcbf29ce484222325ull ^ n;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, p + i, 8);
        h = (h ^ w) * 0x100000001B3ull;
        h ^= h >> 29;
    }
    for (; i < n; ++i) h = (h ^ static_cast<uint8_t>(p[i])) * 0x100000001B3ull;
    return h;
}

/// Smallest frame fill_frame() accepts.
inline constexpr size_t kMinFrameBytes = kPayloadOffset + 8;

/// Writes frame number `frame` of `bytes` total bytes (>= kMinFrameBytes) into `slot`.
inline size_t fill_frame(std::span<std::byte> slot, uint64_t frame, size_t bytes) {
    if (bytes > slot.size()) bytes = slot.size();
    if (bytes < kMinFrameBytes) bytes = kMinFrameBytes;
    std::byte* base = slot.data();
    const size_t payload = bytes - kPayloadOffset;
    std::byte* p = base + kPayloadOffset;
    size_t words = payload / 8;
    for (size_t i = 0; i < words; ++i) {
        uint64_t w = pattern_word(frame, i);
        std::memcpy(p + 8 * i, &w, 8);
    }
    for (size_t i = words * 8; i < payload; ++i) p[i] = static_cast<std::byte>(frame + i);
    msgs::Blob b{};
    b.header.seq = frame;
    b.header.stamp_ns = 0;
    msgs::set_frame_id(b.header, "ring_test");
    b.size = payload;
    b.checksum = checksum(p, payload);
    b.payload_offset = kPayloadOffset;
    std::memcpy(base, &b, sizeof(b));
    return bytes;
}

/// Writes only the first half of a frame's payload (what a writer killed mid-frame leaves).
inline void fill_half_frame(std::span<std::byte> slot, uint64_t frame, size_t bytes) {
    std::byte* p = slot.data() + kPayloadOffset;
    size_t words = (bytes - kPayloadOffset) / 16;
    for (size_t i = 0; i < words; ++i) {
        uint64_t w = pattern_word(frame, i);
        std::memcpy(p + 8 * i, &w, 8);
    }
}

/// True when `data` is an intact frame; its frame number goes to *frame. `why` explains a failure.
inline bool verify_frame(std::span<const std::byte> data, uint64_t* frame, std::string* why) {
    auto fail = [&](const char* m) {
        if (why) *why = m;
        return false;
    };
    if (data.size() < kMinFrameBytes) return fail("frame shorter than its header");
    msgs::Blob b;
    std::memcpy(&b, data.data(), sizeof(b));
    if (b.payload_offset != kPayloadOffset) return fail("bad payload offset");
    if (b.size != data.size() - kPayloadOffset) return fail("payload size disagrees with frame size");
    const std::byte* p = data.data() + kPayloadOffset;
    if (checksum(p, b.size) != b.checksum) return fail("checksum mismatch (torn or corrupt)");
    uint64_t first;
    std::memcpy(&first, p, 8);
    if (first != pattern_word(b.header.seq, 0)) return fail("payload belongs to another frame");
    if (frame) *frame = b.header.seq;
    return true;
}

}  // namespace holo::ring::testing
