#include "shared/testing/node_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>
#include <sstream>
#include <thread>

extern char** environ;

namespace holo::testing {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string bin(std::string_view exe) {
    std::string s = HOLO_BINARY_DIR "/bin/";
    s += exe;
    return s;
}

std::string source(std::string_view relative) {
    std::string s = HOLO_SOURCE_DIR "/";
    s += relative;
    return s;
}

ExitStatus ExitStatus::exited(int code) { return {Kind::kExited, code, (code & 0xff) << 8}; }
ExitStatus ExitStatus::signaled(int sig) { return {Kind::kSignaled, sig, sig & 0x7f}; }
ExitStatus ExitStatus::from_wait_status(int status) {
    ExitStatus s = WIFEXITED(status) ? exited(WEXITSTATUS(status)) : signaled(WTERMSIG(status));
    s.raw = status;
    return s;
}

std::string ExitStatus::describe() const {
    switch (kind) {
        case Kind::kRunning: return "still running";
        case Kind::kExited: return "exit code " + std::to_string(code);
        case Kind::kSignaled: return "signal " + std::to_string(code) + " (" + strsignal(code) + ")";
    }
    return "?";
}

std::ostream& operator<<(std::ostream& os, const ExitStatus& s) { return os << s.describe(); }

namespace {

/// environ with `extra` ("KEY=value") added, an entry of the same KEY replaced.
std::vector<std::string> merged_environment(const std::vector<std::string>& extra) {
    std::vector<std::string> out;
    auto key_of = [](const std::string& e) { return e.substr(0, e.find('=')); };
    for (char** e = environ; e && *e; ++e) {
        std::string entry = *e;
        bool replaced = false;
        for (const auto& x : extra) replaced = replaced || key_of(x) == key_of(entry);
        if (!replaced) out.push_back(std::move(entry));
    }
    out.insert(out.end(), extra.begin(), extra.end());
    return out;
}

/// The fd the child's stdout and stderr go to (-1: this process's own), per `options`.
Result<int> open_output(const SpawnOptions& options) {
    if (!options.log.empty()) {
        std::error_code ec;
        if (options.log.has_parent_path()) fs::create_directories(options.log.parent_path(), ec);
        const int fd = ::open(options.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) return make_error("{}: cannot open log: {}", options.log.string(), std::strerror(errno));
        return fd;
    }
    return options.quiet ? ::open("/dev/null", O_WRONLY | O_CLOEXEC) : -1;
}

/// In a just-forked child: the parent death signal (exits if the parent is gone already) and the
/// output redirection. Async-signal-safe calls only.
void prepare_child(const SpawnOptions& options, pid_t parent, int out_fd) {
    if (options.parent_death_signal > 0) {
        ::prctl(PR_SET_PDEATHSIG, options.parent_death_signal);
        if (::getppid() != parent) ::_exit(127);
    }
    if (out_fd >= 0) {
        ::dup2(out_fd, STDOUT_FILENO);
        ::dup2(out_fd, STDERR_FILENO);
    }
}

std::vector<char*> c_array(std::vector<std::string>& v) {
    std::vector<char*> out;
    for (auto& s : v) out.push_back(s.data());
    out.push_back(nullptr);
    return out;
}

}  // namespace

Result<NodeProcess> NodeProcess::spawn(std::vector<std::string> argv, SpawnOptions options) {
    if (argv.empty()) return make_error("spawn: empty command");
    // Everything the child needs is built before fork(): between fork and exec only
    // async-signal-safe calls (the test process has threads: gtest's, the test's own).
    std::vector<std::string> env = merged_environment(options.env);
    std::vector<char*> c_argv = c_array(argv), c_env = c_array(env);
    auto out = open_output(options);
    if (!out) return out.error();
    const int out_fd = *out;
    // The child writes its exec errno here; the write end closes on a successful exec.
    int report[2];
    if (::pipe2(report, O_CLOEXEC) != 0) {
        if (out_fd >= 0) ::close(out_fd);
        return make_error("spawn {}: pipe: {}", argv[0], std::strerror(errno));
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int e = errno;
        ::close(report[0]);
        ::close(report[1]);
        if (out_fd >= 0) ::close(out_fd);
        return make_error("fork for {}: {}", argv[0], std::strerror(e));
    }
    if (pid == 0) {
        prepare_child(options, parent, out_fd);
        ::execve(c_argv[0], c_argv.data(), c_env.data());
        const int e = errno;
        (void)!::write(report[1], &e, sizeof e);
        ::_exit(127);
    }
    ::close(report[1]);
    if (out_fd >= 0) ::close(out_fd);
    int child_errno = 0;
    ssize_t n;
    do n = ::read(report[0], &child_errno, sizeof child_errno);
    while (n < 0 && errno == EINTR);
    ::close(report[0]);
    if (n == sizeof child_errno) {
        ::waitpid(pid, nullptr, 0);
        return make_error("exec {}: {}", argv[0], std::strerror(child_errno));
    }
    NodeProcess p;
    p.pid_ = pid;
    p.program_ = argv[0];
    p.options_ = std::move(options);
    return p;
}

Result<NodeProcess> NodeProcess::spawn_shell(const std::string& command, SpawnOptions options) {
    return spawn({"/bin/sh", "-c", command}, std::move(options));
}

Result<NodeProcess> NodeProcess::fork_child(std::function<int()> body, SpawnOptions options) {
    if (!body) return make_error("fork_child: no function to run");
    auto out = open_output(options);
    if (!out) return out.error();
    const int out_fd = *out;
    const pid_t parent = ::getpid();
    std::fflush(nullptr);  // or the child would write this process's buffered output again
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int e = errno;
        if (out_fd >= 0) ::close(out_fd);
        return make_error("fork: {}", std::strerror(e));
    }
    if (pid == 0) {
        prepare_child(options, parent, out_fd);
        for (auto& e : options.env) ::putenv(e.data());
        const int code = body();
        std::fflush(nullptr);
        ::_exit(code);
    }
    if (out_fd >= 0) ::close(out_fd);
    NodeProcess p;
    p.pid_ = pid;
    p.program_ = "forked child";
    p.options_ = std::move(options);
    return p;
}

