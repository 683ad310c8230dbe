#pragma once
// Small helpers the benchmark programs share (shared/bench/, node and test benchmarks alike).
// Header-only.

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace holo::bench {

/// Reads every byte of p[0, n) and returns their sum (8 bytes at a time), so that a reader that
/// "uses" a frame really pulls it through the cache; store the result in a volatile sink.
inline uint64_t touch(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    uint64_t s = 0;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, p + i, 8);
        s += w;
    }
    for (; i < n; ++i) s += p[i];
    return s;
}

}  // namespace holo::bench
