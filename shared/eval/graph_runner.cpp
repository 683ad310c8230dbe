#include "shared/eval/graph_runner.hpp"

#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>

#include <unistd.h>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "shared/eval/logged_run.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"

namespace holo::eval {
namespace {

using namespace std::chrono_literals;

struct TimingReader {
    std::string topic;
    ring::TypedReader<msgs::NodeTiming> reader;
};

// Attaches (live) to every NodeTiming ring of the prefix not attached yet.
void attach_timing_readers(const std::string& prefix, std::vector<TimingReader>& readers) {
    auto topics = ring::list_topics(prefix);
    if (!topics) return;
    for (const auto& t : *topics) {
        if (t.type.name != msgs::NodeTiming::kTypeName) continue;
        bool have = false;
        for (const auto& r : readers) have |= r.topic == t.topic;
        if (have) continue;
        auto r = ring::TypedReader<msgs::NodeTiming>::open(prefix, t.topic, ring::Mode::kLive);
        if (r) readers.push_back({t.topic, std::move(r).value()});
    }
}

void drain(std::vector<TimingReader>& readers, std::vector<TimingRecord>& out) {
    for (auto& r : readers) {
        while (auto s = r.reader.wait(0ns)) out.push_back({r.topic, s->msg()});
    }
}

// CPU time (user + system) of a process in milliseconds, or < 0 when it cannot be read.
double process_cpu_ms(pid_t pid) {
    char path[64];
    std::snprintf(path, sizeof(path), "/proc/%d/stat", int(pid));
    FILE* f = std::fopen(path, "r");
    if (!f) return -1.0;
    char buf[1024];
    size_t n = std::fread(buf, 1, sizeof(buf) - 1, f);
    std::fclose(f);
    buf[n] = 0;
    const char* p = std::strrchr(buf, ')');  // the command name may hold spaces
    if (!p) return -1.0;
    unsigned long long utime = 0, stime = 0;
    // After ") ": state(3) ... utime is field 14, stime 15 (1-based over the whole line).
    if (std::sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &utime, &stime) != 2)
        return -1.0;
    static const double tick_ms = 1000.0 / double(::sysconf(_SC_CLK_TCK));
    return double(utime + stime) * tick_ms;
}

// Writer pid and CPU time of every ring of the prefix, by topic.
std::map<std::string, std::pair<int32_t, double>> sample_cpu(const std::string& prefix) {
    std::map<std::string, std::pair<int32_t, double>> out;
    auto topics = ring::list_topics(prefix);
    if (!topics) return out;
    for (const auto& t : *topics) {
        // timing/<node> rings are written by the node that writes its data ring too.
        if (t.writer_pid <= 0 || !t.writer_alive || t.topic.rfind("timing/", 0) == 0) continue;
        double ms = process_cpu_ms(t.writer_pid);
        if (ms >= 0.0) out[t.topic] = {t.writer_pid, ms};
    }
    return out;
}

// The camera gate (see CameraGate): one lockstep reader per camera ring.
class Gate {
public:
    Result<void> attach(const std::string& prefix, const CameraGate& cfg) {
        cfg_ = cfg;
        prefix_ = prefix;
        for (const auto& t : cfg.cameras) {
            auto r = ring::Reader::open(prefix, t, ring::type_id<msgs::RgbdFrame>(), ring::Mode::kLockstep);
            if (!r) {
                readers_.clear();
                return r.error();
            }
            readers_.push_back(std::move(r).value());
        }
        since_ = std::chrono::steady_clock::now();
        return ok();
    }
    bool active() const { return !readers_.empty(); }
    /// Lets the next frame through when every chain finished the current one (or on timeout).
    void poll(GraphResult& out) {
        if (readers_.empty()) return;
        // Frame N of every camera must have been published (a driver that ended stops the gate).
        uint64_t min_out = UINT64_MAX;
        for (const auto& t : cfg_.after) {
            auto st = ring::topic_stats(prefix_, t);
            min_out = std::min<uint64_t>(min_out, st ? st->published : 0);
        }
        const bool done = min_out >= taken_ + 1;
        const bool late = std::chrono::steady_clock::now() - since_ > cfg_.timeout;
        if (!done && !late) return;
        for (auto& r : readers_) {
            auto s = r.wait(std::chrono::nanoseconds(0));
            (void)s;  // taking it is the permission; the pixels are not needed
        }
        ++taken_;
        ++out.gate_frames;
        if (!done) ++out.gate_timeouts;
        since_ = std::chrono::steady_clock::now();
    }

private:
    CameraGate cfg_;
    std::string prefix_;
    std::vector<ring::Reader> readers_;
    uint64_t taken_ = 0;
    std::chrono::steady_clock::time_point since_;
};

}  // namespace

