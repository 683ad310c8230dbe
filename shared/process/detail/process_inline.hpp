#pragma once
// The definitions of shared/process/process.hpp, which includes this file at its end (internal:
// include shared/process/process.hpp, never this file).

#include <fcntl.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <thread>
#include <utility>

#include "shared/process/process.hpp"

extern char** environ;

namespace holo::process {

inline ExitStatus ExitStatus::exited(int code) { return {Kind::kExited, code, (code & 0xff) << 8}; }
inline ExitStatus ExitStatus::signaled(int sig) { return {Kind::kSignaled, sig, sig & 0x7f}; }
inline ExitStatus ExitStatus::lost() { return {Kind::kLost, 0, -1}; }
inline ExitStatus ExitStatus::from_wait_status(int status) {
    ExitStatus s = WIFEXITED(status) ? exited(WEXITSTATUS(status)) : signaled(WTERMSIG(status));
    s.raw = status;
    return s;
}

inline int ExitStatus::shell_code() const {
    switch (kind) {
        case Kind::kExited: return code;
        case Kind::kSignaled: return 128 + code;
        case Kind::kRunning:
        case Kind::kLost: return -1;
    }
    return -1;
}

inline std::string ExitStatus::describe() const {
    switch (kind) {
        case Kind::kRunning: return "still running";
        case Kind::kExited: return "exit code " + std::to_string(code);
        case Kind::kSignaled: return "signal " + std::to_string(code) + " (" + ::strsignal(code) + ")";
        case Kind::kLost: return "reaped elsewhere (status unknown)";
    }
    return "?";
}

inline std::ostream& operator<<(std::ostream& os, const ExitStatus& s) { return os << s.describe(); }

namespace detail {

/// A descriptor of this process, closed when it goes.
class Fd {
public:
    Fd() = default;
    explicit Fd(int fd) : fd_(fd) {}
    Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
    Fd& operator=(Fd&& o) noexcept {
        if (this != &o) {
            reset();
            fd_ = std::exchange(o.fd_, -1);
        }
        return *this;
    }
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() { reset(); }
    void reset() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }
    int get() const { return fd_; }

private:
    int fd_ = -1;
};

/// Everything the child needs, built in the parent: between fork and exec only async-signal-safe
/// calls are allowed, and posix_spawn wants plain arrays.
struct Prepared {
    std::vector<std::string> argv, env;
    std::vector<char*> c_argv, c_env;  ///< c_env empty: this process's environ as it is
    Fd in_owned, out_owned, err_owned;  ///< files and /dev/null opened for the child
    int out_fd = -1, err_fd = -1;       ///< dup'ed onto 1 and 2; -1 leaves the stream as it is
    bool err_to_out = false;            ///< stderr = dup(1), after stdout's redirection
    sigset_t defaults;                  ///< options.default_signals as a set

