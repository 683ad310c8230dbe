// Fault tests of the launcher (the short versions of scripts/fault_*.sh; docs/reliability.md):
// SIGKILLed nodes come back within their respawn delay + 1 s; a SIGSTOPped node is restarted by
// the watchdog; a node downstream of a failed or stalled one shows `starved`; 100 idle control
// clients delay neither a respawn nor SIGINT by more than 100 ms; a node whose start-up fails is
// `failed` with its reason and makes the launcher's exit code 1; a client's --timeout holds
// against a stopped launcher. Every wait has a deadline; names are unique per test process.

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "shared/ring/ring.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using test::LaunchProcess;

std::string data(const std::string& name) { return testing::source("tests/reliability/data/" + name); }

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Polls `done` every 10 ms until it holds (true) or `timeout_s` passes (false).
bool wait_for(const std::function<bool()>& done, double timeout_s) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(10ms);
    }
    return done();
}

/// The line of `holo node list` for `node` ("" when absent).
std::string row_of(const std::string& list, const std::string& node) {
    std::istringstream in(list);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(node + " ", 0) == 0) return line;
    return "";
}

uint64_t published(const std::string& prefix, const std::string& topic) {
    auto s = ring::topic_stats(prefix, topic);
    return s ? s->published : 0;
}

/// SIGKILLs `node` and returns the seconds until the launcher shows it running with a new pid
/// (-1 after `timeout_s`).
double kill_and_time_respawn(LaunchProcess& l, const std::string& node, double timeout_s = 10) {
    const int old = l.nodes()[node].pid;
    if (old <= 0) return -1;
    const auto t0 = Clock::now();
    kill(old, SIGKILL);
    const bool back = wait_for(
        [&] {
            const auto row = l.nodes()[node];
            return row.state == "running" && row.pid > 0 && row.pid != old;
        },
        timeout_s);
    return back ? seconds_since(t0) : -1;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

TEST(Faults, KilledNodesComeBackWithinTheirRespawnDelayPlusOneSecond) {
    constexpr double kDelayS = 0.2;  // respawn_delay_s in healing.yaml
    const std::string name = test::unique_name("kill");
    LaunchProcess l(data("healing.yaml"), name);
    ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
    ASSERT_TRUE(wait_for([&] { return published(name, "t/relayed") > 0; }, 10)) << l.log();
    uint64_t last_published = published(name, "t/pattern");
    int kills = 0;
    std::vector<double> times;
    for (int round = 0; round < 3; ++round) {
        for (const char* node : {"publisher", "relay", "subscriber"}) {
            const double t = kill_and_time_respawn(l, node);
            ++kills;
            times.push_back(t);
            EXPECT_GE(t, kDelayS) << node << ": back before its respawn delay?";
            EXPECT_GT(t, 0) << node << " not back within 10 s\n" << l.log();
            EXPECT_LT(t, kDelayS + 1.0) << node << " took " << t << " s to come back";
            // The ring outlives its writer: its count goes on, never back to 0.
            const uint64_t p = published(name, "t/pattern");
            EXPECT_GE(p, last_published);
            last_published = p;
        }
    }
    // Data flows end to end again after the last kill.
    const uint64_t relayed = published(name, "t/relayed");
    EXPECT_TRUE(wait_for([&] { return published(name, "t/relayed") > relayed + 10; }, 5)) << l.log();
    // Every death is logged with how the node died and what the launcher does about it.
    const std::string log = l.log();
    for (const char* node : {"publisher", "relay", "subscriber"}) {
        EXPECT_NE(log.find(fmt::format("{} died (signal 9 (Killed)); respawning in 0.20 s", node)), std::string::npos)
            << log;
    }
    EXPECT_EQ(l.nodes()["relay"].restarts, 3);
    EXPECT_EQ(kills, 9);
    std::printf("%d SIGKILLs: kill -> running %.3f-%.3f s (median %.3f s), respawn delay %.1f s\n", kills,
                *std::min_element(times.begin(), times.end()), *std::max_element(times.begin(), times.end()),
                median(times), kDelayS);
}

TEST(Faults, StoppedNodeIsRestartedByTheWatchdog) {
    constexpr double kWatchdogS = 1.0, kDelayS = 0.2;
    const std::string name = test::unique_name("wdog");
    LaunchProcess l(data("healing.yaml"), name, {"watchdog_s:=1"});
    ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
    for (const char* node : {"publisher", "relay", "subscriber"}) {
        const int old = l.nodes()[node].pid;
        ASSERT_GT(old, 0);
        const auto t0 = Clock::now();
        kill(old, SIGSTOP);  // held for up to 15 s; the watchdog must act long before
        const bool back = wait_for(
            [&] {
                const auto row = l.nodes()[node];
                return row.state == "running" && row.pid != old;
            },
            15);
        const double t = seconds_since(t0);
        kill(old, SIGCONT);  // if it still exists (it should not)
        ASSERT_TRUE(back) << node << " still not restarted after 15 s stopped\n" << l.log();
        EXPECT_GE(t, kWatchdogS) << node;
        EXPECT_LT(t, kWatchdogS + kDelayS + 1.0) << node << " restarted after " << t << " s";
        std::printf("%s SIGSTOPped: running again (new pid) after %.3f s (watchdog_s %.1f)\n", node, t, kWatchdogS);
        EXPECT_FALSE(shm::alive(old, 0)) << "the stopped process is gone";
        EXPECT_NE(l.log().find(fmt::format("{} (pid {}) is stalled: no heartbeat for", node, old)), std::string::npos)
            << l.log();
    }
    EXPECT_NE(l.log().find("died (killed by the watchdog: no heartbeat for"), std::string::npos) << l.log();
    // The graph runs again: frames reach the end.
    const uint64_t relayed = published(name, "t/relayed");
    EXPECT_TRUE(wait_for([&] { return published(name, "t/relayed") > relayed + 10; }, 5)) << l.log();
    // A node that only waits for input is alive: no restart while the publisher is slow to
    // start publishing is tested by the restarts staying at one each.
    for (const auto& [n, row] : l.nodes()) EXPECT_EQ(row.restarts, 1) << n;
}

TEST(Faults, NodesDownstreamOfAStalledOrFailedNodeShowStarved) {
    const std::string name = test::unique_name("starve");
    LaunchProcess l(data("healing.yaml"), name, {"respawn:=false"});
    ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
    const int pub = l.nodes()["publisher"].pid;
    kill(pub, SIGSTOP);
    std::string list;
    const bool stalled = wait_for(
        [&] {
            list = l.request("list", 5).text;
            return row_of(list, "subscriber").find("starved") != std::string::npos;
        },
        10);
    kill(pub, SIGCONT);
    ASSERT_TRUE(stalled) << list;
    EXPECT_NE(row_of(list, "publisher").find("stalled: no heartbeat for"), std::string::npos) << list;
    EXPECT_NE(row_of(list, "relay").find("starved (publisher stalled)"), std::string::npos) << list;
    EXPECT_NE(row_of(list, "subscriber").find("starved (publisher stalled)"), std::string::npos) << list;
    // Continued: every node runs again.
    ASSERT_TRUE(l.wait_all("running", 3, 5)) << l.request("list").text;
    // A failed node (no respawn here) starves what reads it, with the reason of its failure.
    kill(l.nodes()["relay"].pid, SIGKILL);
    ASSERT_TRUE(wait_for([&] { return l.nodes()["relay"].state == "failed"; }, 5)) << l.log();
    list = l.request("list", 5).text;
    EXPECT_NE(row_of(list, "relay").find("failed: died (signal 9 (Killed))"), std::string::npos) << list;
    EXPECT_NE(row_of(list, "subscriber").find("starved (relay failed)"), std::string::npos) << list;
    EXPECT_NE(row_of(list, "publisher").find("running"), std::string::npos) << list;
    EXPECT_NE(l.log().find("relay died (signal 9 (Killed)); not respawned (respawn: false)"), std::string::npos)
        << l.log();
    l.terminate();
    const int st = l.wait_exit(20);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << "a node failed for good\n" << l.log();
}

/// `count` connections to a control socket that never send a request. The launcher closes each
/// after its request deadline (1 s); a thread opens a new one for every one closed, so `count`
/// are open all the time.
class IdleClients {
public:
    IdleClients(const std::string& socket, size_t count) : socket_(socket), fds_(count, -1) {
        for (auto& fd : fds_) fd = connect_once();
        thread_ = std::thread([this] {
            while (!stop_) {
                for (auto& fd : fds_) {
                    char c;
                    if (fd >= 0 && recv(fd, &c, 1, MSG_DONTWAIT | MSG_PEEK) != 0) continue;  // open, idle
                    if (fd >= 0) {
                        close(fd);
                        ++reopened_;
                    }
                    fd = connect_once();
                }
                std::this_thread::sleep_for(20ms);
            }
        });
    }
    ~IdleClients() {
        stop_ = true;
        thread_.join();
        for (int fd : fds_)
            if (fd >= 0) close(fd);
    }
    size_t open() const {
        return static_cast<size_t>(std::count_if(fds_.begin(), fds_.end(), [](int fd) { return fd >= 0; }));
    }
    uint64_t reopened() const { return reopened_; }

private:
    int connect_once() const {
        const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::strncpy(a.sun_path, socket_.c_str(), sizeof(a.sun_path) - 1);
        if (fd >= 0 && connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0) return fd;
        if (fd >= 0) close(fd);
        return -1;
    }
    std::string socket_;
    std::vector<int> fds_;
    std::atomic<bool> stop_{false};
    std::atomic<uint64_t> reopened_{0};
    std::thread thread_;
};

/// Seconds from SIGINT to the launcher's exit (its nodes stopped), -1 after 20 s.
double sigint_to_exit(LaunchProcess& l) {
    const auto t0 = Clock::now();
    kill(l.pid(), SIGINT);
    const int st = l.wait_exit(20);
    return st == -1 ? -1 : seconds_since(t0);
}

TEST(Faults, IdleClientsDelayNeitherRespawnNorSigint) {
    constexpr size_t kClients = 100;
    constexpr double kToleranceS = 0.1;
    constexpr int kSamples = 5;
    std::vector<double> normal, loaded;
    double sigint_normal = -1, sigint_loaded = -1, list_loaded = -1;
    uint64_t reopened = 0;
    {
        const std::string name = test::unique_name("idle_a");
        LaunchProcess l(data("healing.yaml"), name);
        ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
        for (int k = 0; k < kSamples; ++k) normal.push_back(kill_and_time_respawn(l, "relay"));
        sigint_normal = sigint_to_exit(l);
    }
    {
        const std::string name = test::unique_name("idle_b");
        LaunchProcess l(data("healing.yaml"), name);
        ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
        IdleClients idle(l.socket(), kClients);
        ASSERT_EQ(idle.open(), kClients);
        std::this_thread::sleep_for(1500ms);  // past the launcher's request deadline: it closed and we reopened them
        for (int k = 0; k < kSamples; ++k) loaded.push_back(kill_and_time_respawn(l, "relay"));
        const auto t0 = Clock::now();
        const auto r = l.request("list", 5);
        list_loaded = seconds_since(t0);
        EXPECT_TRUE(r.ok) << r.text;
        EXPECT_GE(idle.open(), kClients - 5);
        reopened = idle.reopened();
        sigint_loaded = sigint_to_exit(l);
    }
    for (double t : normal) EXPECT_GT(t, 0);
    for (double t : loaded) EXPECT_GT(t, 0);
    EXPECT_GE(reopened, kClients) << "the launcher closes idle clients after its request deadline";
    EXPECT_LE(median(loaded), median(normal) + kToleranceS)
        << "respawn with " << kClients << " idle clients " << median(loaded) << " s, normally " << median(normal);
    EXPECT_GT(sigint_normal, 0);
    EXPECT_GT(sigint_loaded, 0);
    EXPECT_LE(sigint_loaded, sigint_normal + kToleranceS)
        << "SIGINT to exit with idle clients " << sigint_loaded << " s, normally " << sigint_normal;
    EXPECT_LT(list_loaded, kToleranceS) << "`list` behind " << kClients << " idle clients";
    std::printf("respawn median %.3f s normal, %.3f s with %zu idle clients; SIGINT to exit %.3f s / %.3f s; "
                "list %.3f s; %llu idle clients closed by the launcher and reopened\n",
                median(normal), median(loaded), kClients, sigint_normal, sigint_loaded, list_loaded,
                static_cast<unsigned long long>(reopened));
}

TEST(Faults, StartFailureIsFailedWithItsReasonAndTheExitCodeIsOne) {
    const std::string name = test::unique_name("failstart");
    const auto t0 = Clock::now();
    LaunchProcess l(data("fail_start.yaml"), name, {"--duration", "6"});
    std::string list;
    const bool failed = wait_for(
        [&] {
            list = l.request("list", 5).text;
            return row_of(list, "failer").rfind("failer               failed ", 0) == 0 &&
                   row_of(list, "publisher").find(" running ") != std::string::npos;
        },
        5);
    ASSERT_TRUE(failed) << list << l.log();
    EXPECT_LT(seconds_since(t0), 5.0);
    std::printf("start failure: failed (after 2 respawns) %.3f s after the launch started\n", seconds_since(t0));
    EXPECT_NE(row_of(list, "failer")
                  .find("failed: start failed: cannot start rendering: no such panorama (exit code 75); gave up "
                        "after 2 restarts"),
              std::string::npos)
        << list;
    EXPECT_NE(row_of(list, "publisher").find("running"), std::string::npos) << list;
    const int st = l.wait_exit(20);
    ASSERT_NE(st, -1) << l.log();
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << st << "\n" << l.log();
    const std::string log = l.log();
    EXPECT_NE(log.find("[failer] ERROR failer: start-up failed: cannot start rendering: no such panorama"), std::string::npos)
        << log;
    EXPECT_NE(log.find("failer start failed: cannot start rendering: no such panorama (exit code 75); respawning in "
                       "0.10 s (restart 1 of at most 2 per 60 s)"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("launch '" + name + "' stopped with failed nodes: failer (start failed: cannot start rendering"),
              std::string::npos)
        << log;
    EXPECT_TRUE(test::shm_entries(name).empty());
}

TEST(Faults, StartFailureWithOnExitShutdownEndsTheLaunchWithinSeconds) {
    const std::string name = test::unique_name("failstop");
    const auto t0 = Clock::now();
    LaunchProcess l(data("fail_start.yaml"), name, {"on_exit:=shutdown", "--duration", "60"});
    const int st = l.wait_exit(20);
    const double t = seconds_since(t0);
    ASSERT_NE(st, -1) << l.log();
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << st << "\n" << l.log();
    EXPECT_LT(t, 5.0) << l.log();
    std::printf("start failure with on_exit: shutdown: launcher exit code %d after %.3f s\n", WEXITSTATUS(st), t);
    EXPECT_NE(l.log().find("stopping all nodes (failer failed and has on_exit: shutdown)"), std::string::npos)
        << l.log();
}

TEST(Faults, ClientTimeoutHoldsAgainstAStoppedLauncher) {
    const std::string name = test::unique_name("stopped");
    LaunchProcess l(data("healing.yaml"), name);
    ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
    ASSERT_EQ(kill(l.pid(), SIGSTOP), 0);
    const auto t0 = Clock::now();
    auto [rc, out] = test::run(test::bin("holo") + " node --socket " + l.socket() + " list --timeout 2");
    const double t = seconds_since(t0);
    kill(l.pid(), SIGCONT);
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("no complete reply within 2 s"), std::string::npos) << out;
    EXPECT_GE(t, 2.0);
    EXPECT_LT(t, 3.0) << out;
    std::printf("holo node list --timeout 2 against a stopped launcher: exit %d after %.3f s\n", rc, t);
    // Once continued, it serves the queued requests and runs on.
    EXPECT_TRUE(l.wait_all("running", 3, 10)) << l.log();
}

}  // namespace
}  // namespace holo
