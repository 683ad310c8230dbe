// bench_dds: what dds_bridge costs when a frame crosses from one process to another over DDS on
// the loopback interface, against the shm ring and plain memcpy of the same frame, in one run.
//
//   bench_dds [--frames N] [--pace-us N] [--cases rgbd,views]
//
// Frames: a 640 x 360 RgbdFrame (rgb8 + 32FC1, 1.6 MB) and the tracer's HdrViews at 4 x 512^2
// (32FC3 views + mono8 coverage, 13.6 MB), as real slots (msgs/ layout), pixels from an LCG.
// Every path starts from the frame in the sender's private memory and ends with it readable in
// the receiver's memory, every byte then read once (a 64-bit sum):
//  - memcpy: one process copying the frame between two private buffers (GB/s).
//  - ring: the sender memcpys into a slot and commits; the receiver (a fork()ed process, lockstep
//    reader) reads it in place (zero-copy).
//  - dds: the bridge's own code path: slot_codec::encode (ROS 2 CDR per part), one DDS write per
//    part (dds_cdr: Cyclone, XCDR1, configs/dds/loopback.xml), and in the receiving process
//    (fork()ed, its own participant, so the bytes go through UDP on lo) take, Assembler,
//    slot_codec::decode into a slot buffer. QoS `lockstep` (reliable, keep all, 5 samples of
//    reader history) and `sensor` (ROS 2's sensor data QoS: best effort, keep last 5).
// Latency: frames sent with a gap (--pace-us) so nothing queues; one-way time from the sender's
// clock before its copy / encode (stamped into the message header) to the receiver's clock after
// the frame is readable and read; CLOCK_MONOTONIC on one machine. Throughput: frames sent back to
// back; frames/s = frames delivered / (last arrival - first send). A best-effort run reports how
// many of the frames sent arrived whole.

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/render.hpp"
#include "nodes/dds_bridge/dds_cdr.hpp"
#include "nodes/dds_bridge/slot_codec.hpp"
#include "shared/core/fd_io.hpp"
#include "shared/ring/ring.hpp"
#include "shared/bench/bench_util.hpp"
#include "shared/shm/shm.hpp"