    char* const* envp() const { return c_env.empty() ? ::environ : const_cast<char* const*>(c_env.data()); }
};

inline std::vector<char*> c_array(std::vector<std::string>& v) {
    std::vector<char*> out;
    out.reserve(v.size() + 1);
    for (auto& s : v) out.push_back(s.data());
    out.push_back(nullptr);
    return out;
}

/// environ with `extra` ("KEY=value") added, an entry of the same KEY replaced.
inline std::vector<std::string> merged_environment(const std::vector<std::string>& extra) {
    auto key_of = [](const std::string& e) { return e.substr(0, e.find('=')); };
    std::vector<std::string> out;
    for (char** e = ::environ; e && *e; ++e) {
        std::string entry = *e;
        const std::string key = key_of(entry);
        const bool replaced =
            std::any_of(extra.begin(), extra.end(), [&](const std::string& x) { return key_of(x) == key; });
        if (!replaced) out.push_back(std::move(entry));
    }
    out.insert(out.end(), extra.begin(), extra.end());
    return out;
}

/// The descriptor `o` asks for (-1: keep this process's), opened here when it is a file.
inline Result<int> open_output(const Output& o, Fd& owned) {
    switch (o.kind) {
        case Output::Kind::kInherit:
        case Output::Kind::kStdout: return -1;
        case Output::Kind::kNull:
            owned = Fd(::open("/dev/null", O_WRONLY | O_CLOEXEC));
            if (owned.get() < 0) return make_error("/dev/null: cannot open: {}", std::strerror(errno));
            return owned.get();
        case Output::Kind::kFile: {
            if (o.path.empty()) return make_error("spawn: an output file with no path");
            std::error_code ec;
            if (o.path.has_parent_path()) std::filesystem::create_directories(o.path.parent_path(), ec);
            const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (o.append ? O_APPEND : O_TRUNC);
            owned = Fd(::open(o.path.c_str(), flags, 0644));
            if (owned.get() < 0) return make_error("{}: cannot open log: {}", o.path.string(), std::strerror(errno));
            return owned.get();
        }
        case Output::Kind::kFd:
            if (o.fd < 0) return make_error("spawn: an output descriptor of {}", o.fd);
            return o.fd;
    }
    return -1;
}

inline Result<void> prepare(const SpawnOptions& o, bool need_argv, Prepared& p) {
    if (need_argv && o.argv.empty()) return make_error("spawn: empty command");
    if (o.stdout_to.kind == Output::Kind::kStdout) return make_error("spawn: stdout cannot go to stdout");
    if (!o.cwd.empty()) {
        std::error_code ec;
        if (!std::filesystem::is_directory(o.cwd, ec))
            return make_error("spawn {}: working directory {} is not a directory", need_argv ? o.argv[0] : "function",
                              o.cwd.string());
    }
    p.argv = o.argv;
    p.c_argv = c_array(p.argv);
    if (!o.env.empty()) {
        p.env = merged_environment(o.env);
        p.c_env = c_array(p.env);
    }
    auto out = open_output(o.stdout_to, p.out_owned);
    if (!out) return out.error();
    p.out_fd = *out;
    auto err = open_output(o.stderr_to, p.err_owned);
    if (!err) return err.error();
    p.err_fd = *err;
    p.err_to_out = o.stderr_to.kind == Output::Kind::kStdout;
    if (o.stdin_null) {
        p.in_owned = Fd(::open("/dev/null", O_RDONLY | O_CLOEXEC));
        if (p.in_owned.get() < 0) return make_error("/dev/null: cannot open: {}", std::strerror(errno));
    }
    for (const auto& [from, to] : o.fds)
        if (from < 0 || to <= STDERR_FILENO)
            return make_error("spawn: descriptor {} as {}: needs a descriptor >= 0 under a number above 2", from, to);
    sigemptyset(&p.defaults);
    for (int s : o.default_signals) sigaddset(&p.defaults, s);
    return ok();
}

/// In a just-forked child: group, parent death signal, outputs, working directory. Async-signal-
/// safe calls only. False (with errno set) when the working directory cannot be entered.
inline bool setup_forked_child(const SpawnOptions& o, const Prepared& p, pid_t parent) {
    if (o.new_process_group) ::setpgid(0, 0);
    if (o.parent_death_signal > 0) {
        ::prctl(PR_SET_PDEATHSIG, o.parent_death_signal);
        if (::getppid() != parent) ::_exit(127);
    }
    if (o.signal_mask) ::sigprocmask(SIG_SETMASK, &*o.signal_mask, nullptr);
    for (int s : o.default_signals) ::signal(s, SIG_DFL);
    if (p.in_owned.get() >= 0) ::dup2(p.in_owned.get(), STDIN_FILENO);
    if (p.out_fd >= 0) ::dup2(p.out_fd, STDOUT_FILENO);
    if (p.err_to_out)
        ::dup2(STDOUT_FILENO, STDERR_FILENO);
    else if (p.err_fd >= 0)
        ::dup2(p.err_fd, STDERR_FILENO);
    for (const auto& [from, to] : o.fds) {
        if (from == to)
            ::fcntl(to, F_SETFD, 0);  // dup2 onto itself would leave close-on-exec set
        else
            ::dup2(from, to);
    }
    return o.cwd.empty() || ::chdir(o.cwd.c_str()) == 0;
}

inline Result<pid_t> start_posix_spawn(const SpawnOptions& o, Prepared& p) {
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t attr;
    ::posix_spawn_file_actions_init(&fa);
    ::posix_spawnattr_init(&attr);
    if (p.in_owned.get() >= 0) ::posix_spawn_file_actions_adddup2(&fa, p.in_owned.get(), STDIN_FILENO);
    if (p.out_fd >= 0) ::posix_spawn_file_actions_adddup2(&fa, p.out_fd, STDOUT_FILENO);
    if (p.err_to_out)
        ::posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    else if (p.err_fd >= 0)
        ::posix_spawn_file_actions_adddup2(&fa, p.err_fd, STDERR_FILENO);
    // glibc >= 2.29 clears close-on-exec when from == to (POSIX.1-2024).
    for (const auto& [from, to] : o.fds) ::posix_spawn_file_actions_adddup2(&fa, from, to);
    if (!o.cwd.empty()) ::posix_spawn_file_actions_addchdir_np(&fa, o.cwd.c_str());
    short flags = 0;
    if (o.new_process_group) {
        flags |= POSIX_SPAWN_SETPGROUP;
        ::posix_spawnattr_setpgroup(&attr, 0);
    }
    if (o.signal_mask) {
        flags |= POSIX_SPAWN_SETSIGMASK;
        ::posix_spawnattr_setsigmask(&attr, &*o.signal_mask);
    }
    if (!o.default_signals.empty()) {
        flags |= POSIX_SPAWN_SETSIGDEF;
        ::posix_spawnattr_setsigdefault(&attr, &p.defaults);
    }
    ::posix_spawnattr_setflags(&attr, flags);
    pid_t pid = -1;
    const int rc = o.search_path ? ::posix_spawnp(&pid, p.c_argv[0], &fa, &attr, p.c_argv.data(), p.envp())
                                 : ::posix_spawn(&pid, p.c_argv[0], &fa, &attr, p.c_argv.data(), p.envp());
    ::posix_spawnattr_destroy(&attr);
    ::posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return make_error("exec {}: {}", o.argv[0], std::strerror(rc));
    return pid;
}

inline Result<pid_t> start_fork_exec(const SpawnOptions& o, Prepared& p) {
    // The child writes {stage, errno} here when chdir or exec fails; a successful exec closes it.
    int report[2];
    if (::pipe2(report, O_CLOEXEC) != 0) return make_error("spawn {}: pipe: {}", o.argv[0], std::strerror(errno));
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int e = errno;
        ::close(report[0]);
        ::close(report[1]);
        return make_error("fork for {}: {}", o.argv[0], std::strerror(e));
    }
    if (pid == 0) {
        int failure[2] = {0, 0};
        if (setup_forked_child(o, p, parent)) {
            failure[0] = 1;
            if (o.search_path)
                ::execvpe(p.c_argv[0], p.c_argv.data(), p.envp());
            else
                ::execve(p.c_argv[0], p.c_argv.data(), p.envp());
        }
        failure[1] = errno;
        (void)!::write(report[1], failure, sizeof failure);
        ::_exit(127);
    }
    ::close(report[1]);
    int failure[2] = {0, 0};
    ssize_t n;
    do n = ::read(report[0], failure, sizeof failure);
    while (n < 0 && errno == EINTR);
    ::close(report[0]);
    if (n == ssize_t(sizeof failure)) {
        pid_t r;
        do r = ::waitpid(pid, nullptr, 0);
        while (r < 0 && errno == EINTR);
        if (failure[0] == 0) return make_error("spawn {}: chdir {}: {}", o.argv[0], o.cwd.string(), std::strerror(failure[1]));
        return make_error("exec {}: {}", o.argv[0], std::strerror(failure[1]));
    }
    return pid;
}

}  // namespace detail

