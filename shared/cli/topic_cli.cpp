// holo-topic (`holo topic`): lists the topics of a running launch, describes one, measures its
// rate and bandwidth, and prints its messages field by field. hz, bw and echo attach a live ring
// reader of their own (they never slow the writer down); list and info ask the launcher, or read
// /dev/shm with --prefix.
// Exit codes: 0 done; 1 no launcher, no such topic, a corrupt ring or no message within
// --timeout; 2 a usage error.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/cli/common/args.hpp"
#include "shared/cli/common/message_fields.hpp"
#include "shared/launch/control.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace {

using clock_type = std::chrono::steady_clock;

constexpr const char* kFooter =
    "--timeout S: give up after S seconds without a message (echo: default 10; hz, bw: default "
    "never),\n"
    "and on the launcher's answer after S seconds (default 5; list: 10). A corrupt ring ends hz, "
    "bw and\n"
    "echo at once with exit status 1 and the field that is wrong.";

struct Options {
    holo::cli::LaunchTarget target;
    std::string prefix;
    std::string topic;
    double duration = 0;
    std::optional<double> timeout;
    long count = 0;
    bool brief = false;
    bool each = false;
};

constexpr double kEchoTimeout = 10.0;
constexpr double kRequestTimeout = 5.0;

holo::Result<holo::launch::Reply> ask(const Options& o, const std::string& line, double timeout) {
    auto path = holo::launch::select_socket(o.target.launch_name, o.target.socket);
    if (!path) return path.error();
    return holo::launch::request(*path, line, timeout);
}

holo::Result<std::string> prefix_of(const Options& o) {
    if (!o.prefix.empty()) return o.prefix;
    auto r = ask(o, "info", std::min(o.timeout.value_or(kRequestTimeout), kRequestTimeout));
    if (!r) return r.error();
    std::istringstream in(r->text);
    for (std::string k, v; in >> k >> v;)
        if (k == "prefix") return v;
    return holo::make_error("the launcher did not say its prefix");
}

int failed(const char* verb, const std::string& message) {
    std::fprintf(stderr, "holo topic%s%s: %s\n", *verb ? " " : "", verb, message.c_str());
    return 1;
}

holo::Result<holo::ring::Reader> open_reader(const std::string& prefix, const std::string& topic) {
    auto st = holo::ring::topic_stats(prefix, topic);
    if (!st) return st.error();
    return holo::ring::Reader::open(prefix, topic, st->type, holo::ring::Mode::kLive);
}

int print_reply(const holo::Result<holo::launch::Reply>& r) {
    if (!r) return failed("", r.error().message);
    std::fputs(r->text.c_str(), r->ok ? stdout : stderr);
    return r->ok ? 0 : 1;
}

int list(const Options& o) {
    if (o.prefix.empty()) return print_reply(ask(o, "topics", o.timeout.value_or(10.0)));
    auto topics = holo::ring::list_topics(o.prefix, true);
    if (!topics) return failed("", topics.error().message);
    // FAULTS: corrupt records the attached readers refused (as the launcher's list shows them).
    std::printf("%-28s %-20s %10s %5s %8s %10s %7s %8s %6s\n", "TOPIC", "TYPE", "SLOT", "SLOTS",
                "WRITER", "PUBLISHED", "READERS", "MISSED", "FAULTS");
    bool all_readable = true;
    for (const auto& s : *topics) {
        if (!s.problem.empty()) {
            std::printf("%-28s CORRUPT: %s\n", s.topic.c_str(), s.problem.c_str());
            all_readable = false;
            continue;
        }
        std::printf("%-28s %-20s %10zu %5u %8s %10llu %7u %8llu %6llu\n", s.topic.c_str(),
                    s.type.name.c_str(), s.slot_size, s.slot_count,
                    s.writer_alive ? std::to_string(s.writer_pid).c_str() : "-",
                    static_cast<unsigned long long>(s.published), s.readers_attached,
                    static_cast<unsigned long long>(s.missed),
                    static_cast<unsigned long long>(s.reader_faults));
    }
    return all_readable ? 0 : 1;
}