namespace {

using namespace holo;
using namespace std::chrono_literals;
using Bytes = std::vector<uint8_t>;

volatile uint64_t g_sink;

using bench::touch;

/// True when `fd` has a byte to read (the parent's "done" on the control pipe).
bool readable(int fd) {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
}

struct Frame {
    std::string name;
    bag::SlotType type;
    Bytes slot;
};

void fill(Bytes& b, size_t from, uint32_t seed) {
    uint32_t x = seed;
    for (size_t i = from; i < b.size(); ++i) {
        x = x * 1664525u + 1013904223u;
        b[i] = uint8_t(x >> 24);
    }
}

Frame rgbd() {
    msgs::RgbdFrame f{};
    const size_t size = msgs::rgbd_frame_size(640, 360, &f);
    msgs::set_frame_id(f.header, "cam0");
    f.info.width = 640;
    f.info.height = 360;
    Bytes b(size);
    fill(b, 0, 1);
    std::memcpy(b.data(), &f, sizeof f);
    return {"RgbdFrame 640x360", bag::slot_type_of<msgs::RgbdFrame>(), std::move(b)};
}

Frame views() {
    msgs::HdrViews v{};
    const size_t size = msgs::hdr_views_size(512, 512, &v);
    msgs::set_frame_id(v.header, "world");
    Bytes b(size);
    fill(b, 0, 2);
    std::memcpy(b.data(), &v, sizeof v);
    return {"HdrViews 4x512^2", bag::slot_type_of<msgs::HdrViews>(), std::move(b)};
}

constexpr size_t kSeqAt = offsetof(msgs::Header, seq), kStampAt = offsetof(msgs::Header, stamp_ns);

void stamp(uint8_t* slot, uint64_t seq) {
    std::memcpy(slot + kSeqAt, &seq, 8);
    const int64_t t = shm::now_ns();
    std::memcpy(slot + kStampAt, &t, 8);
}

/// What the receiver saw of one frame.
struct Arrival {
    uint64_t seq;
    int64_t latency_ns;
    int64_t at_ns;
};

enum class Path { kRing, kDdsLockstep, kDdsSensor };
const char* path_name(Path p) {
    return p == Path::kRing ? "ring (zero-copy)" : p == Path::kDdsLockstep ? "dds, lockstep QoS" : "dds, sensor QoS";
}

uint32_t g_domain = 0;
std::string g_config;
const std::string kTopic = "bench/frame";

std::string topic_of(const dds_bridge::Part& part) { return dds::dds_topic_name(kTopic + part.suffix).value(); }
std::string type_of(const dds_bridge::Part& part) { return dds::dds_type_name(part.ros_type).value(); }

std::vector<dds::Writer> make_writers(dds::Participant& p, const std::vector<dds_bridge::Part>& parts, const dds::Qos& q) {
    std::vector<dds::Writer> out;
    for (const auto& part : parts) {
        auto w = dds::Writer::create(p, topic_of(part), type_of(part), q);
        if (!w) {
            std::fprintf(stderr, "writer: %s\n", w.error().message.c_str());
            std::exit(1);
        }
        out.push_back(std::move(*w));
    }
    return out;
}

dds::Qos qos_of(Path p) {
    dds::Qos q;
    q.profile = p == Path::kDdsSensor ? dds::QosProfile::kSensor : dds::QosProfile::kLockstep;
    q.max_blocking = 1000ms;
    return q;
}

// The receiving process: reports every frame it got on out_fd once the parent said "done" on
// ctl_fd and nothing more came for a while (or every expected frame arrived).
[[noreturn]] void receiver_main(const Frame& f, Path path, const std::string& prefix, uint64_t expected, int ready_fd,
                                int ctl_fd, int out_fd) {
    std::vector<Arrival> got;
    got.reserve(expected);
    uint64_t sum = 0;
    char one = 1;
    bool done = false;
    auto idle_since = std::chrono::steady_clock::now();
    auto finished = [&] {
        if (!done && readable(ctl_fd)) done = true;
        return got.size() >= expected ||
               (done && std::chrono::steady_clock::now() - idle_since > 1500ms);
    };
    // A frame of n bytes at p: read all of it, then record its seq and latency.
    auto arrived = [&](const uint8_t* p, size_t n) {
        sum += touch(p, n);
        const int64_t t = shm::now_ns();
        uint64_t seq;
        int64_t st;
        std::memcpy(&seq, p + kSeqAt, 8);
        std::memcpy(&st, p + kStampAt, 8);
        got.push_back({seq, t - st, t});
        idle_since = std::chrono::steady_clock::now();
    };
    if (path == Path::kRing) {
        auto r = ring::Reader::open(prefix, kTopic, ring::TypeId{f.type.name, f.type.version, f.type.hash},
                                    ring::Mode::kLockstep);
        if (!r) {
            std::fprintf(stderr, "reader: %s\n", r.error().message.c_str());
            ::_exit(2);
        }
        fdio::write_all(ready_fd, &one, 1);
        while (!finished()) {
            auto s = r->wait(50ms);
            if (!s) continue;
            arrived(reinterpret_cast<const uint8_t*>(s->data().data()), s->size());
        }
    } else {
        auto pp = dds::Participant::create(g_domain, g_config);
        if (!pp) {
            std::fprintf(stderr, "participant: %s\n", pp.error().message.c_str());
            ::_exit(2);
        }
        const auto parts = dds_bridge::parts_of(f.type);
        std::vector<std::optional<dds::Reader>> readers;
        std::vector<const dds::Reader*> rs;
        for (const auto& part : parts) {
            readers.emplace_back();
            if (!part.needed) continue;
            auto r = dds::Reader::create(*pp, topic_of(part), type_of(part), qos_of(path));
            if (!r) {
                std::fprintf(stderr, "reader: %s\n", r.error().message.c_str());
                ::_exit(2);
            }
            readers.back().emplace(std::move(*r));
        }
        for (const auto& r : readers)  // after the vector stopped growing
            if (r) rs.push_back(&*r);
        auto ws = dds::WaitSet::create(*pp, rs);
        if (!ws) ::_exit(2);
        dds_bridge::Assembler asm_(parts);
        std::vector<std::byte> slot(f.slot.size());
        fdio::write_all(ready_fd, &one, 1);
        while (!finished()) {
            ws->wait(50ms);
            for (size_t i = 0; i < readers.size(); ++i) {
                if (!readers[i]) continue;
                while (auto b = readers[i]->take()) {
                    auto frame = asm_.add(i, std::move(*b));
                    if (!frame) continue;
                    std::vector<const Bytes*> ptrs;
                    for (const auto& p : *frame) ptrs.push_back(p.empty() ? nullptr : &p);
                    auto n = dds_bridge::decode(f.type, ptrs, slot);
                    if (!n) {
                        std::fprintf(stderr, "decode: %s\n", n.error().message.c_str());
                        continue;
                    }
                    arrived(reinterpret_cast<const uint8_t*>(slot.data()), *n);
                }
            }
        }
    }
    g_sink = sum;
    const uint64_t n = got.size();
    fdio::write_all(out_fd, &n, sizeof n);
    fdio::write_all(out_fd, got.data(), n * sizeof(Arrival));
    ::_exit(0);
}

struct Run {
    std::vector<int64_t> latency_ns;
    uint64_t sent = 0, delivered = 0;
    double seconds = 0;  ///< first send to last arrival
};

/// One run of `frames` frames on `path`, with `pace` between sends (0: back to back).
Run run(const Frame& f, Path path, uint64_t frames, std::chrono::microseconds pace) {
    const std::string prefix = "benchdds" + std::to_string(::getpid());
    if (path == Path::kRing) {
        ring::TopicSpec spec{kTopic, ring::TypeId{f.type.name, f.type.version, f.type.hash}, f.slot.size(), 4};
        if (auto r = ring::create_segment(prefix, spec); !r) {
            std::fprintf(stderr, "create: %s\n", r.error().message.c_str());
            std::exit(1);
        }
    }
    int ready[2], ctl[2], out[2];
    if (::pipe(ready) != 0 || ::pipe(ctl) != 0 || ::pipe(out) != 0) std::exit(1);
    std::fflush(stdout);
    const pid_t child = ::fork();
    if (child == 0) {
        ::close(ready[0]);
        ::close(ctl[1]);
        ::close(out[0]);
        receiver_main(f, path, prefix, frames, ready[1], ctl[0], out[1]);
    }
    ::close(ready[1]);
    ::close(ctl[0]);
    ::close(out[1]);
    char one;
    fdio::read_all(ready[0], &one, 1);

    Bytes src = f.slot;
    Run res;
    int64_t t0 = 0;
    if (path == Path::kRing) {
        auto w = ring::Writer::open(prefix, kTopic, ring::TypeId{f.type.name, f.type.version, f.type.hash});
        if (!w) std::exit(1);
        std::this_thread::sleep_for(20ms);
        t0 = shm::now_ns();
        for (uint64_t i = 0; i < frames; ++i) {
            auto slot = w->acquire(5s);
            if (slot.empty()) continue;
            stamp(src.data(), i);  // the clock starts before the copy into the slot
            std::memcpy(slot.data(), src.data(), src.size());
            w->commit(src.size());
            ++res.sent;
            if (pace.count() > 0) std::this_thread::sleep_for(pace);
        }
    } else {
        auto pp = dds::Participant::create(g_domain, g_config);
        if (!pp) {
            std::fprintf(stderr, "participant: %s\n", pp.error().message.c_str());
            std::exit(1);
        }
        const auto parts = dds_bridge::parts_of(f.type);
        auto writers = make_writers(*pp, parts, qos_of(path));
        const auto until = std::chrono::steady_clock::now() + 20s;
        auto matched = [&] {
            for (size_t i = 0; i < parts.size(); ++i)
                if (parts[i].needed && writers[i].matched() < 1) return false;
            return true;
        };
        while (!matched() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(5ms);
        if (!matched()) std::fprintf(stderr, "dds: the receiver did not match within 20 s\n");
        std::this_thread::sleep_for(200ms);  // discovery settles (the receiver's readers see us too)
        std::vector<Bytes> enc;
        t0 = shm::now_ns();
        for (uint64_t i = 0; i < frames; ++i) {
            stamp(src.data(), i);  // the clock starts before encoding
            if (!dds_bridge::encode(f.type, src, enc)) std::exit(1);
            bool ok = true;
            for (size_t k = 0; k < enc.size(); ++k) {
                if (enc[k].empty()) continue;
                // Lockstep QoS: a write blocks while the reader's history is full (back-pressure).
                const auto deadline = std::chrono::steady_clock::now() + 10s;
                while (true) {
                    const bool retry = path == Path::kDdsLockstep;
                    auto r = writers[k].write(retry ? Bytes(enc[k]) : std::move(enc[k]));
                    if (r) break;
                    if (!retry || std::chrono::steady_clock::now() > deadline) {
                        ok = false;
                        break;
                    }
                }
            }
            res.sent += ok;
            if (pace.count() > 0) std::this_thread::sleep_for(pace);
        }
    }
    const char done = 1;
    fdio::write_all(ctl[1], &done, 1);
    uint64_t n = 0;
    fdio::read_all(out[0], &n, sizeof n);
    std::vector<Arrival> got(n);
    fdio::read_all(out[0], got.data(), n * sizeof(Arrival));
    int st = 0;
    ::waitpid(child, &st, 0);
    for (int fd : {ready[0], ctl[1], out[0]}) ::close(fd);
    if (path == Path::kRing) (void)ring::remove_segment(prefix, kTopic);
    res.delivered = n;
    int64_t last = t0;
    for (const Arrival& a : got) {
        res.latency_ns.push_back(a.latency_ns);
        last = std::max(last, a.at_ns);
    }
    res.seconds = double(last - t0) / 1e9;
    return res;
}

double memcpy_gbps(size_t size, double seconds_budget) {
    Bytes a(size), b(size);
    fill(a, 0, 3);
    std::memcpy(b.data(), a.data(), size);
    uint64_t iters = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double el = 0;
    do {
        for (int k = 0; k < 4; ++k) {
            a[0] = uint8_t(iters + k);
            std::memcpy(b.data(), a.data(), size);
            g_sink = g_sink + b[size / 2];
        }
        iters += 4;
        el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (el < seconds_budget);
    return double(iters) * double(size) / el / 1e9;
}

double pct_ms(std::vector<int64_t> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * double(v.size() - 1) + 0.5));
    return double(v[i]) / 1e6;
}

}  // namespace

