// bench_launch_restart: how long a hot restart takes. Runs tests/launch/data/four_nodes.yaml
// (publisher 100 Hz -> relay -> subscriber, plus a monitor), restarts the relay N times over the
// control socket, and reports (1) the request round trip (SIGTERM, exit, spawn, ring attach,
// ready) and (2) the longest gap between consecutive frames on the relay's output ring around each
// restart, against the nominal 10 ms period. Baseline in the same run: a bare fork+exec of the
// relay executable with --describe (process start without rings), as the launcher starts nodes.
//
//   bench_launch_restart [N=20]

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "shared/launch/control.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"
#include "msgs/test_pattern.hpp"

namespace {

using clk = std::chrono::steady_clock;

double ms_since(clk::time_point t) { return std::chrono::duration<double, std::milli>(clk::now() - t).count(); }

void summary(const char* what, std::vector<double> v) {
    std::sort(v.begin(), v.end());
    std::printf("%-44s n=%2zu  min %8.2f  median %8.2f  max %8.2f ms\n", what, v.size(), v.front(), v[v.size() / 2],
                v.back());
}

/// The baseline: starting a relay as the launcher does (fork + execve with a parent death
/// signal, the path holo::process takes when one is asked for), `n` times; empty on an error.
std::vector<double> time_process_starts(const std::string& bin, int n) {
    holo::process::SpawnOptions relay;
    relay.argv = {bin + "holo_demo_relay", "--describe"};
    relay.stdout_to = holo::process::Output::null();
    relay.parent_death_signal = SIGTERM;
    std::vector<double> exec_ms;
    for (int i = 0; i < n; ++i) {
        const auto t = clk::now();
        auto child = holo::process::spawn(relay);
        if (!child) {
            std::fprintf(stderr, "%s\n", child.error().message.c_str());
            return {};
        }
        child->wait();
        exec_ms.push_back(ms_since(t));
    }
    return exec_ms;
}

/// The relay's output ring of the launch `name`, once it carries frames (10 s at most).
std::optional<holo::ring::Reader> wait_for_relayed(const std::string& name) {
    for (int i = 0; i < 200; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        auto r = holo::ring::Reader::open(name, "t/relayed", holo::ring::type_id<holo::msgs::Blob>());
        if (r) return std::move(r).value();
    }
    return std::nullopt;
}

struct RestartTimes {
    std::vector<double> restart_ms, gap_ms;
    double steady_gap_ms = 0;
};

/// `n` hot restarts of the relay through the control socket, with the longest gap between two
/// frames on its output during each, and the longest gap in 0.5 s without restarts.
RestartTimes time_restarts(holo::ring::Reader& reader, const std::string& sock, int n) {
    std::atomic<bool> stop{false};
    std::atomic<int64_t> max_gap_ns{0};
    std::thread watcher([&] {
        int64_t last = 0;
        while (!stop) {
            auto s = reader.wait(std::chrono::milliseconds(100));
            if (!s) continue;
            if (last) max_gap_ns = std::max<int64_t>(max_gap_ns, s->publish_ns() - last);
            last = s->publish_ns();
        }
    });
    RestartTimes out;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    max_gap_ns = 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    out.steady_gap_ms = static_cast<double>(max_gap_ns.load()) * 1e-6;
    for (int i = 0; i < n; ++i) {
        max_gap_ns = 0;
        const auto t = clk::now();
        auto r = holo::launch::request(sock, "restart relay", 30);
        out.restart_ms.push_back(ms_since(t));
        if (!r || !r->ok) {
            std::fprintf(stderr, "restart failed: %s\n", r ? r->text.c_str() : r.error().message.c_str());
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        out.gap_ms.push_back(static_cast<double>(max_gap_ns.load()) * 1e-6);
    }
    stop = true;
    watcher.join();
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 20;
    const std::string bin = std::string(HOLO_BINARY_DIR) + "/bin/";
    const std::string file = std::string(HOLO_SOURCE_DIR) + "/tests/launch/data/four_nodes.yaml";
    const std::string name = "bench" + std::to_string(getpid());
    const std::string sock = "/tmp/holo-bench-" + name + ".sock";

    const std::vector<double> exec_ms = time_process_starts(bin, n);
    if (exec_ms.empty()) return 1;
    holo::process::SpawnOptions launch;
    launch.argv = {bin + "holo-launch", file, "--name", name, "--socket", sock};
    launch.stdout_to = holo::process::Output::null();
    launch.stderr_to = holo::process::Output::null();
    auto launcher = holo::process::spawn(launch);  // SIGTERM, then SIGKILL after 5 s, on any return
    if (!launcher) {
        std::fprintf(stderr, "%s\n", launcher.error().message.c_str());
        return 1;
    }
    auto reader = wait_for_relayed(name);
    if (!reader) {
        std::fprintf(stderr, "launch did not come up\n");
        return 1;
    }
    const RestartTimes t = time_restarts(*reader, sock, n);
    launcher->terminate(std::chrono::seconds(5));

    std::printf("baseline: fork+exec holo_demo_relay --describe\n");
    summary("  process start and exit", exec_ms);
    std::printf("hot restart of relay in a 4-node graph (publisher 100 Hz)\n");
    summary("  `restart relay` request until ready", t.restart_ms);
    summary("  longest frame gap on t/relayed per restart", t.gap_ms);
    std::printf("  longest frame gap on t/relayed, 0.5 s without restarts: %.2f ms (nominal period 10 ms)\n",
                t.steady_gap_ms);
    return 0;
}