/// `info`: the launcher's view (type, ring, writers and readers by node); with --prefix, what the
/// segment itself records.
int info(const Options& o) {
    if (o.prefix.empty())
        return print_reply(ask(o, "topic " + o.topic, o.timeout.value_or(kRequestTimeout)));
    auto st = holo::ring::topic_stats(o.prefix, o.topic);
    if (!st) return failed("info", st.error().message);
    std::printf(
        "topic: %s\ntype: %s\nslot_size: %zu\nslots: %u\npublished: %llu\nwriter_pid: %s\n"
        "readers_attached: %u\nmissed: %llu\nfaults: %llu\n",
        o.topic.c_str(), st->type.str().c_str(), st->slot_size, st->slot_count,
        static_cast<unsigned long long>(st->published),
        st->writer_alive ? std::to_string(st->writer_pid).c_str() : "-", st->readers_attached,
        static_cast<unsigned long long>(st->missed),
        static_cast<unsigned long long>(st->reader_faults));
    return 0;
}

/// A corrupt segment is not waited out: the reader says which record is wrong, and that is the
/// answer (the launcher recreates segments when it starts).
int corrupt(const char* verb, const holo::ring::Reader& r) {
    return failed(verb, r.fault().message);
}

/// One second's messages, for hz and bw.
struct Window {
    uint64_t frames = 0;
    std::vector<double> intervals_ms;
    std::vector<size_t> sizes;
};

void report_hz(const std::string& topic, const Window& w, double dt, uint64_t last_seq,
               uint64_t missed) {
    std::vector<double> iv = w.intervals_ms;
    std::sort(iv.begin(), iv.end());
    if (iv.empty())
        std::printf("%s: %.1f Hz (%llu frames in %.2f s)\n", topic.c_str(),
                    static_cast<double>(w.frames) / dt, static_cast<unsigned long long>(w.frames),
                    dt);
    else
        std::printf(
            "%s: %.1f Hz (%llu frames in %.2f s; interval min %.2f median %.2f max %.2f ms; seq "
            "%llu; "
            "skipped %llu)\n",
            topic.c_str(), static_cast<double>(w.frames) / dt,
            static_cast<unsigned long long>(w.frames), dt, iv.front(), iv[iv.size() / 2], iv.back(),
            static_cast<unsigned long long>(last_seq), static_cast<unsigned long long>(missed));
}

std::string bytes_text(double b) {
    if (b >= 1 << 30) return fmt::format("{:.2f} GiB", b / (1 << 30));
    if (b >= 1 << 20) return fmt::format("{:.2f} MiB", b / (1 << 20));
    if (b >= 1 << 10) return fmt::format("{:.2f} KiB", b / (1 << 10));
    return fmt::format("{:.0f} B", b);
}

void report_bw(const std::string& topic, const Window& w, double dt) {
    if (w.sizes.empty()) {
        std::printf("%s: 0 B/s (0 messages in %.2f s)\n", topic.c_str(), dt);
        return;
    }
    double total = 0;
    for (size_t s : w.sizes) total += static_cast<double>(s);
    const auto [mn, mx] = std::minmax_element(w.sizes.begin(), w.sizes.end());
    std::printf("%s: %s/s (%zu messages in %.2f s; size mean %s min %s max %s)\n", topic.c_str(),
                bytes_text(total / dt).c_str(), w.sizes.size(), dt,
                bytes_text(total / static_cast<double>(w.sizes.size())).c_str(),
                bytes_text(static_cast<double>(*mn)).c_str(),
                bytes_text(static_cast<double>(*mx)).c_str());
}

