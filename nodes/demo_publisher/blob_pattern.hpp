#pragma once
// The demo graph's test pattern: a payload that depends on the frame's seq, and its checksum
// (msgs::fnv1a over the payload bytes, which is what readers recompute). Pure functions.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "msgs/test_pattern.hpp"

namespace holo::demo {

/// Fills `payload` with a pattern derived from `seq` (a xorshift stream seeded by seq).
inline void fill_pattern(std::span<std::byte> payload, uint64_t seq) {
    uint64_t x = seq * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
    size_t i = 0;
    for (; i + 8 <= payload.size(); i += 8) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        std::memcpy(payload.data() + i, &x, 8);
    }
    for (; i < payload.size(); ++i) payload[i] = static_cast<std::byte>(seq + i);
}

/// FNV-1a 64 over the payload (msgs::Blob::checksum).
inline uint64_t checksum(std::span<const std::byte> payload) {
    return msgs::fnv1a({reinterpret_cast<const char*>(payload.data()), payload.size()});
}

}  // namespace holo::demo
