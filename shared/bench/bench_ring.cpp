// bench_ring: hand-off latency and throughput of the shm ring between two PROCESSES, for the
// zero-copy and the copy path, with plain memcpy of the same size measured in the same run.
//
//   bench_ring [--sizes 1024,1048576,6291456] [--pace-us N] [--same-cpu] [--quick]
//   bench_ring --take-cost
//   bench_ring --stats-cost
//
// --take-cost: the CPU cost of the hand-off itself, in one process and one thread (no futex
// sleep, no second core): publish() of 512 bytes then wait(0) that takes it, ns per pair, the
// best of 7 rounds of 1e6 (the best round is the one the machine disturbed least).
// --stats-cost: what a monitor pays to look at a ring (ring::topic_stats, as `holo topic list`, the
// launcher's once-a-second topic rates, a camera driver's pace check and the compositor's overlay
// do) against a Reader::open of the same segment (a node attaching, which maps every page up
// front), for a segment the size of the exhibit's tracer/views ring; the best of 5 rounds of 40.
// --same-cpu pins writer and reader to CPU 0 (diagnostic: the wake-up then needs no idle CPU to
// come out of its halt state, which isolates the ring's own cost from the machine's).
//
// Latency: the writer (parent) fills a frame, commits, then sleeps so the reader (a fork()ed
// child) is asleep in its futex when the next frame comes. Latency = reader's clock right after
// wait() (zero-copy) or wait_copy() (copy, so the copy-out is included) returns, minus the
// commit time stamped in the slot; both CLOCK_MONOTONIC on one machine. The reader then touches
// every byte (a 64-bit sum) so the payload is really read.
// Throughput: lockstep, so every frame crosses: the writer writes the whole payload (memcpy from a
// private buffer into the slot, or publish() for the copy path), the reader reads all of it in
// place (zero-copy) or copies it out and reads the copy. frames/s and payload GB/s end to end.
// Live: the same, but the writer never waits (live mode): writer frames/s, and how many of them
// the reader managed to take (newest wins, the rest are counted as missed).
// memcpy: one process copying between two private buffers of the frame size.

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/core/fd_io.hpp"
#include "shared/bench/bench_util.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace {

using namespace holo;
using namespace std::chrono_literals;

volatile uint64_t g_sink;

using bench::touch;

struct Case {
    size_t size;
    bool copy;
};

enum class Phase { kLatency, kThroughput, kLive };

// The reader process: receives `frames` frames, reports per-frame latencies (ns) on `fd`.
[[noreturn]] void reader_main(const std::string& prefix, const std::string& topic, Case c,
                              Phase phase, uint64_t frames, int ready_fd, int out_fd) {
    auto r = ring::Reader::open(prefix, topic, ring::type_id<msgs::Blob>(),
                                phase == Phase::kThroughput ? ring::Mode::kLockstep
                                                            : ring::Mode::kLive);
    if (!r) {
        std::fprintf(stderr, "reader: %s\n", r.error().message.c_str());
        ::_exit(2);
    }
    char one = 1;
    fdio::write_all(ready_fd, &one, 1);
    std::vector<int64_t> lat;
    lat.reserve(frames);
    std::vector<std::byte> buf(c.size);
    uint64_t sum = 0;
    for (uint64_t i = 0; i < frames; ++i) {
        if (c.copy) {
            auto info = r->wait_copy(buf, 5s);
            int64_t t = shm::now_ns();
            if (!info) break;
            lat.push_back(t - info->publish_ns);
            sum += touch(buf.data(), info->size);
            if (info->seq >= frames) break;
        } else {
            auto s = r->wait(5s);
            int64_t t = shm::now_ns();
            if (!s) break;
            lat.push_back(t - s->publish_ns());
            sum += touch(s->data().data(), s->size());
            if (s->seq() >= frames) break;
        }
    }
    g_sink = sum;
    uint64_t n = lat.size();
    fdio::write_all(out_fd, &n, sizeof(n));
    fdio::write_all(out_fd, lat.data(), n * sizeof(int64_t));
    ::_exit(0);
}

