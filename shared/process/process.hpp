#pragma once
// Child processes, once: start one from an argument vector (no shell), with extra environment, a
// working directory, stdout/stderr to a file, /dev/null, a descriptor or inherited, optionally in
// a process group of its own; signal it; wait for it with a timeout; stop it (a signal, a grace,
// then SIGKILL); and always reap it. A Child that is not detached is stopped and reaped by its
// destructor, so an early return never leaves a process behind.
//
// Start-up goes through posix_spawn (glibc reports an exec failure as its return value: a missing
// executable is an Error naming the path, not a mystery exit code 127). PR_SET_PDEATHSIG has no
// posix_spawn attribute, so a child that asks for a parent death signal is started with fork +
// execve instead, with only async-signal-safe calls between the two (the parent may have
// threads) and the exec errno sent back through a close-on-exec pipe.
//
// Header-only (like shared/core) so that any target can use it without a change to its link line;
// the definitions are in detail/process_inline.hpp, which only this header includes.
// Failure policy: resource failures (open, fork, exec) are holo::Result errors; nothing here
// throws across the API, exits, or logs.
// Thread-safety: a Child is owned by one thread; spawn() may run in several threads at once.

#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::process {

/// How a child ended, or that it has not ended yet.
struct ExitStatus {
    enum class Kind {
        kRunning,   ///< not ended (or not waited for long enough)
        kExited,    ///< exit(code)
        kSignaled,  ///< killed by signal `code`
        kLost,      ///< reaped by someone else (waitpid gave ECHILD): how it ended is unknown
    };
    Kind kind = Kind::kRunning;
    int code = 0;  ///< exit code (kExited) or signal number (kSignaled)
    int raw = -1;  ///< the waitpid() status word, -1 while running or when lost

    static ExitStatus exited(int code);
    static ExitStatus signaled(int sig);
    static ExitStatus lost();
    static ExitStatus from_wait_status(int status);

    bool running() const { return kind == Kind::kRunning; }
    /// Exited with code 0.
    bool success() const { return kind == Kind::kExited && code == 0; }
    /// The shell's number: the exit code, 128 + the signal, -1 while running or when lost.
    int shell_code() const;
    /// "exit code 0", "signal 9 (Killed)", "still running", "reaped elsewhere (status unknown)".
    std::string describe() const;
    /// Compares kind and code (not `raw`).
    bool operator==(const ExitStatus& o) const { return kind == o.kind && code == o.code; }
};
std::ostream& operator<<(std::ostream& os, const ExitStatus& s);

/// Where a child's stdout or stderr goes.
struct Output {
    enum class Kind {
        kInherit,  ///< this process's own
        kNull,     ///< /dev/null
        kFile,     ///< `path`, created with its parent folders; truncated, or appended to
        kFd,       ///< `fd`, a descriptor of this process (the caller keeps and closes it)
        kStdout,   ///< (stderr only) wherever stdout goes
    };
    Kind kind = Kind::kInherit;
    std::filesystem::path path;
    bool append = false;
    int fd = -1;

    static Output inherit() { return {}; }
    static Output null() { return {Kind::kNull, {}, false, -1}; }
    static Output file(std::filesystem::path path, bool append = false) {
        return {Kind::kFile, std::move(path), append, -1};
    }
    static Output descriptor(int fd) { return {Kind::kFd, {}, false, fd}; }
    static Output same_as_stdout() { return {Kind::kStdout, {}, false, -1}; }
};