inline Result<Child> spawn(const SpawnOptions& options) {
    detail::Prepared p;
    if (auto r = detail::prepare(options, true, p); !r) return r.error();
    auto pid = options.parent_death_signal > 0 ? detail::start_fork_exec(options, p)
                                                : detail::start_posix_spawn(options, p);
    if (!pid) return pid.error();
    Child c;
    c.pid_ = *pid;
    c.program_ = options.argv[0];
    c.stop_grace_ = options.stop_grace;
    return c;
}

inline Result<Child> fork_call(std::function<int()> body, const SpawnOptions& options) {
    if (!body) return make_error("fork_call: no function to run");
    detail::Prepared p;
    if (auto r = detail::prepare(options, false, p); !r) return r.error();
    const pid_t parent = ::getpid();
    std::fflush(nullptr);  // or the child would write this process's buffered output again
    const pid_t pid = ::fork();
    if (pid < 0) return make_error("fork: {}", std::strerror(errno));
    if (pid == 0) {
        if (!detail::setup_forked_child(options, p, parent)) ::_exit(127);
        for (const auto& e : options.env) {
            const size_t eq = e.find('=');
            if (eq != std::string::npos) ::setenv(e.substr(0, eq).c_str(), e.c_str() + eq + 1, 1);
        }
        int code = 127;
        try {
            code = body();
        } catch (...) {
        }
        std::fflush(nullptr);
        ::_exit(code);
    }
    Child c;
    c.pid_ = pid;
    c.program_ = "forked child";
    c.stop_grace_ = options.stop_grace;
    return c;
}