struct Run {
    std::vector<int64_t> lat;
    double writer_seconds = 0;  // until the last commit
    double seconds = 0;         // until the reader reported
    uint64_t frames = 0;
};

Run run(const std::string& prefix, Case c, Phase phase, uint64_t frames,
        std::chrono::microseconds pace) {
    const std::string topic = "bench/frames";
    ring::TopicSpec spec{topic, ring::type_id<msgs::Blob>(), c.size, 4};
    auto cr = ring::create_segment(prefix, spec);
    if (!cr) {
        std::fprintf(stderr, "create: %s\n", cr.error().message.c_str());
        std::exit(1);
    }
    int ready[2], out[2];
    if (::pipe(ready) != 0 || ::pipe(out) != 0) std::exit(1);
    pid_t child = ::fork();
    if (child == 0) {
        ::close(ready[0]);
        ::close(out[0]);
        reader_main(prefix, topic, c, phase, frames, ready[1], out[1]);
    }
    ::close(ready[1]);
    ::close(out[1]);
    char one;
    fdio::read_all(ready[0], &one, 1);
    auto w = ring::Writer::open(prefix, topic, ring::type_id<msgs::Blob>());
    if (!w) {
        std::fprintf(stderr, "writer: %s\n", w.error().message.c_str());
        std::exit(1);
    }
    std::vector<std::byte> src(c.size);
    for (size_t i = 0; i < c.size; ++i) src[i] = static_cast<std::byte>(i * 31 + 7);
    std::this_thread::sleep_for(20ms);  // let the reader reach its first wait
    auto t0 = std::chrono::steady_clock::now();
    for (uint64_t i = 0; i < frames; ++i) {
        src[0] = static_cast<std::byte>(i);
        if (c.copy) {
            while (!w->publish(src.data(), c.size)) {
            }
        } else {
            std::span<std::byte> slot;
            while ((slot = w->acquire()).empty()) {
            }
            std::memcpy(slot.data(), src.data(), c.size);
            w->commit(c.size);
        }
        if (pace.count() > 0) std::this_thread::sleep_for(pace);
    }
    Run res;
    res.writer_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    uint64_t n = 0;
    fdio::read_all(out[0], &n, sizeof(n));
    res.lat.resize(n);
    fdio::read_all(out[0], res.lat.data(), n * sizeof(int64_t));
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.frames = n;
    int st = 0;
    ::waitpid(child, &st, 0);
    ::close(ready[0]);
    ::close(out[0]);
    (void)ring::remove_segment(prefix, topic);
    return res;
}

