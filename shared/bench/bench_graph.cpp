// bench_graph: the whole exhibit graph, live, method by method in one run (docs/perf/graph.md).
//
// For each method (default ours, then ibl) it starts `holo-launch FILE method:=M loop:=true
// merge_sync:=stamp merge_deadline_ms:=40 pace_topic:=tracer/views ARGS...` (the live settings of launch/living_room.yaml and
// scripts/run_exhibit.sh; a later name:=value wins), waits for the first composed display frame,
// lets the graph warm up, then for --seconds reads
//   - every ring's publish counter (frames/s per topic; tracer/views = view sets delivered),
//   - every node process's CPU time and voluntary context switches from /proc/<pid>/ (CPU % of
//     one core; CPU ms per frame handled, frames from the launcher's port counters),
//   - every timing/<node> ring (each frame's msgs::NodeTiming, sampled live: per-node and
//     per-step wall-time mean and p95),
//   - the machine's busy share from /proc/stat (the machine is shared: others' load shows here),
//   - capture-to-screen latency: a thread blocked on compositor/display takes, for every display
//     frame of a new view set, CLOCK_MONOTONIC at its delivery minus its header's capture stamp
//     (the newest camera frame of the capture set the views were rendered from); p50 and p95,
// and stops the launch. A fixed CPU baseline (OpenCV GaussianBlur 5x5 on a 640x360 BGR image on
// one thread, and a 16 MiB memcpy) is timed before the first method and after each one, so the
// numbers can be scaled between runs and machines. Prints Markdown, ending with the CPU one view
// set costs (as run, and if every node handled each frame once) and what 2 idle cores would give.
//
//   bench_graph [--launch FILE] [--seconds S] [--warmup S] [--methods ours,ibl]
//               [--first-timeout S] [--log-dir DIR] [name:=value ...]
// Arguments name:=value go to every launch (e.g. eye_tracking:=true, view_size:=512).

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "msgs/render.hpp"
#include "shared/launch/control.hpp"
#include "shared/launch/model.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"


