#pragma once
// Helpers for the launch integration tests: run the real holo-launch binary in the background
// with a unique shm prefix and control socket, talk to it over the socket, read /dev/shm.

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

namespace holo::test {

inline std::string bin(const std::string& name) { return std::string(HOLO_BINARY_DIR) + "/bin/" + name; }
inline std::string data(const std::string& name) { return std::string(HOLO_SOURCE_DIR) + "/tests/launch/data/" + name; }

/// A name unique to this process and test, usable as shm prefix and socket name.
inline std::string unique_name(const std::string& test) {
    std::string s = "t";  // built piecewise: GCC 12 warns (-Wrestrict, a false positive) on "t" + ...
    s += std::to_string(getpid());
    s += '_';
    s += test;
    return s;
}

/// /dev/shm entries that mention `prefix` (ring segments and node status segments).
inline std::vector<std::string> shm_entries(const std::string& prefix) {
    std::vector<std::string> out;
    std::string needle = ".";
    needle += prefix;
    needle += '.';
    for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
        const std::string n = e.path().filename().string();
        if (n.find(needle) != std::string::npos) out.push_back(n);
    }
    return out;
}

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
        pid_ = fork();
        if (pid_ == 0) {
            int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            dup2(fd, 1);
            dup2(fd, 2);
            std::vector<char*> argv;
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            execv(argv[0], argv.data());
            _exit(127);
        }
    }
    ~LaunchProcess() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            wait_exit(10);
        }
        std::remove(log_.c_str());
    }

    /// Exit status (as waitpid gives it), or -1 when it did not exit within `timeout_s`.
    int wait_exit(double timeout_s) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
        while (std::chrono::steady_clock::now() < end) {
            int st = 0;
            if (waitpid(pid_, &st, WNOHANG) == pid_) {
                pid_ = -1;
                return st;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return -1;
    }
    void kill_hard() {
        kill(pid_, SIGKILL);
        int st = 0;
        waitpid(pid_, &st, 0);
        pid_ = -1;
    }
    void terminate() { kill(pid_, SIGTERM); }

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

    std::string log() const {
        std::ifstream in(log_);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }
    const std::string& socket() const { return socket_; }
    const std::string& name() const { return name_; }
    pid_t pid() const { return pid_; }

private:
    std::string name_, socket_, log_;
    pid_t pid_ = -1;
};

/// Runs a command, returns its exit status and combined output.
inline std::pair<int, std::string> run(const std::string& cmd) {
    std::string out;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return {-1, ""};
    char buf[4096];
    while (size_t n = fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
    const int st = pclose(p);
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

}  // namespace holo::test