/// CLOCK_MONOTONIC nanoseconds (a ring's publish stamp) as CLOCK_REALTIME seconds, so that a
/// message's time compares with `date +%s.%N` in a script.
double realtime_of(int64_t monotonic_ns) {
    timespec mono{}, real{};
    clock_gettime(CLOCK_MONOTONIC, &mono);
    clock_gettime(CLOCK_REALTIME, &real);
    const int64_t offset = (static_cast<int64_t>(real.tv_sec) - mono.tv_sec) * 1000000000LL +
                           (real.tv_nsec - mono.tv_nsec);
    return static_cast<double>(monotonic_ns + offset) * 1e-9;
}

/// hz and bw: reads until --duration (or forever), reporting once per second (hz --each: one
/// line per message instead, its publish time and ring seq).
int measure(const Options& o, const std::string& prefix, const char* verb) {
    const bool bw = std::strcmp(verb, "bw") == 0;
    auto reader = open_reader(prefix, o.topic);
    if (!reader) return failed(verb, reader.error().message);
    const auto start = clock_type::now();
    auto window_start = start, last_frame = start;
    Window w;
    uint64_t last_seq = 0;
    int64_t last_ns = 0;
    bool fresh = true;  // the first delivery is the latest frame from before we attached
    while (o.duration <= 0 ||
           clock_type::now() - start < std::chrono::duration<double>(o.duration)) {
        auto s = reader->wait(std::chrono::milliseconds(100));
        if (reader->fault()) return corrupt(verb, *reader);
        if (!s && o.timeout &&
            clock_type::now() - last_frame > std::chrono::duration<double>(*o.timeout)) {
            std::fprintf(stderr, "holo topic %s: no message on %s for %.1f s\n", verb,
                         o.topic.c_str(), *o.timeout);
            return 1;
        }
        if (s) {
            last_frame = clock_type::now();
            if (o.each) {
                std::printf("%.6f %llu\n", realtime_of(s->publish_ns()),
                            static_cast<unsigned long long>(s->seq()));
                std::fflush(stdout);
            } else if (fresh) {
                fresh = false;
            } else {
                ++w.frames;
                w.sizes.push_back(s->size());
                if (last_ns)
                    w.intervals_ms.push_back(static_cast<double>(s->publish_ns() - last_ns) * 1e-6);
            }
            last_ns = s->publish_ns();
            last_seq = s->seq();
        }
        if (o.each) continue;
        const double dt = std::chrono::duration<double>(clock_type::now() - window_start).count();
        if (dt >= 1.0) {
            if (bw)
                report_bw(o.topic, w, dt);
            else
                report_hz(o.topic, w, dt, last_seq, reader->missed());
            std::fflush(stdout);
            w = Window{};
            window_start = clock_type::now();
        }
    }
    return 0;
}

/// The ring's record of a message and, for a Blob, its checksum: one line ("# ..." in the YAML
/// form, the whole output with --brief).
std::string summary(const holo::ring::Sample& s, const holo::ring::TypeId& type) {
    const auto data = s.data();
    std::string line = fmt::format("ring_seq {} size {} type {}", s.seq(), s.size(), type.str());
    if (s.size() >= sizeof(holo::msgs::Header)) {
        holo::msgs::Header h;
        std::memcpy(&h, data.data(), sizeof(h));
        h.frame_id[sizeof(h.frame_id) - 1] = 0;
        line += fmt::format(" | header seq {} stamp_ns {} frame_id '{}'", h.seq, h.stamp_ns,
                            h.frame_id);
    }
    if (type.name == holo::msgs::Blob::kTypeName && s.size() >= sizeof(holo::msgs::Blob)) {
        holo::msgs::Blob b;
        std::memcpy(&b, data.data(), sizeof(b));
        const bool fits = b.payload_offset >= sizeof(b) && b.payload_offset <= s.size() &&
                          b.size <= s.size() - b.payload_offset;
        const bool good =
            fits &&
            holo::msgs::fnv1a({reinterpret_cast<const char*>(data.data() + b.payload_offset),
                               static_cast<size_t>(b.size)}) == b.checksum;
        line += fmt::format(" | blob {} bytes at {} checksum {:016x} {}", b.size, b.payload_offset,
                            b.checksum, good ? "ok" : "BAD");
    } else {
        line += fmt::format(
            " | fnv1a {:016x}",
            holo::msgs::fnv1a({reinterpret_cast<const char*>(data.data()), data.size()}));
    }
    return line;
}