// memcpy from one private buffer into `dsts` destination buffers in turn (1 = plain memcpy; 2 =
// the working set of a ring whose writer alternates between two slots).
double memcpy_gbps(size_t size, double seconds_budget, int dsts = 1) {
    std::vector<std::byte> a(size);
    std::vector<std::vector<std::byte>> b(dsts, std::vector<std::byte>(size));
    for (size_t i = 0; i < size; ++i) a[i] = static_cast<std::byte>(i);
    for (auto& d : b) std::memcpy(d.data(), a.data(), size);
    uint64_t iters = 0;
    auto t0 = std::chrono::steady_clock::now();
    double el = 0;
    do {
        for (int k = 0; k < 16; ++k) {
            a[0] = static_cast<std::byte>(iters + k);
            auto& d = b[(iters + k) % dsts];
            std::memcpy(d.data(), a.data(), size);
            g_sink = g_sink + static_cast<uint64_t>(d[size / 2]);
        }
        iters += 16;
        el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (el < seconds_budget);
    return iters * double(size) / el / 1e9;
}

// The copy path's own cost, writer side: publish() of `size` bytes, no reader (ns per frame).
double publish_gbps(const std::string& prefix, size_t size, double seconds_budget) {
    ring::TopicSpec spec{"bench/publish", ring::type_id<msgs::Blob>(), size, 4};
    if (!ring::create_segment(prefix, spec)) std::exit(1);
    auto w = ring::Writer::open(prefix, "bench/publish", ring::type_id<msgs::Blob>());
    std::vector<std::byte> src(size, std::byte{1});
    for (int k = 0; k < 8; ++k) w->publish(src.data(), size);  // fault the slots in
    uint64_t iters = 0;
    auto t0 = std::chrono::steady_clock::now();
    double el = 0;
    do {
        for (int k = 0; k < 16; ++k) {
            src[0] = static_cast<std::byte>(iters + k);
            w->publish(src.data(), size);
        }
        iters += 16;
        el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (el < seconds_budget);
    (void)ring::remove_segment(prefix, "bench/publish");
    return iters * double(size) / el / 1e9;
}

// --take-cost (see the top of the file).
int take_cost(const std::string& prefix) {
    ring::TopicSpec spec{"bench/take", ring::type_id<msgs::Blob>(), 1024, 4};
    if (!ring::create_segment(prefix, spec)) return 1;
    auto w = ring::Writer::open(prefix, "bench/take", spec.type);
    auto r = ring::Reader::open(prefix, "bench/take", spec.type);
    if (!w || !r) return 1;
    std::vector<std::byte> src(512, std::byte{1});
    double best = 1e30;
    uint64_t taken = 0;
    constexpr int kPairs = 1000000;
    for (int round = 0; round < 7; ++round) {
        auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < kPairs; ++i) {
            w->publish(src.data(), src.size());
            taken += r->wait(0ns).has_value();
        }
        const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
        best = std::min(best, ns / kPairs);
    }
    (void)ring::remove_segment(prefix, "bench/take");
    if (taken != 7u * kPairs) {
        std::printf("bench_ring --take-cost: %llu of %d frames taken\n", static_cast<unsigned long long>(taken),
                    7 * kPairs);
        return 1;
    }
    std::printf("bench_ring --take-cost: publish(512 B) + wait(0) in one thread: %.1f ns per pair (best of 7 x "
                "%d)\n", best, kPairs);
    return 0;
}

double pct(std::vector<int64_t> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t i = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
    return v[i] / 1000.0;
}

std::string human(size_t n) {
    if (n >= 1048576 && n % 1048576 == 0) return std::to_string(n / 1048576) + " MiB";
    if (n >= 1024 && n % 1024 == 0) return std::to_string(n / 1024) + " KiB";
    return std::to_string(n) + " B";
}

// --stats-cost (see the top of the file).
int stats_cost(const std::string& prefix) {
    // tracer/views of the default exhibit: four 512x512 RGB float views and their coverage.
    const size_t slot = 4 * (size_t{512} * 512 * (12 + 1)) + 4096;
    ring::TopicSpec spec{"bench/views", ring::type_id<msgs::Blob>(), slot, 4};
    if (!ring::create_segment(prefix, spec)) return 1;
    auto best_ms = [](auto&& fn) {
        double best = 1e30;
        for (int round = 0; round < 5; ++round) {
            const auto t0 = std::chrono::steady_clock::now();
            for (int i = 0; i < 40; ++i)
                if (!fn()) return -1.0;
            best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 40);
        }
        return best;
    };
    const double stats = best_ms([&] { return ring::topic_stats(prefix, "bench/views").ok(); });
    const double reader = best_ms([&] { return ring::Reader::open(prefix, "bench/views", spec.type).ok(); });
    (void)ring::remove_segment(prefix, "bench/views");
    if (stats < 0 || reader < 0) {
        std::printf("bench_ring --stats-cost: a look-up failed\n");
        return 1;
    }
    std::printf("bench_ring --stats-cost: %s segment: topic_stats %.3f ms, Reader::open %.3f ms (baseline), "
                "ratio %.3f (best of 5 x 40)\n", human(spec.slot_size * spec.slot_count).c_str(), stats, reader,
                stats / reader);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<size_t> sizes{1024, 1048576, 6291456};
    bool quick = false;
    long pace_override = -1;
    bool same_cpu = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--quick") quick = true;
        if (a == "--same-cpu") same_cpu = true;
        if (a == "--pace-us" && i + 1 < argc) pace_override = std::atol(argv[++i]);
        if (a == "--sizes" && i + 1 < argc) {
            sizes.clear();
            std::string s = argv[++i];
            for (size_t at = 0; at < s.size();) {
                size_t c = s.find(',', at);
                sizes.push_back(std::strtoull(s.substr(at, c - at).c_str(), nullptr, 10));
                at = c == std::string::npos ? s.size() : c + 1;
            }
        }
    }
    const std::string prefix = "bench" + std::to_string(::getpid());
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--take-cost") return take_cost(prefix);
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--stats-cost") return stats_cost(prefix);
    if (same_cpu) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(0, &set);
        if (sched_setaffinity(0, sizeof(set), &set) != 0) std::perror("sched_setaffinity");
    }
    double load[3] = {0, 0, 0};
    if (FILE* f = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = -1;
        std::fclose(f);
    }
    std::printf("bench_ring: reader in a separate process (fork), %u cores%s, loadavg %.2f %.2f "
                "%.2f\n", std::thread::hardware_concurrency(),
                same_cpu ? ", writer and reader pinned to CPU 0" : "", load[0], load[1], load[2]);
    std::printf("| size | path | frame gap us | latency p50 us | p99 us | max us | frames | "
                "lockstep frames/s | lockstep GB/s | live writer frames/s | live reader frames/s "
                "| memcpy GB/s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<std::string> copy_rows;
    for (size_t size : sizes) {
        const double mc = memcpy_gbps(size, quick ? 0.1 : 0.3);
        const uint64_t lat_frames = quick ? 200 : size <= 4096 ? 5000 : size <= 2097152 ? 1000 : 300;
        auto pace = size <= 4096 ? 300us : size <= 2097152 ? 1500us : 8000us;
        if (pace_override >= 0) pace = std::chrono::microseconds(pace_override);
        const uint64_t tp_frames = quick ? 200 : size <= 4096 ? 200000 : size <= 2097152 ? 2000 : 400;
        for (bool copy : {false, true}) {
            Case c{size, copy};
            Run lat = run(prefix, c, Phase::kLatency, lat_frames, pace);
            Run tp = run(prefix, c, Phase::kThroughput, tp_frames, 0us);
            Run live = run(prefix, c, Phase::kLive, tp_frames, 0us);
            double fps = tp.frames / tp.seconds;
            double wfps = tp_frames / live.writer_seconds;
            double rfps = live.frames / live.seconds;
            std::printf("| %s | %s | %ld | %.1f | %.1f | %.1f | %zu | %.0f | %.2f | %.0f | %.0f | "
                        "%.2f |\n",
                        human(size).c_str(), copy ? "copy" : "zero-copy",
                        static_cast<long>(pace.count()), pct(lat.lat, 0.5),
                        pct(lat.lat, 0.99), pct(lat.lat, 1.0), lat.lat.size(), fps,
                        fps * size / 1e9, wfps, rfps, mc);
            std::fflush(stdout);
        }
        const double mc2 = memcpy_gbps(size, quick ? 0.1 : 0.3, 2);
        const double pub = publish_gbps(prefix, size, quick ? 0.1 : 0.3);
        copy_rows.push_back(fmt::format("| {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |", human(size),
                                        pub, mc, mc / pub, mc2));
    }
    std::printf("\nCopy path, writer side alone: publish() vs memcpy of the same size\n");
    std::printf("| size | publish() GB/s | memcpy GB/s | publish time / memcpy time | "
                "memcpy into 2 alternating buffers GB/s |\n|---|---|---|---|---|\n");
    for (auto& r : copy_rows) std::printf("%s\n", r.c_str());
    return 0;
}