NodeProcess::NodeProcess(NodeProcess&& o) noexcept
    : pid_(o.pid_), status_(o.status_), program_(std::move(o.program_)), options_(std::move(o.options_)) {
    o.pid_ = -1;
}

NodeProcess& NodeProcess::operator=(NodeProcess&& o) noexcept {
    if (this != &o) {
        if (pid_ > 0) stop(SIGTERM, options_.stop_grace);
        pid_ = o.pid_;
        status_ = o.status_;
        program_ = std::move(o.program_);
        options_ = std::move(o.options_);
        o.pid_ = -1;
    }
    return *this;
}

NodeProcess::~NodeProcess() {
    if (pid_ > 0) stop(SIGTERM, options_.stop_grace);
}

bool NodeProcess::running() {
    if (pid_ <= 0) return false;
    int st = 0;
    pid_t r;
    do r = ::waitpid(pid_, &st, WNOHANG);
    while (r < 0 && errno == EINTR);
    if (r == 0) return true;
    // r < 0 (ECHILD): someone else reaped it; nothing more can be known.
    status_ = r == pid_ ? ExitStatus::from_wait_status(st) : ExitStatus::signaled(0);
    pid_ = -1;
    return false;
}

ExitStatus NodeProcess::wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
        if (std::chrono::steady_clock::now() >= deadline) return ExitStatus{};
        std::this_thread::sleep_for(2ms);
    }
    return status_;
}

void NodeProcess::signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
}

ExitStatus NodeProcess::stop(int first_signal, std::chrono::milliseconds grace) {
    if (!running()) return status_;
    signal(first_signal);
    if (ExitStatus s = wait(grace); !s.running()) return s;
    return kill();
}

ExitStatus NodeProcess::kill() {
    if (!running()) return status_;
    signal(SIGKILL);
    int st = 0;
    pid_t r;
    do r = ::waitpid(pid_, &st, 0);
    while (r < 0 && errno == EINTR);
    status_ = r == pid_ ? ExitStatus::from_wait_status(st) : ExitStatus::signaled(SIGKILL);
    pid_ = -1;
    return status_;
}

std::string NodeProcess::log() const { return options_.log.empty() ? std::string() : read_text(options_.log); }

Result<void> NodeProcess::wait_for_log(std::string_view needle, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        // Read before checking the exit, so a line written just before exiting still counts.
        const bool alive = running();
        const std::string text = log();
        if (text.find(needle) != std::string::npos) return ok();
        if (!alive)
            return make_error("{} ended ({}) before its log said '{}'; log:\n{}", program_, status_.describe(), needle,
                              tail(text));
        if (std::chrono::steady_clock::now() >= deadline)
            return make_error("{}: no '{}' in its log after {} ms; log:\n{}", program_, needle, timeout.count(),
                              tail(text));
        std::this_thread::sleep_for(5ms);
    }
}

CommandOutput run(std::vector<std::string> argv, std::chrono::milliseconds timeout, std::vector<std::string> env) {
    static std::atomic<int> counter{0};
    const fs::path log = fs::temp_directory_path() /
                         ("holo_testing_run_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".log");
    SpawnOptions o;
    o.env = std::move(env);
    o.log = log;
    CommandOutput out;
    auto p = NodeProcess::spawn(std::move(argv), o);
    if (!p) {
        out.status = ExitStatus::exited(127);
        out.text = p.error().message;
        return out;
    }
    out.status = p->wait(timeout);
    if (out.status.running()) out.status = p->kill();
    out.text = read_text(log);
    std::error_code ec;
    fs::remove(log, ec);
    return out;
}

CommandOutput run_shell(const std::string& command, std::chrono::milliseconds timeout) {
    return run({"/bin/sh", "-c", command}, timeout);
}

std::string read_text(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string tail(const std::string& text, int lines) {
    size_t at = text.size();
    if (at > 0 && text[at - 1] == '\n') --at;
    for (int i = 0; i < lines && at != std::string::npos && at > 0; ++i) at = text.rfind('\n', at - 1);
    return at == std::string::npos || at == 0 ? text : text.substr(at + 1);
}

}  // namespace holo::testing