struct SpawnOptions {
    /// argv[0] is the program: a path, or with `search_path` a name looked up in PATH.
    std::vector<std::string> argv;
    /// "KEY=value" entries added to (or replacing the same KEY in) this process's environment.
    std::vector<std::string> env;
    /// The child's working directory (must exist); empty: this process's. A relative argv[0] is
    /// resolved in it.
    std::filesystem::path cwd;
    Output stdout_to;
    Output stderr_to;
    /// stdin from /dev/null instead of this process's.
    bool stdin_null = false;
    /// Descriptors of this process that the child gets, {from, to} with `to` above 2 (e.g. a params
    /// memfd as fd 3; from == to passes it under its own number), dup'ed in order after stdin,
    /// stdout and stderr, so a `to` must not be a later entry's `from`. The caller keeps and
    /// closes `from`.
    std::vector<std::pair<int, int>> fds;
    /// The child's blocked-signal mask; unset, it inherits the spawning thread's.
    std::optional<sigset_t> signal_mask;
    /// Signals set back to SIG_DFL in the child (one this process ignores stays ignored across
    /// exec otherwise, e.g. SIGPIPE).
    std::vector<int> default_signals;
    bool search_path = false;
    /// The child leads a new process group (setpgid(0, 0)): a terminal's Ctrl-C then reaches only
    /// this process, which decides how its children stop. signal() still reaches only the child.
    bool new_process_group = false;
    /// > 0: sent to the child when the thread that spawned it ends (PR_SET_PDEATHSIG); a child
    /// whose parent is already gone by then exits with 127. Uses fork + execve.
    int parent_death_signal = 0;
    /// How long the destructor (and move assignment over a running child) waits after SIGTERM
    /// before SIGKILL.
    std::chrono::milliseconds stop_grace{5000};

    /// stdout and stderr both to `log` (the usual log file of a child).
    SpawnOptions& log_to(std::filesystem::path log, bool append = false) {
        stdout_to = Output::file(std::move(log), append);
        stderr_to = Output::same_as_stdout();
        return *this;
    }
};

class Child;

/// Starts `options.argv`. Fails, with nothing left running, when argv is empty, an output file
/// cannot be opened, the working directory does not exist, or the program cannot be executed
/// ("exec /path/x: No such file or directory").
Result<Child> spawn(const SpawnOptions& options);

/// Runs `body` in a forked copy of this process (no exec), which leaves with body's return value
/// through _exit (no atexit handlers, no static destructors; stdio is flushed). `options.argv` is
/// not used; env, cwd, outputs, group and parent death signal apply as for spawn(). For library
/// code a test must SIGKILL mid-work. Fork only while this process runs one thread: the child
/// holds only the forking thread, and a lock another thread held stays locked in it.
Result<Child> fork_call(std::function<int()> body, const SpawnOptions& options = {});

/// A child process this process started. Move-only.
class Child {
public:
    Child() = default;
    Child(Child&& o) noexcept;
    /// Stops (terminate(stop_grace)) a child this one still owns, then takes `o`'s.
    Child& operator=(Child&& o) noexcept;
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;
    /// terminate(stop_grace) unless it was reaped or detached.
    ~Child();

    /// The child's pid; -1 once it was reaped or detached (or for a default-constructed Child).
    pid_t pid() const { return pid_; }
    /// argv[0] ("forked child" for fork_call).
    const std::string& program() const { return program_; }

    /// Non-blocking: reaps the child if it has exited. False once reaped.
    bool running();
    /// Waits up to `timeout` for the exit (polling every 2 ms). kRunning when it still runs
    /// then: it is left running. wait_for(0ms) is one poll.
    ExitStatus wait_for(std::chrono::milliseconds timeout);
    /// Blocks until the child exits.
    ExitStatus wait();
    /// The status once reaped (kRunning before).
    const ExitStatus& status() const { return status_; }
    /// Sends `sig` to this child only (never its group or a name); no-op once reaped.
    void signal(int sig);
    /// Sends `first_signal`, waits up to `grace`, then SIGKILL; always reaps. How it ended.
    ExitStatus terminate(std::chrono::milliseconds grace, int first_signal = SIGTERM);
    /// SIGKILL and reap.
    ExitStatus kill();
    /// Gives the child up: it is no longer signalled, waited for or reaped by this object (the
    /// caller reaps it, e.g. with waitpid(-1)). Returns its pid (-1 if there was none).
    pid_t detach();

private:
    friend Result<Child> spawn(const SpawnOptions&);
    friend Result<Child> fork_call(std::function<int()>, const SpawnOptions&);
    /// waitpid with `flags`; true (and the status kept) once the child was reaped.
    bool reap(int flags);

    pid_t pid_ = -1;
    ExitStatus status_;
    std::string program_;
    std::chrono::milliseconds stop_grace_{5000};
};

}  // namespace holo::process

#include "shared/process/detail/process_inline.hpp"