Result<GraphResult> run_graph(const GraphRun& run) {
    std::vector<std::string> argv = {run.holo_launch.string(), run.launch_file.string()};
    argv.insert(argv.end(), run.args.begin(), run.args.end());
    argv.insert(argv.end(), {"--prefix", run.prefix, "--name", run.prefix});
    process::SpawnOptions options;
    options.argv = std::move(argv);
    options.log_to(run.log, /*append=*/true);
    auto child = process::spawn(options);  // stopped (SIGTERM, 5 s, SIGKILL) on any early return
    if (!child) return child.error();
    auto fail = [&](const std::string& what) -> Error {
        if (run.before_stop) run.before_stop(run.prefix);
        child->terminate(10s, SIGINT);  // SIGINT: the launcher's clean stop
        return make_error("{} (launch {}); log {}:\n{}", what, run.launch_file.string(),
                          run.log.string(), tail_of(run.log, 12));
    };

    const auto start = std::chrono::steady_clock::now();
    Gate gate;
    std::optional<ring::Reader> views;
    while (!views) {
        if (run.gate.enabled() && !gate.active()) {
            if (auto g = gate.attach(run.prefix, run.gate); !g) {
                if (!child->running())
                    return fail(fmt::format("holo-launch exited with {} before the camera rings appeared",
                                            child->status().shell_code()));
                if (std::chrono::steady_clock::now() - start > run.attach_timeout)
                    return fail("camera gate: " + g.error().message);
                std::this_thread::sleep_for(5ms);
                continue;
            }
        }
        auto r = ring::Reader::open(run.prefix, run.views_topic, ring::type_id<msgs::HdrViews>(),
                                    ring::Mode::kLockstep);
        if (r) {
            views.emplace(std::move(r).value());
            break;
        }
        if (!child->running())
            return fail(fmt::format("holo-launch exited with {} before {} appeared",
                                    child->status().shell_code(), run.views_topic));
        if (std::chrono::steady_clock::now() - start > run.attach_timeout)
            return fail(fmt::format("ring {} did not appear: {}", run.views_topic, r.error().message));
        std::this_thread::sleep_for(20ms);
    }

    GraphResult out;
    std::vector<TimingReader> timing;
    std::optional<ring::TypedReader<msgs::PointCloud>> cloud;
    auto last_scan = std::chrono::steady_clock::now() - 1h;
    uint64_t newest = 0;
    bool any = false;
    std::map<std::string, std::pair<int32_t, double>> cpu_start;
    bool cpu_started = false;
    uint64_t cpu_first_index = 0;
    while (!any || newest < run.last_seq) {
        auto now = std::chrono::steady_clock::now();
        if (stop_requested()) return fail("stopped by a signal");
        if (now - start > run.timeout)
            return fail(fmt::format("timeout after {} s at frame {} of {}", run.timeout.count(),
                                    newest, run.last_seq));
        if (now - last_scan > 500ms) {  // nodes create their timing rings as they start
            attach_timing_readers(run.prefix, timing);
            if (!cloud && !run.cloud_topic.empty())
                if (auto c = ring::TypedReader<msgs::PointCloud>::open(run.prefix, run.cloud_topic, ring::Mode::kLive); c)
                    cloud.emplace(std::move(c).value());
            last_scan = now;
        }
        drain(timing, out.timings);
        if (cloud)
            while (auto c = cloud->wait(0ns)) out.cloud_points[c->msg().header.seq] = c->msg().count;
        gate.poll(out);
        auto s = views->wait(gate.active() ? 2ms : 50ms);
        if (!s) {
            if (!child->running())
                return fail(fmt::format("holo-launch exited with {} at frame {} of {}",
                                        child->status().shell_code(), newest, run.last_seq));
            continue;
        }
        if (s->size() < sizeof(msgs::HdrViews)) continue;
        msgs::HdrViews h;
        std::memcpy(&h, s->data().data(), sizeof(h));
        newest = h.header.seq;
        any = true;
        out.delivered.push_back(h.header.seq);
        out.publish_ns.push_back(s->publish_ns());
        if (!cpu_started && h.header.seq >= run.cpu_from_seq) {
            cpu_start = sample_cpu(run.prefix);
            cpu_started = true;
            cpu_first_index = out.delivered.size();
        }
        if (cpu_started && h.header.seq >= run.last_seq && out.cpu_ms.empty()) {
            for (const auto& [topic, at] : sample_cpu(run.prefix)) {
                auto it = cpu_start.find(topic);
                if (it != cpu_start.end() && it->second.first == at.first) out.cpu_ms[topic] = at.second - it->second.second;
            }
            out.cpu_frames = out.delivered.size() - cpu_first_index;
        }
        if (run.wanted.count(h.header.seq)) {
            auto vs = views_from_message(s->data().data(), s->size());
            if (!vs) return fail(vs.error().message);
            out.views[h.header.seq] = std::move(vs).value();
        }
        s->release();
        if (run.on_frame) run.on_frame(h.header.seq);
        if (run.on_frame_action) run.on_frame_action(h.header.seq, run.prefix);
    }
    // Let the timings of the last frame arrive, then stop cleanly.
    std::this_thread::sleep_for(100ms);
    drain(timing, out.timings);
    out.views_missed = views->missed();
    for (auto& t : timing) out.timing_missed += t.reader.raw().missed();
    views.reset();
    timing.clear();
    if (run.before_stop) run.before_stop(run.prefix);
    out.launch_exit = child->terminate(15s, SIGINT).shell_code();
    return out;
}

GraphRun base_graph_run(const std::filesystem::path& holo_launch, const std::filesystem::path& launch_file,
                        const GraphConfig& gc) {
    GraphRun run;
    run.holo_launch = holo_launch;
    run.launch_file = launch_file;
    run.views_topic = gc.views_topic;
    run.cloud_topic = gc.cloud_topic;
    run.gate.cameras = gc.gate_cameras;
    run.gate.after = gc.gate_after;
    return run;
}

std::map<std::string, std::string> graph_arg_values(const std::filesystem::path& exhibit, int frames, int start,
                                                    const GraphConfig& gc, int view_size) {
    return {{"exhibit", exhibit.string()},
            {"frames", std::to_string(frames)},
            {"start", std::to_string(start)},
            {"bg", std::to_string(gc.background_frames)},
            {"size", std::to_string(view_size)}};
}

}  // namespace holo::eval