int main(int argc, char** argv) {
    uint64_t frames = 100;
    long pace_us = -1;
    std::string cases = "rgbd,views";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc) frames = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--pace-us" && i + 1 < argc) pace_us = std::atol(argv[++i]);
        else if (a == "--cases" && i + 1 < argc) cases = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_dds [--frames N] [--pace-us N] [--cases rgbd,views]\n");
            return a == "--help" ? 0 : 2;
        }
    }
    std::signal(SIGPIPE, SIG_IGN);  // a receiver that got every frame leaves before the "done" byte
    g_domain = 170 + static_cast<uint32_t>(::getpid()) % 50;
    g_config = "file://" HOLO_SOURCE_DIR "/configs/dds/loopback.xml";
    double load[3] = {0, 0, 0};
    if (FILE* fl = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(fl, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = -1;
        std::fclose(fl);
    }
    std::printf("bench_dds: receiver in a separate process (fork), %u cores, loadavg %.2f %.2f %.2f, DDS domain %u, %s\n",
                std::thread::hardware_concurrency(), load[0], load[1], load[2], g_domain, g_config.c_str());
    std::printf("| frame | bytes | path | latency p50 ms | p99 ms | max ms | gap ms | back-to-back frames/s | MB/s | "
                "delivered / sent |\n|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<Frame> fs;
    if (cases.find("rgbd") != std::string::npos) fs.push_back(rgbd());
    if (cases.find("views") != std::string::npos) fs.push_back(views());
    for (const Frame& f : fs) {
        const double mc = memcpy_gbps(f.slot.size(), 0.3);
        std::printf("| %s | %zu | memcpy | %.3f | | | | %.0f | %.0f | |\n", f.name.c_str(), f.slot.size(),
                    double(f.slot.size()) / (mc * 1e9) * 1e3, mc * 1e9 / double(f.slot.size()), mc * 1e3);
        std::fflush(stdout);
        const auto pace = std::chrono::microseconds(pace_us >= 0 ? pace_us : f.slot.size() > 4'000'000 ? 150'000 : 50'000);
        for (Path p : {Path::kRing, Path::kDdsLockstep, Path::kDdsSensor}) {
            const Run lat = run(f, p, std::max<uint64_t>(frames / 2, 10), pace);
            const Run tp = run(f, p, frames, 0us);
            const double fps = tp.seconds > 0 ? double(tp.delivered) / tp.seconds : 0;
            std::printf("| %s | %zu | %s | %.3f | %.3f | %.3f | %.0f | %.1f | %.0f | %llu / %llu paced, %llu / %llu back to back |\n",
                        f.name.c_str(), f.slot.size(), path_name(p), pct_ms(lat.latency_ns, 0.5),
                        pct_ms(lat.latency_ns, 0.99), pct_ms(lat.latency_ns, 1.0), double(pace.count()) / 1e3, fps,
                        fps * double(f.slot.size()) / 1e6, (unsigned long long)lat.delivered,
                        (unsigned long long)lat.sent, (unsigned long long)tp.delivered, (unsigned long long)tp.sent);
            std::fflush(stdout);
        }
    }
    return 0;
}