inline Child::Child(Child&& o) noexcept
    : pid_(std::exchange(o.pid_, -1)), status_(o.status_), program_(std::move(o.program_)), stop_grace_(o.stop_grace_) {}

inline Child& Child::operator=(Child&& o) noexcept {
    if (this != &o) {
        if (pid_ > 0) terminate(stop_grace_);
        pid_ = std::exchange(o.pid_, -1);
        status_ = o.status_;
        program_ = std::move(o.program_);
        stop_grace_ = o.stop_grace_;
    }
    return *this;
}

inline Child::~Child() {
    if (pid_ > 0) terminate(stop_grace_);
}

inline bool Child::reap(int flags) {
    int st = 0;
    pid_t r;
    do r = ::waitpid(pid_, &st, flags);
    while (r < 0 && errno == EINTR);
    if (r == 0) return false;
    // r < 0 (ECHILD): someone else reaped it; how it ended cannot be known.
    status_ = r == pid_ ? ExitStatus::from_wait_status(st) : ExitStatus::lost();
    pid_ = -1;
    return true;
}

inline bool Child::running() { return pid_ > 0 && !reap(WNOHANG); }

inline ExitStatus Child::wait_for(std::chrono::milliseconds timeout) {
    using namespace std::chrono_literals;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
        const auto now = std::chrono::steady_clock::now();
        if (now >= deadline) return ExitStatus{};
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(2ms, deadline - now));
    }
    return status_;
}

inline ExitStatus Child::wait() {
    if (pid_ > 0) reap(0);
    return status_;
}

inline void Child::signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
}

inline ExitStatus Child::terminate(std::chrono::milliseconds grace, int first_signal) {
    if (!running()) return status_;
    signal(first_signal);
    if (ExitStatus s = wait_for(grace); !s.running()) return s;
    return kill();
}

inline ExitStatus Child::kill() {
    if (!running()) return status_;
    signal(SIGKILL);
    return wait();
}

inline pid_t Child::detach() { return std::exchange(pid_, -1); }

}  // namespace holo::process
