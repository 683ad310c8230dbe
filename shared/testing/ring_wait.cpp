#include "shared/testing/ring_wait.hpp"

#include <cstring>
#include <thread>

namespace holo::testing {

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                std::chrono::milliseconds poll) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
        if (pred()) return true;
        std::this_thread::sleep_for(poll);
    }
    return pred();
}

Result<void> publish_bytes(ring::Writer& w, const void* data, size_t size, std::chrono::milliseconds timeout) {
    auto slot = w.acquire(timeout);
    if (slot.empty()) return make_error("{}: no slot within {} ms", w.topic(), timeout.count());
    if (size > slot.size()) return make_error("{}: a {}-byte frame does not fit {}-byte slots", w.topic(), size, slot.size());
    std::memcpy(slot.data(), data, size);
    w.commit(size);
    return {};
}

std::vector<std::vector<std::byte>> read_samples(ring::Reader& r, size_t n, std::chrono::milliseconds timeout) {
    std::vector<std::vector<std::byte>> out;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out.size() < n && std::chrono::steady_clock::now() < deadline)
        if (auto s = r.wait(std::chrono::milliseconds(50))) out.push_back(copy_bytes(*s));
    return out;
}

uint32_t lockstep_readers(std::string_view prefix, std::string_view topic) {
    auto s = ring::topic_stats(prefix, topic);
    return s ? s->lockstep_readers : 0;
}

uint32_t readers_attached(std::string_view prefix, std::string_view topic) {
    auto s = ring::topic_stats(prefix, topic);
    return s ? s->readers_attached : 0;
}

}  // namespace holo::testing