namespace {

using namespace holo;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Options {
    std::string launch_file = std::string(HOLO_SOURCE_DIR) + "/launch/synthetic.yaml";
    double seconds = 30, warmup = 8, first_timeout = 900;
    std::vector<std::string> methods{"ours", "ibl"};
    std::vector<std::string> args;
    std::string log_dir = "/tmp";
};

// ---- the fixed CPU baseline ----
double thread_cpu_s() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Baseline {
    double blur_ms = 0;      ///< one GaussianBlur 5x5 of 640x360 CV_8UC3, one thread (wall, median batch)
    double blur_cpu_ms = 0;  ///< the same in this thread's CPU time (what the nodes' CPU ms compare with)
    double memcpy_gbs = 0;   ///< 16 MiB memcpy
    std::string loadavg;
};

Baseline measure_baseline() {
    Baseline b;
    cv::setNumThreads(1);
    cv::Mat src(360, 640, CV_8UC3), dst;
    cv::randu(src, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::GaussianBlur(src, dst, {5, 5}, 0);
    std::vector<double> t, cpu;
    for (int rep = 0; rep < 5; ++rep) {
        auto t0 = Clock::now();
        const double c0 = thread_cpu_s();
        for (int i = 0; i < 40; ++i) cv::GaussianBlur(src, dst, {5, 5}, 0);
        t.push_back(seconds_since(t0) * 1e3 / 40);
        cpu.push_back((thread_cpu_s() - c0) * 1e3 / 40);
    }
    std::sort(t.begin(), t.end());
    std::sort(cpu.begin(), cpu.end());
    b.blur_ms = t[t.size() / 2];  // the median of 5 batches: less of others' bursts
    b.blur_cpu_ms = cpu[cpu.size() / 2];
    std::vector<char> a(16 << 20, 1), c(16 << 20);
    t.clear();
    for (int rep = 0; rep < 5; ++rep) {
        auto t0 = Clock::now();
        for (int i = 0; i < 8; ++i) {
            std::memcpy(c.data(), a.data(), a.size());
            a[size_t(i) * 4096] = c[size_t(i) * 8191];  // keep the copies observable
        }
        t.push_back(8.0 * double(a.size()) / seconds_since(t0) / 1e9);
    }
    std::sort(t.begin(), t.end());
    b.memcpy_gbs = t[t.size() / 2];
    std::ifstream la("/proc/loadavg");
    std::getline(la, b.loadavg);
    return b;
}

// ---- /proc ----
struct ProcTimes {
    double cpu_s = 0;
    double wakeups = 0;  ///< voluntary context switches: a node that sleeps per frame has a few per frame
    bool ok = false;
};

ProcTimes proc_times(int pid) {
    std::ifstream in(fmt::format("/proc/{}/stat", pid));
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ProcTimes t;
    const size_t close = s.rfind(')');
    if (close == std::string::npos) return t;
    std::istringstream w(s.substr(close + 2));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && (w >> field); ++i) {
        if (i == 14) utime = std::stoull(field);
        if (i == 15) stime = std::stoull(field);
    }
    t.cpu_s = double(utime + stime) / double(sysconf(_SC_CLK_TCK));
    std::ifstream st(fmt::format("/proc/{}/status", pid));
    for (std::string line; std::getline(st, line);)
        if (line.rfind("voluntary_ctxt_switches:", 0) == 0) t.wakeups = std::atof(line.c_str() + 24);
    t.ok = true;
    return t;
}

/// Busy and total jiffies of all CPUs (/proc/stat's first line).
std::pair<double, double> machine_jiffies() {
    std::ifstream in("/proc/stat");
    std::string cpu;
    in >> cpu;
    double v[8] = {};
    for (double& x : v) in >> x;
    const double idle = v[3] + v[4];
    double total = 0;
    for (double x : v) total += x;
    return {total - idle, total};
}

/// The launcher's child processes by node name (the `--name NAME` of their command line).
std::map<std::string, int> node_pids(int launcher) {
    std::map<std::string, int> out;
    for (const auto& e : fs::directory_iterator("/proc")) {
        const std::string d = e.path().filename().string();
        if (d.empty() || !std::isdigit(static_cast<unsigned char>(d[0]))) continue;
        std::ifstream st(e.path() / "stat");
        std::string s((std::istreambuf_iterator<char>(st)), std::istreambuf_iterator<char>());
        const size_t close = s.rfind(')');
        if (close == std::string::npos) continue;
        std::istringstream w(s.substr(close + 2));
        std::string state;
        int ppid = 0;
        w >> state >> ppid;
        if (ppid != launcher) continue;
        std::ifstream cl(e.path() / "cmdline");
        std::string cmd((std::istreambuf_iterator<char>(cl)), std::istreambuf_iterator<char>());
        std::vector<std::string> argv;
        for (size_t i = 0; i < cmd.size();) {
            const size_t z = cmd.find('\0', i);
            argv.push_back(cmd.substr(i, z == std::string::npos ? std::string::npos : z - i));
            if (z == std::string::npos) break;
            i = z + 1;
        }
        for (size_t i = 0; i + 1 < argv.size(); ++i)
            if (argv[i] == "--name") out[argv[i + 1]] = std::stoi(d);
    }
    return out;
}

/// Frames each node handled, from `holo node list -v`'s port counters: the larger of what its first
/// input port received and what its first output port (timing topics aside) wrote. Exact, where
/// the timing samples are taken live and may skip a frame when two land between polls. (An eye
/// tracker reads every camera frame but writes only when it sees a face; the merger writes more
/// clouds than one camera sends frames; the tracer renders once per cloud it receives.)
std::map<std::string, uint64_t> frames_handled(const std::string& launch_name) {
    std::map<std::string, uint64_t> out;
    auto sock = launch::select_socket(launch_name, "");
    if (!sock) return out;
    auto reply = launch::request(*sock, "list -v", 10.0);
    if (!reply || !reply->ok) return out;
    std::istringstream lines(reply->text);
    std::string node;
    std::map<std::string, bool> seen_in, seen_out;
    for (std::string l; std::getline(lines, l);) {
        std::istringstream w(l);
        std::string first;
        w >> first;
        if (!l.empty() && l[0] != ' ') {
            node = first;
            continue;
        }
        if (first != "port") continue;
        std::string port, dir, topic, count_word;
        uint64_t count = 0;
        w >> port >> dir >> topic >> count_word >> count;
        if (topic.rfind("timing/", 0) == 0) continue;
        bool& seen = dir == "out" ? seen_out[node] : seen_in[node];
        if (seen) continue;
        seen = true;
        out[node] = std::max(out[node], count);
    }
    return out;
}

// ---- statistics ----
struct Series {
    std::vector<double> v;
    double mean() const {
        double s = 0;
        for (double x : v) s += x;
        return v.empty() ? 0.0 : s / double(v.size());
    }
    double quantile(double q) const {
        if (v.empty()) return 0.0;
        std::vector<double> s = v;
        std::sort(s.begin(), s.end());
        return s[std::max<size_t>(size_t(std::ceil(q * double(s.size()))), 1) - 1];
    }
    double p95() const { return quantile(0.95); }
    double p50() const { return quantile(0.50); }
};

struct NodeResult {
    double cpu_pct = 0;     ///< of one core
    double out_hz = -1;     ///< frames handled per second (frames_handled; -1: unknown)
    double wakeups_hz = 0;  ///< voluntary context switches of the main thread (the spin loop) per second
    Series total_ms;        ///< NodeTiming.total_ms per frame (timed steps only)
    /// Frames the node produced: those in which its `publish` step ran, else every timed frame
    /// (the tracer also times spins that only build an input pyramid).
    size_t own_frames() const {
        for (const auto& [n, s] : steps)
            if (n == "publish") return s.v.size();
        return total_ms.v.size();
    }
    std::vector<std::pair<std::string, Series>> steps;  ///< in first-seen order
    Series& step(const std::string& name) {
        for (auto& [n, s] : steps)
            if (n == name) return s;
        steps.emplace_back(name, Series{});
        return steps.back().second;
    }
};

struct MethodResult {
    std::string method;
    bool ok = false;
    std::string error;
    double dt = 0;
    std::map<std::string, double> topic_hz;
    std::map<std::string, NodeResult> nodes;
    double machine_busy_pct = 0;  ///< both cores together = 100
    double graph_cpu_pct = 0;     ///< sum over the graph's processes (one core = 100)
    double bench_cpu_pct = 0;
    Series latency_ms;            ///< capture stamp to display delivery, one per new view set shown
    Baseline after;
};

/// Capture-to-screen latency: a thread blocked on compositor/display; for each display frame of a
/// view set not seen before (a recompose of stale views repeats the header), now minus the
/// header's capture stamp (both CLOCK_MONOTONIC). The first delivery (the frame already there when
/// the reader attaches) is not counted. Joined by finish() or the destructor.
class LatencyProbe {
public:
    explicit LatencyProbe(const std::string& prefix) {
        const ring::TypeId type{std::string(msgs::DisplayFrame::kTypeName), msgs::DisplayFrame::kVersion,
                                msgs::type_hash<msgs::DisplayFrame>()};
        auto rd = ring::Reader::open(prefix, "compositor/display", type, ring::Mode::kLive);
        if (!rd) {
            error_ = rd.error().message;
            return;
        }
        thread_ = std::thread([this, reader = std::move(*rd)]() mutable {
            bool first = true;
            int64_t last_stamp = 0;
            while (!stop_.load(std::memory_order_relaxed)) {
                auto s = reader.wait(std::chrono::milliseconds(50));
                if (!s) continue;
                timespec ts;
                clock_gettime(CLOCK_MONOTONIC, &ts);
                const int64_t now = int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
                if (s->size() < sizeof(msgs::Header)) continue;
                msgs::Header h;
                std::memcpy(&h, s->data().data(), sizeof(h));
                if (first || h.stamp_ns <= 0 || h.stamp_ns == last_stamp) {
                    first = false;
                    last_stamp = h.stamp_ns;
                    continue;
                }
                last_stamp = h.stamp_ns;
                ms_.v.push_back(double(now - h.stamp_ns) * 1e-6);
            }
        });
    }
    ~LatencyProbe() { stop(); }
    Series finish() {
        stop();
        return std::move(ms_);
    }
    const std::string& error() const { return error_; }

private:
    void stop() {
        stop_.store(true);
        if (thread_.joinable()) thread_.join();
    }
    std::atomic<bool> stop_{false};
    std::thread thread_;
    Series ms_;
    std::string error_;
};

/// holo-launch for one method, its output in `log`. SIGINT (the launcher's clean stop), then
/// SIGKILL after 30 s, when it goes.
Result<process::Child> spawn_launch(const Options& o, const std::string& method, const std::string& name,
                                    const std::string& log) {
    process::SpawnOptions so;
    so.argv = {launch::self_dir() + "/holo-launch", o.launch_file, "method:=" + method, "loop:=true",
               "merge_sync:=stamp", "merge_deadline_ms:=40", "pace_topic:=tracer/views"};
    for (const auto& x : o.args) so.argv.push_back(x);
    for (const char* x : {"--name", name.c_str(), "--prefix", name.c_str()}) so.argv.push_back(x);
    so.log_to(log);
    so.stop_grace = std::chrono::seconds(30);
    auto child = process::spawn(so);
    if (!child) return child.error();
    std::string shown;
    for (size_t i = 1; i < so.argv.size(); ++i) shown += " " + so.argv[i];
    std::printf("launch:%s (log %s)\n", shown.c_str(), log.c_str());
    std::fflush(stdout);
    return child;
}

void stop_launch(process::Child& launcher) { launcher.terminate(std::chrono::seconds(30), SIGINT); }

uint64_t published(const std::string& prefix, const std::string& topic) {
    auto s = ring::topic_stats(prefix, topic);
    return s ? s->published : 0;
}

MethodResult run_method(const Options& o, const std::string& method) {
    MethodResult r;
    r.method = method;
    const std::string name = fmt::format("bench_graph_{}_{}", getpid(), method);
    const std::string log = fmt::format("{}/{}.log", o.log_dir, name);
    auto started = spawn_launch(o, method, name, log);
    if (!started) {
        r.error = "cannot start holo-launch: " + started.error().message;
        return r;
    }
    process::Child& launcher = *started;
    const auto t_start = Clock::now();
    while (published(name, "compositor/display") == 0) {
        if (!launcher.running() || seconds_since(t_start) > o.first_timeout) {
            r.error = fmt::format("no display frame after {:.0f} s (see {})", seconds_since(t_start), log);
            stop_launch(launcher);
            return r;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    std::printf("  first display frame after %.1f s; warm-up %.0f s, then %.0f s measured\n", seconds_since(t_start),
                o.warmup, o.seconds);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::duration<double>(o.warmup));

    const ring::TypeId timing_type{std::string(msgs::NodeTiming::kTypeName), msgs::NodeTiming::kVersion,
                                   msgs::type_hash<msgs::NodeTiming>()};
    std::vector<ring::Reader> readers;
    std::map<std::string, uint64_t> pub0;
    auto topics = ring::list_topics(name);
    if (!topics) {
        r.error = topics.error().message;
        stop_launch(launcher);
        return r;
    }
    for (const auto& t : *topics) {
        if (t.topic.rfind("timing/", 0) == 0)
            if (auto rd = ring::Reader::open(name, t.topic, timing_type, ring::Mode::kLive)) readers.push_back(std::move(*rd));
    }
    // Drain what is there, so only frames of the window count.
    for (auto& rd : readers)
        while (rd.wait(std::chrono::nanoseconds(0))) {}
    LatencyProbe latency(name);
    if (!latency.error().empty()) std::printf("  no latency probe: %s\n", latency.error().c_str());
    const auto pids = node_pids(launcher.pid());
    const auto out0 = frames_handled(name);
    std::map<std::string, ProcTimes> cpu0;
    for (const auto& [n, p] : pids) cpu0[n] = proc_times(p);
    const ProcTimes self0 = proc_times(getpid());
    const auto mach0 = machine_jiffies();
    for (const auto& t : *topics) pub0[t.topic] = t.published;
    const auto t0 = Clock::now();

    while (seconds_since(t0) < o.seconds) {
        for (auto& rd : readers)
            while (auto s = rd.wait(std::chrono::nanoseconds(0))) {
                if (s->size() < sizeof(msgs::NodeTiming)) continue;
                msgs::NodeTiming m;
                std::memcpy(&m, s->data().data(), sizeof(m));
                NodeResult& nr = r.nodes[std::string(m.node, strnlen(m.node, sizeof(m.node)))];
                nr.total_ms.v.push_back(m.total_ms);
                // A step counts in the frames it ran in (a node times only some steps per spin:
                // the tracer builds an input pyramid per camera frame, renders per cloud).
                for (uint32_t i = 0; i < m.step_count && i < uint32_t(msgs::NodeTiming::kMaxSteps); ++i) {
                    Series& st = nr.step(std::string(m.step_name[i], strnlen(m.step_name[i], sizeof(m.step_name[i]))));
                    if (m.step_ms[i] > 0.0) st.v.push_back(m.step_ms[i]);
                }
            }
        std::this_thread::sleep_for(std::chrono::milliseconds(3));
        if (!launcher.running()) {
            r.error = fmt::format("the launch ended during the measurement (see {})", log);
            return r;
        }
    }
    r.dt = seconds_since(t0);
    r.latency_ms = latency.finish();
    const auto mach1 = machine_jiffies();
    for (const auto& [n, c] : frames_handled(name))
        if (out0.count(n) && c >= out0.at(n)) r.nodes[n].out_hz = double(c - out0.at(n)) / r.dt;
    for (const auto& [n, p] : pids) {
        const ProcTimes c1 = proc_times(p);
        if (c1.ok && cpu0[n].ok) {
            r.nodes[n].cpu_pct = 100.0 * (c1.cpu_s - cpu0[n].cpu_s) / r.dt;
            r.nodes[n].wakeups_hz = (c1.wakeups - cpu0[n].wakeups) / r.dt;
            r.graph_cpu_pct += r.nodes[n].cpu_pct;
        }
    }
    r.bench_cpu_pct = 100.0 * (proc_times(getpid()).cpu_s - self0.cpu_s) / r.dt;
    r.machine_busy_pct = 100.0 * (mach1.first - mach0.first) / std::max(1.0, mach1.second - mach0.second);
    if (auto t1 = ring::list_topics(name))
        for (const auto& t : *t1)
            if (pub0.count(t.topic)) r.topic_hz[t.topic] = double(t.published - pub0[t.topic]) / r.dt;
    readers.clear();
    stop_launch(launcher);
    r.ok = true;
    return r;
}

void print_baseline(const char* when, const Baseline& b) {
    std::printf("baseline %s: GaussianBlur 5x5 640x360 BGR (1 thread) %.3f ms wall, %.3f ms CPU; memcpy 16 MiB %.2f GB/s; "
                "loadavg %s\n", when, b.blur_ms, b.blur_cpu_ms, b.memcpy_gbs, b.loadavg.c_str());
}

double hz(const MethodResult& r, const std::string& t) {
    auto it = r.topic_hz.find(t);
    return it == r.topic_hz.end() ? 0.0 : it->second;
}

void print_method(const MethodResult& r) {
    std::printf("\n### method %s (%.1f s measured)\n\n", r.method.c_str(), r.dt);
    std::printf("| topic | frames/s |\n| --- | ---: |\n");
    for (const auto& [t, v] : r.topic_hz)
        if (t.rfind("timing/", 0) != 0) std::printf("| %s | %.2f |\n", t.c_str(), v);
    // CPU ms per view set: the node's CPU time over the window divided by the view sets the
    // tracer published in it, i.e. its share of what one delivered frame cost the machine
    // (frames a node handled that never reached a view count too: that work was wasted).
    const double views = hz(r, "tracer/views") * r.dt;
    std::printf("\n| node | CPU %% (1 core = 100) | frames handled/s | mean ms/timed frame (wall) | p95 ms/timed frame (wall) | "
                "CPU ms per frame handled | CPU ms per view set | sleeps/s |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    std::vector<std::pair<std::string, const NodeResult*>> order;
    for (const auto& [n, nr] : r.nodes) order.emplace_back(n, &nr);
    std::sort(order.begin(), order.end(), [](auto& a, auto& b) { return a.second->cpu_pct > b.second->cpu_pct; });
    double sum_per_frame = 0;
    for (const auto& [n, nr] : order) {
        const double fps = nr->out_hz > 0 ? nr->out_hz : double(nr->own_frames()) / r.dt;
        if (fps > 0) sum_per_frame += nr->cpu_pct * 10.0 / fps;
        const double per_view = views > 0 ? nr->cpu_pct * 10.0 * r.dt / views : 0.0;
        if (nr->total_ms.v.empty())
            std::printf("| %s | %.1f | - | - | - | - | %.1f | %.0f |\n", n.c_str(), nr->cpu_pct, per_view, nr->wakeups_hz);
        else
            std::printf("| %s | %.1f | %.2f | %.2f | %.2f | %.1f | %.1f | %.0f |\n", n.c_str(), nr->cpu_pct, fps,
                        nr->total_ms.mean(), nr->total_ms.p95(), fps > 0 ? nr->cpu_pct * 10.0 / fps : 0.0, per_view,
                        nr->wakeups_hz);
    }
    const double graph_per_view = views > 0 ? r.graph_cpu_pct * 10.0 * r.dt / views : 0.0;
    std::printf("| **graph total** | **%.1f** | | | | | **%.1f** | |\n", r.graph_cpu_pct, graph_per_view);
    if (graph_per_view > 0)
        std::printf("\nCPU per delivered view set, frames that never reached a view included: %.1f ms (2 idle cores "
                    "would deliver 2000 / that = %.2f per second at these costs)\n", graph_per_view, 2000.0 / graph_per_view);
    if (sum_per_frame > 0)
        std::printf("CPU per view set if every node handled each frame once (sum of CPU ms per frame handled): %.1f ms "
                    "(2 idle cores: %.2f per second; the paper's 30 fps needs <= 66.7 ms)\n", sum_per_frame,
                    2000.0 / sum_per_frame);
    std::printf("\nlatency %s: p50 %.1f ms, p95 %.1f ms (%zu view sets shown; capture stamp of the set's newest "
                "camera frame to the compositor's display frame)\n", r.method.c_str(), r.latency_ms.p50(),
                r.latency_ms.p95(), r.latency_ms.v.size());
    std::printf("\nmachine busy (both cores, every process, = 100 when both are busy): %.1f %%; this benchmark's own "
                "CPU %.1f %%\n", r.machine_busy_pct, r.bench_cpu_pct);
    std::printf("\n(frames handled: the larger of the node's first input and first output port counts; wall times: "
                "its NodeTiming, sampled live; sleeps/s: voluntary context switches of its main thread)\n");
    std::printf("\n| node | step | mean ms | p95 ms | sampled frames it ran in |\n| --- | --- | ---: | ---: | ---: |\n");
    for (const auto& [n, nr] : order) {
        if (n.rfind("camera_driver", 0) == 0 || n.rfind("background_subtractor", 0) == 0 ||
            n.rfind("temporal_depth_filter", 0) == 0 || n.rfind("eye_tracker", 0) == 0)
            if (n.back() != '0') continue;  // one camera side stands for the four
        for (const auto& [s, v] : nr->steps)
            std::printf("| %s | %s | %.2f | %.2f | %zu |\n", n.c_str(), s.c_str(), v.mean(), v.p95(), v.v.size());
    }
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "bench_graph: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--launch") o.launch_file = next();
        else if (a == "--seconds") o.seconds = std::atof(next().c_str());
        else if (a == "--warmup") o.warmup = std::atof(next().c_str());
        else if (a == "--first-timeout") o.first_timeout = std::atof(next().c_str());
        else if (a == "--log-dir") o.log_dir = next();
        else if (a == "--methods") {
            o.methods.clear();
            std::stringstream ss(next());
            for (std::string m; std::getline(ss, m, ',');) o.methods.push_back(m);
        } else if (a.find(":=") != std::string::npos) o.args.push_back(a);
        else {
            std::fprintf(stderr, "usage: bench_graph [--launch FILE] [--seconds S] [--warmup S] [--methods ours,ibl] "
                                 "[--first-timeout S] [--log-dir DIR] [name:=value ...]\n");
            return a == "--help" ? 0 : 2;
        }
    }
    std::string args;
    for (const auto& a : o.args) args += " " + a;
    std::printf("## bench_graph: %s%s, methods", o.launch_file.c_str(), args.c_str());
    for (const auto& m : o.methods) std::printf(" %s", m.c_str());
    std::printf(", %.0f s each after %.0f s warm-up\n\n", o.seconds, o.warmup);
    const Baseline before = measure_baseline();
    print_baseline("before", before);
    std::vector<MethodResult> results;
    for (const auto& m : o.methods) {
        results.push_back(run_method(o, m));
        if (!results.back().ok) std::printf("method %s FAILED: %s\n", m.c_str(), results.back().error.c_str());
        results.back().after = measure_baseline();
        print_baseline(("after " + m).c_str(), results.back().after);
        std::fflush(stdout);
    }
    for (const auto& r : results)
        if (r.ok) print_method(r);
    std::printf("\n### summary\n\n| method | views shown/s (compositor/display) | tracer/views /s | merger/cloud /s | "
                "cam0/rgbd /s | graph CPU %% | graph CPU ms per view set | machine busy %% | blur baseline after (ms) |\n"
                "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (const auto& r : results)
        if (r.ok)
            std::printf("| %s | %.2f | %.2f | %.2f | %.2f | %.1f | %.1f | %.1f | %.3f |\n", r.method.c_str(),
                        hz(r, "compositor/display"), hz(r, "tracer/views"), hz(r, "merger/cloud"), hz(r, "cam0/rgbd"),
                        r.graph_cpu_pct, hz(r, "tracer/views") > 0 ? r.graph_cpu_pct * 10.0 / hz(r, "tracer/views") : 0.0,
                        r.machine_busy_pct, r.after.blur_ms);
    std::printf("\n");
    for (const auto& r : results)
        if (r.ok)
            std::printf("latency %s: p50 %.1f ms, p95 %.1f ms\n", r.method.c_str(), r.latency_ms.p50(),
                        r.latency_ms.p95());
    if (results.size() >= 2 && results[0].ok && results[1].ok && hz(results[1], "tracer/views") > 0 &&
        results[1].graph_cpu_pct > 0)
        std::printf("\n%s/%s: view sets per second %.2f, graph CPU ms per view set %.2f\n", results[0].method.c_str(),
                    results[1].method.c_str(), hz(results[0], "tracer/views") / hz(results[1], "tracer/views"),
                    (results[0].graph_cpu_pct / hz(results[0], "tracer/views")) /
                        (results[1].graph_cpu_pct / hz(results[1], "tracer/views")));
    bool all = true;
    for (const auto& r : results) all = all && r.ok;
    return all ? 0 : 1;
}
