// holo-topic (`holo topic`): lists the topics of a running launch, measures a topic's rate, and
// prints the headers of its messages. hz and echo attach a live ring reader of their own (they
// never slow the writer down); list asks the launcher, or reads /dev/shm with --prefix.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/launch/control.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace {

constexpr const char* kUsage =
    "usage: holo topic list\n"
    "       holo topic hz NAME [--duration S]          rate once per second (until Ctrl-C or S seconds)\n"
    "       holo topic echo NAME [--count N]           headers and a payload summary of each message\n"
    "options: --launch NAME | --socket PATH (default: the only running launch), or --prefix PREFIX to\n"
    "         read the rings of that shm prefix without asking a launcher; --timeout S: give up after\n"
    "         S seconds without a message (echo: default 10; hz: default never), and on the launcher's\n"
    "         answer after S seconds (default 5; list: 10).\n"
    "A corrupt ring ends hz and echo at once with exit status 1 and the field that is wrong.\n";

struct Options {
    std::string launch_name, socket, prefix;
    double duration = 0;
    std::optional<double> timeout;
    long count = 0;
};

constexpr double kEchoTimeout = 10.0;
constexpr double kRequestTimeout = 5.0;

holo::Result<std::string> prefix_of(const Options& o) {
    if (!o.prefix.empty()) return o.prefix;
    auto path = holo::launch::select_socket(o.launch_name, o.socket);
    if (!path) return path.error();
    auto r = holo::launch::request(*path, "info", std::min(o.timeout.value_or(kRequestTimeout), kRequestTimeout));
    if (!r) return r.error();
    std::istringstream in(r->text);
    for (std::string k, v; in >> k >> v;)
        if (k == "prefix") return v;
    return holo::make_error("{}: the launcher did not say its prefix", *path);
}

holo::Result<holo::ring::Reader> open_reader(const std::string& prefix, const std::string& topic) {
    auto st = holo::ring::topic_stats(prefix, topic);
    if (!st) return st.error();
    return holo::ring::Reader::open(prefix, topic, st->type, holo::ring::Mode::kLive);
}

int list(const Options& o) {
    if (o.prefix.empty()) {
        auto path = holo::launch::select_socket(o.launch_name, o.socket);
        if (!path) {
            std::fprintf(stderr, "holo topic: %s\n", path.error().message.c_str());
            return 1;
        }
        auto r = holo::launch::request(*path, "topics", o.timeout.value_or(10.0));
        if (!r) {
            std::fprintf(stderr, "holo topic: %s\n", r.error().message.c_str());
            return 1;
        }
        std::fputs(r->text.c_str(), r->ok ? stdout : stderr);
        return r->ok ? 0 : 1;
    }
    auto topics = holo::ring::list_topics(o.prefix, true);
    if (!topics) {
        std::fprintf(stderr, "holo topic: %s\n", topics.error().message.c_str());
        return 1;
    }
    // FAULTS: corrupt records the attached readers refused (as the launcher's list shows them).
    std::printf("%-28s %-20s %10s %5s %8s %10s %7s %8s %6s\n", "TOPIC", "TYPE", "SLOT", "SLOTS", "WRITER",
                "PUBLISHED", "READERS", "MISSED", "FAULTS");
    bool all_readable = true;
    for (const auto& s : *topics) {
        if (!s.problem.empty()) {
            std::printf("%-28s CORRUPT: %s\n", s.topic.c_str(), s.problem.c_str());
            all_readable = false;
            continue;
        }
        std::printf("%-28s %-20s %10zu %5u %8s %10llu %7u %8llu %6llu\n", s.topic.c_str(), s.type.name.c_str(),
                    s.slot_size, s.slot_count, s.writer_alive ? std::to_string(s.writer_pid).c_str() : "-",
                    static_cast<unsigned long long>(s.published), s.readers_attached,
                    static_cast<unsigned long long>(s.missed), static_cast<unsigned long long>(s.reader_faults));
    }
    return all_readable ? 0 : 1;
}

/// A corrupt segment is not waited out: the reader says which record is wrong, and that is the
/// answer (the launcher recreates segments when it starts).
int corrupt(const char* verb, const holo::ring::Reader& r) {
    std::fprintf(stderr, "holo topic %s: %s\n", verb, r.fault().message.c_str());
    return 1;
}

