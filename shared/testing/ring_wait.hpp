#pragma once
// Waiting on rings from a test: a predicate polled until a deadline, samples copied out of a
// reader until a count or a deadline, and the attach counts of a topic (a node has attached when
// its reader shows up in the segment header).
//
// Thread-safety: as ring::Reader (one thread per reader).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/ring/ring.hpp"

namespace holo::testing {

/// Polls `pred` every `poll` until it holds (true) or `timeout` passes (false, after one last try).
bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout = std::chrono::seconds(10),
                std::chrono::milliseconds poll = std::chrono::milliseconds(5));

/// The bytes of a sample (what the writer committed), as `Byte` (std::byte or uint8_t).
template <typename Byte = std::byte>
std::vector<Byte> copy_bytes(const ring::Sample& s) {
    const auto d = s.data();
    const auto* p = reinterpret_cast<const Byte*>(d.data());
    return std::vector<Byte>(p, p + d.size());
}

/// Publishes `size` bytes at `data` as one frame of `w`, waiting at most `timeout` for a slot; an
/// error names the topic when no slot came or the frame does not fit one.
Result<void> publish_bytes(ring::Writer& w, const void* data, size_t size, std::chrono::milliseconds timeout);

/// Copies of up to `n` samples from `r`, as they come, until `timeout` passes.
std::vector<std::vector<std::byte>> read_samples(ring::Reader& r, size_t n, std::chrono::milliseconds timeout);

/// Readers attached to the topic in lockstep / in total (0 when the ring does not exist).
uint32_t lockstep_readers(std::string_view prefix, std::string_view topic);
uint32_t readers_attached(std::string_view prefix, std::string_view topic);

}  // namespace holo::testing
