#pragma once
// Helpers for the launch integration tests: run the real holo-launch binary in the background
// with a unique shm prefix and control socket, talk to it over the socket, read /dev/shm.
// Processes, names and shm listings come from the test harness (shared/testing); what is here is
// the launcher's own: its command line, its control socket and its node table.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "shared/launch/control.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/shm_prefix.hpp"

namespace holo::test {

using holo::testing::bin;
using holo::testing::unique_name;
inline std::string data(const std::string& name) { return holo::testing::source("tests/launch/data/" + name); }

/// /dev/shm entries under `prefix` (ring segments and node status segments).
inline std::vector<std::string> shm_entries(const std::string& prefix) { return holo::testing::shm_entries(prefix); }

struct NodeRow {
    std::string state;
    int pid = 0;
    int restarts = 0;
    uint64_t frames = 0;
};

class LaunchProcess {
public:
    LaunchProcess(const std::string& file, const std::string& name, std::vector<std::string> extra = {})
        : name_(name), socket_("/tmp/holo-test-" + name + ".sock"), log_("/tmp/holo-test-" + name + ".log") {
        for (size_t i = 0; i + 1 < extra.size(); ++i)
            if (extra[i] == "--socket") socket_ = extra[i + 1];  // the caller's socket wins
        std::vector<std::string> args = {bin("holo-launch"), file, "--name", name, "--prefix", name, "--socket", socket_,
                                         "--stop-timeout", "3"};
        args.insert(args.end(), extra.begin(), extra.end());
        holo::testing::SpawnOptions o;
        o.log = log_;
        auto p = holo::testing::NodeProcess::spawn(std::move(args), o);
        if (p)
            proc_ = std::move(*p);
        else
            spawn_error_ = p.error().message;
    }
    /// The harness stops (SIGTERM, then SIGKILL after 10 s) and reaps the launcher. It does not
    /// remove the launch's segments: tests check that the launcher did.
    ~LaunchProcess() {
        proc_.stop(SIGTERM, std::chrono::seconds(10));
        std::remove(log_.c_str());
    }

    /// Exit status (as waitpid gives it), or -1 when it did not exit within `timeout_s`.
    int wait_exit(double timeout_s) {
        const auto s = proc_.wait(std::chrono::duration_cast<std::chrono::milliseconds>(
            std::chrono::duration<double>(timeout_s)));
        return s.running() ? -1 : s.raw;
    }
    void kill_hard() { proc_.kill(); }
    void terminate() { proc_.signal(SIGTERM); }

    launch::Reply request(const std::string& line, double timeout_s = 30) {
        auto r = launch::request(socket_, line, timeout_s);
        if (!r) return {false, r.error().message};
        return *r;
    }

    std::map<std::string, NodeRow> nodes() {
        std::map<std::string, NodeRow> out;
        auto r = request("list", 5);
        if (!r.ok) return out;
        std::istringstream in(r.text);
        std::string line;
        std::getline(in, line);  // header
        while (std::getline(in, line)) {
            std::istringstream w(line);
            std::string name;
            NodeRow row;
            double rate;
            if (w >> name >> row.state >> row.pid >> row.restarts >> rate >> row.frames) out[name] = row;
        }
        return out;
    }

    /// Waits until every node is `state` (true) or `timeout_s` passes (false).
    bool wait_all(const std::string& state, size_t count, double timeout_s = 20) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
        while (std::chrono::steady_clock::now() < end) {
            auto n = nodes();
            size_t in_state = 0;
            for (const auto& [k, v] : n) in_state += v.state == state;
            if (n.size() == count && in_state == count) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
    }

    std::string log() const { return spawn_error_.empty() ? proc_.log() : spawn_error_; }
    const std::string& socket() const { return socket_; }
    const std::string& name() const { return name_; }
    pid_t pid() const { return proc_.pid(); }

private:
    std::string name_, socket_, log_, spawn_error_;
    holo::testing::NodeProcess proc_;
};

/// Runs a shell command line, returns its exit code (-1 when a signal ended it) and combined output.
inline std::pair<int, std::string> run(const std::string& cmd) {
    auto r = holo::testing::run_shell(cmd);
    return {r.status.kind == holo::testing::ExitStatus::Kind::kExited ? r.status.code : -1, r.text};
}

}  // namespace holo::test
