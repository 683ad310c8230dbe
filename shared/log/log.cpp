#include "shared/log/log.hpp"

#include <unistd.h>

#include <ctime>
#include <mutex>
#include <string>

namespace holo::log {
namespace {
std::string g_name = "holo";
std::atomic<int> g_level{static_cast<int>(Level::kInfo)};
std::mutex g_name_mu;

int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch()).count();
}
const char* tag(Level l) {
    switch (l) {
        case Level::kDebug: return "DEBUG";
        case Level::kInfo: return "INFO ";
        case Level::kWarn: return "WARN ";
        case Level::kError: return "ERROR";
    }
    return "?";
}
}  // namespace

void init(std::string_view name, Level min_level) {
    std::lock_guard lock(g_name_mu);
    g_name = std::string(name);
    g_level = static_cast<int>(min_level);
}

Level min_level() { return static_cast<Level>(g_level.load(std::memory_order_relaxed)); }

void write(Level level, std::string_view text) {
    if (static_cast<int>(level) < g_level.load(std::memory_order_relaxed)) return;
    std::string line;
    {
        std::lock_guard lock(g_name_mu);
        line = fmt::format("{} {}: {}\n", tag(level), g_name, text);
    }
    // One write per line: concurrent processes on one pipe see whole lines (PIPE_BUF is 4096).
    const char* p = line.data();
    size_t left = line.size();
    while (left > 0) {
        ssize_t n = ::write(STDERR_FILENO, p, left);
        if (n <= 0) break;
        p += n;
        left -= static_cast<size_t>(n);
    }
}

bool Throttle::allow() {
    int64_t now = now_ns();
    int64_t next = next_ns_.load(std::memory_order_relaxed);
    if (now >= next && next_ns_.compare_exchange_strong(next, now + period_ns_)) {
        last_suppressed_ = skipped_.exchange(0);
        return true;
    }
    skipped_.fetch_add(1, std::memory_order_relaxed);
    return false;
}

}  // namespace holo::log