int hz(const Options& o, const std::string& topic, const std::string& prefix) {
    auto reader = open_reader(prefix, topic);
    if (!reader) {
        std::fprintf(stderr, "holo topic hz: %s\n", reader.error().message.c_str());
        return 1;
    }
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    auto window_start = start;
    uint64_t frames = 0, first_seq = 0, last_seq = 0;
    std::vector<double> intervals_ms;
    int64_t last_ns = 0;
    bool fresh = true;  // the first delivery is the latest frame from before we attached
    auto last_frame = start;
    while (o.duration <= 0 || clock::now() - start < std::chrono::duration<double>(o.duration)) {
        auto s = reader->wait(std::chrono::milliseconds(100));
        if (reader->fault()) return corrupt("hz", *reader);
        if (!s && o.timeout && clock::now() - last_frame > std::chrono::duration<double>(*o.timeout)) {
            std::fprintf(stderr, "holo topic hz: no message on %s for %.1f s\n", topic.c_str(), *o.timeout);
            return 1;
        }
        if (s) {
            last_frame = clock::now();
            if (fresh) {
                fresh = false;
                first_seq = s->seq();
            } else {
                ++frames;
                if (last_ns) intervals_ms.push_back(static_cast<double>(s->publish_ns() - last_ns) * 1e-6);
            }
            last_ns = s->publish_ns();
            last_seq = s->seq();
        }
        const double dt = std::chrono::duration<double>(clock::now() - window_start).count();
        if (dt >= 1.0) {
            std::sort(intervals_ms.begin(), intervals_ms.end());
            if (intervals_ms.empty())
                std::printf("%s: %.1f Hz (%llu frames in %.2f s)\n", topic.c_str(), static_cast<double>(frames) / dt,
                            static_cast<unsigned long long>(frames), dt);
            else
                std::printf("%s: %.1f Hz (%llu frames in %.2f s; interval min %.2f median %.2f max %.2f ms; seq %llu; "
                            "skipped %llu)\n",
                            topic.c_str(), static_cast<double>(frames) / dt, static_cast<unsigned long long>(frames), dt,
                            intervals_ms.front(), intervals_ms[intervals_ms.size() / 2], intervals_ms.back(),
                            static_cast<unsigned long long>(last_seq),
                            static_cast<unsigned long long>(reader->missed()));
            std::fflush(stdout);
            frames = 0;
            intervals_ms.clear();
            window_start = clock::now();
        }
    }
    (void)first_seq;
    return 0;
}

int echo(const Options& o, const std::string& topic, const std::string& prefix) {
    auto reader = open_reader(prefix, topic);
    if (!reader) {
        std::fprintf(stderr, "holo topic echo: %s\n", reader.error().message.c_str());
        return 1;
    }
    long printed = 0;
    const double timeout = o.timeout.value_or(kEchoTimeout);
    auto last = std::chrono::steady_clock::now();
    while (o.count <= 0 || printed < o.count) {
        auto s = reader->wait(std::chrono::milliseconds(200));
        if (reader->fault()) return corrupt("echo", *reader);
        if (!s) {
            if (std::chrono::steady_clock::now() - last > std::chrono::duration<double>(timeout)) {
                std::fprintf(stderr, "holo topic echo: no message on %s for %.1f s\n", topic.c_str(), timeout);
                return 1;
            }
            continue;
        }
        last = std::chrono::steady_clock::now();
        const auto data = s->data();
        std::string line = fmt::format("ring_seq {} size {} type {}", s->seq(), s->size(), reader->type().str());
        if (s->size() >= sizeof(holo::msgs::Header)) {
            holo::msgs::Header h;
            std::memcpy(&h, data.data(), sizeof(h));
            h.frame_id[sizeof(h.frame_id) - 1] = 0;
            line += fmt::format(" | header seq {} stamp_ns {} frame_id '{}'", h.seq, h.stamp_ns, h.frame_id);
        }
        if (reader->type().name == holo::msgs::Blob::kTypeName && s->size() >= sizeof(holo::msgs::Blob)) {
            holo::msgs::Blob b;
            std::memcpy(&b, data.data(), sizeof(b));
            const bool fits = b.payload_offset >= sizeof(b) && b.payload_offset <= s->size() &&
                              b.size <= s->size() - b.payload_offset;
            const bool good = fits && holo::msgs::fnv1a({reinterpret_cast<const char*>(data.data() + b.payload_offset),
                                                         static_cast<size_t>(b.size)}) == b.checksum;
            line += fmt::format(" | blob {} bytes at {} checksum {:016x} {}", b.size, b.payload_offset, b.checksum,
                                good ? "ok" : "BAD");
        } else {
            line += fmt::format(" | fnv1a {:016x}", holo::msgs::fnv1a({reinterpret_cast<const char*>(data.data()), data.size()}));
        }
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        ++printed;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    std::vector<std::string> words;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool has_value = i + 1 < argc;
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (a == "--launch" && has_value) o.launch_name = argv[++i];
        else if (a == "--socket" && has_value) o.socket = argv[++i];
        else if (a == "--prefix" && has_value) o.prefix = argv[++i];
        else if ((a == "--duration" || a == "--timeout" || a == "--count") && has_value) {
            const char* v = argv[++i];
            char* end = nullptr;
            const double x = std::strtod(v, &end);
            if (end == v || *end != '\0' || !(x > 0) || (a == "--count" && x != static_cast<long>(x))) {
                std::fprintf(stderr, "holo topic: %s: expected a %s above 0, found '%s'\n", a.c_str(),
                             a == "--count" ? "whole number" : "number of seconds", v);
                return 2;
            }
            if (a == "--duration") o.duration = x;
            else if (a == "--timeout") o.timeout = x;
            else o.count = static_cast<long>(x);
        } else if (a[0] == '-') {
            std::fprintf(stderr, "holo topic: unknown option '%s'\n%s", a.c_str(), kUsage);
            return 2;
        } else words.push_back(a);
    }
    if (words.empty()) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    if (words[0] == "list") return list(o);
    if ((words[0] == "hz" || words[0] == "echo") && words.size() == 2) {
        auto prefix = prefix_of(o);
        if (!prefix) {
            std::fprintf(stderr, "holo topic: %s\n", prefix.error().message.c_str());
            return 1;
        }
        return words[0] == "hz" ? hz(o, words[1], *prefix) : echo(o, words[1], *prefix);
    }
    std::fprintf(stderr, "holo topic: unknown or incomplete command\n%s", kUsage);
    return 2;
}