int echo(const Options& o, const std::string& prefix) {
    auto reader = open_reader(prefix, o.topic);
    if (!reader) return failed("echo", reader.error().message);
    long printed = 0;
    const double timeout = o.timeout.value_or(kEchoTimeout);
    auto last = clock_type::now();
    while (o.count <= 0 || printed < o.count) {
        auto s = reader->wait(std::chrono::milliseconds(200));
        if (reader->fault()) return corrupt("echo", *reader);
        if (!s) {
            if (clock_type::now() - last > std::chrono::duration<double>(timeout)) {
                std::fprintf(stderr, "holo topic echo: no message on %s for %.1f s\n",
                             o.topic.c_str(), timeout);
                return 1;
            }
            continue;
        }
        last = clock_type::now();
        const std::string line = summary(*s, reader->type());
        if (o.brief) {
            std::printf("%s\n", line.c_str());
        } else {
            const auto data = s->data();
            std::printf(
                "# %s\n%s---\n", line.c_str(),
                holo::cli::message_fields(reader->type().name, {data.data(), data.size()}).c_str());
        }
        std::fflush(stdout);
        ++printed;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "List the topics of a running launch, describe one, measure its rate and bandwidth, print "
        "its "
        "messages.",
        "holo topic"};
    holo::cli::configure(app);
    app.footer(kFooter);
    Options o;
    holo::cli::add_launch_options(app, o.target);
    app.add_option("--prefix", o.prefix,
                   "read the rings of this shm prefix without asking a launcher")
        ->type_name("PREFIX");
    double timeout = 0;
    auto* timeout_opt =
        app.add_option("--timeout", timeout,
                       "seconds without a message (or the launcher's answer) before giving up")
            ->check(holo::cli::positive_seconds());
    app.require_subcommand(1);

    auto* list_cmd =
        holo::cli::add_verb(app, "list", "every topic: type, ring, writer, readers, rate");
    auto* info_cmd =
        holo::cli::add_verb(app, "info", "one topic: type, ring, the nodes that write and read it");
    auto* hz_cmd =
        holo::cli::add_verb(app, "hz", "the rate, once per second (until Ctrl-C or --duration)");
    auto* bw_cmd =
        holo::cli::add_verb(app, "bw", "the bandwidth and message sizes, once per second");
    auto* echo_cmd =
        holo::cli::add_verb(app, "echo", "each message's fields (arrays elided), as YAML");
    for (auto* c : {info_cmd, hz_cmd, bw_cmd, echo_cmd})
        c->add_option("NAME", o.topic, "the topic")->required();
    for (auto* c : {hz_cmd, bw_cmd})
        c->add_option("--duration", o.duration, "stop after S seconds")
            ->check(holo::cli::positive_seconds());
    hz_cmd->add_flag("--each", o.each,
                     "one line per message instead: its publish time (CLOCK_REALTIME seconds) "
                     "and ring seq");
    echo_cmd->add_option("--count", o.count, "stop after N messages")
        ->check(holo::cli::positive_count());
    echo_cmd->add_flag("--brief", o.brief,
                       "one line per message: ring seq, size, type, header, checksum");

    if (auto code = holo::cli::parse(app, argc, argv)) return *code;
    if (timeout_opt->count()) o.timeout = timeout;
    if (*list_cmd) return list(o);
    if (*info_cmd) return info(o);
    auto prefix = prefix_of(o);
    if (!prefix) return failed("", prefix.error().message);
    if (*echo_cmd) return echo(o, *prefix);
    return measure(o, *prefix, *hz_cmd ? "hz" : "bw");
}
