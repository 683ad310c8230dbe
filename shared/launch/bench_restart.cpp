// bench_launch_restart: how long a hot restart takes. Runs tests/launch/data/four_nodes.yaml
// (publisher 100 Hz -> relay -> subscriber, plus a monitor), restarts the relay N times over the
// control socket, and reports (1) the request round trip (SIGTERM, exit, spawn, ring attach,
// ready) and (2) the longest gap between consecutive frames on the relay's output ring around each
// restart, against the nominal 10 ms period. Baseline in the same run: a bare fork+exec of the
// relay executable with --describe (process start without rings).
//
//   bench_launch_restart [N=20]

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "shared/launch/control.hpp"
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

}  // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 20;
    const std::string bin = std::string(HOLO_BINARY_DIR) + "/bin/";
    const std::string file = std::string(HOLO_SOURCE_DIR) + "/tests/launch/data/four_nodes.yaml";
    const std::string name = "bench" + std::to_string(getpid());
    const std::string sock = "/tmp/holo-bench-" + name + ".sock";

    std::vector<double> exec_ms;
    for (int i = 0; i < n; ++i) {
        const auto t = clk::now();
        const pid_t pid = fork();
        if (pid == 0) {
            freopen("/dev/null", "w", stdout);
            execl((bin + "holo_demo_relay").c_str(), "holo_demo_relay", "--describe", static_cast<char*>(nullptr));
            _exit(127);
        }
        int st = 0;
        waitpid(pid, &st, 0);
        exec_ms.push_back(ms_since(t));
    }

    const pid_t launcher = fork();
    if (launcher == 0) {
        freopen("/dev/null", "w", stdout);
        freopen("/dev/null", "w", stderr);
        execl((bin + "holo-launch").c_str(), "holo-launch", file.c_str(), "--name", name.c_str(), "--socket",
              sock.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    // Wait for the relayed ring to carry frames.
    std::optional<holo::ring::Reader> reader;
    for (int i = 0; i < 200 && !reader; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        auto r = holo::ring::Reader::open(name, "t/relayed", holo::ring::type_id<holo::msgs::Blob>());
        if (r) reader.emplace(std::move(r).value());
    }
    if (!reader) {
        std::fprintf(stderr, "launch did not come up\n");
        kill(launcher, SIGTERM);
        return 1;
    }
    std::atomic<bool> stop{false};
    std::atomic<int64_t> max_gap_ns{0};
    std::thread watcher([&] {
        int64_t last = 0;
        while (!stop) {
            auto s = reader->wait(std::chrono::milliseconds(100));
            if (!s) continue;
            if (last) max_gap_ns = std::max<int64_t>(max_gap_ns, s->publish_ns() - last);
            last = s->publish_ns();
        }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    max_gap_ns = 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const double steady_gap = static_cast<double>(max_gap_ns.load()) * 1e-6;
    std::vector<double> restart_ms, gap_ms;
    for (int i = 0; i < n; ++i) {
        max_gap_ns = 0;
        const auto t = clk::now();
        auto r = holo::launch::request(sock, "restart relay", 30);
        restart_ms.push_back(ms_since(t));
        if (!r || !r->ok) {
            std::fprintf(stderr, "restart failed: %s\n", r ? r->text.c_str() : r.error().message.c_str());
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        gap_ms.push_back(static_cast<double>(max_gap_ns.load()) * 1e-6);
    }
    stop = true;
    watcher.join();
    kill(launcher, SIGTERM);
    int st = 0;
    waitpid(launcher, &st, 0);

    std::printf("baseline: fork+exec holo_demo_relay --describe\n");
    summary("  process start and exit", exec_ms);
    std::printf("hot restart of relay in a 4-node graph (publisher 100 Hz)\n");
    summary("  `restart relay` request until ready", restart_ms);
    summary("  longest frame gap on t/relayed per restart", gap_ms);
    std::printf("  longest frame gap on t/relayed, 0.5 s without restarts: %.2f ms (nominal period 10 ms)\n", steady_gap);
    return 0;
}
