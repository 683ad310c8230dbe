#pragma once
// Logging for node processes. Each line is built whole and written with one write(2), so the lines
// of processes sharing a pipe (the launcher captures every node's stderr) never interleave.
// Thread-safety: every function here may be called from any thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string_view>

#include <fmt/format.h>

namespace holo::log {

enum class Level { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

/// Sets the name every line is prefixed with (the node name) and the minimum level.
void init(std::string_view name, Level min_level = Level::kInfo);
/// Writes one line: "<level> <name>: <text>\n" to stderr in a single write.
void write(Level level, std::string_view text);
Level min_level();

template <typename... Args>
void debug(fmt::format_string<Args...> f, Args&&... a) {
    if (min_level() <= Level::kDebug) write(Level::kDebug, fmt::format(f, std::forward<Args>(a)...));
}
template <typename... Args>
void info(fmt::format_string<Args...> f, Args&&... a) {
    if (min_level() <= Level::kInfo) write(Level::kInfo, fmt::format(f, std::forward<Args>(a)...));
}
template <typename... Args>
void warn(fmt::format_string<Args...> f, Args&&... a) {
    write(Level::kWarn, fmt::format(f, std::forward<Args>(a)...));
}
template <typename... Args>
void error(fmt::format_string<Args...> f, Args&&... a) {
    write(Level::kError, fmt::format(f, std::forward<Args>(a)...));
}

/// Lets a message through at most once per period, and says how many were held back.
/// Thread-safety: safe from any thread (one atomic word).
class Throttle {
public:
    explicit Throttle(std::chrono::milliseconds period = std::chrono::seconds(2)) : period_ns_(
        std::chrono::duration_cast<std::chrono::nanoseconds>(period).count()) {}
    /// True when a message may be logged now; suppressed() then tells how many were skipped.
    bool allow();
    uint64_t suppressed() const { return last_suppressed_; }

private:
    int64_t period_ns_;
    std::atomic<int64_t> next_ns_{0};
    std::atomic<uint64_t> skipped_{0};
    uint64_t last_suppressed_ = 0;
};

template <typename... Args>
void warn_throttled(Throttle& t, fmt::format_string<Args...> f, Args&&... a) {
    if (!t.allow()) return;
    std::string text = fmt::format(f, std::forward<Args>(a)...);
    if (t.suppressed() > 0) text += fmt::format(" ({} similar suppressed)", t.suppressed());
    write(Level::kWarn, text);
}

}  // namespace holo::log
