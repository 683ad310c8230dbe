#pragma once
// Child processes of the evaluation driver: the other verbs (`holo-scene gt`, `holo-launch`) run as
// children with their output captured in a log file, so a failing stage leaves its log behind and
// the driver's own progress bar stays readable.
//
// Thread-safety: a Child is owned by one thread; spawn() is reentrant.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/types.h>

#include "shared/core/result.hpp"

namespace holo::eval {

/// A running child process. Its destructor stops it (SIGTERM, then SIGKILL after 5 s) if still
/// running, so an early return never leaks a process.
class Child {
public:
    Child() = default;
    Child(Child&& o) noexcept : pid_(o.pid_), argv0_(std::move(o.argv0_)) { o.pid_ = -1; }
    Child& operator=(Child&& o) noexcept;
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;
    ~Child();

    /// Starts argv[0] (a path) with stdout and stderr appended to `log` (created with parents).
    static Result<Child> spawn(const std::vector<std::string>& argv, const std::filesystem::path& log,
                               const std::vector<std::string>& extra_env = {});
    /// Waits up to `timeout` for the exit; the exit code (128 + signal when killed by one), or an
    /// error on timeout (the child keeps running).
    Result<int> wait(std::chrono::milliseconds timeout);
    /// Non-blocking: true when the child has exited (its code is then in exit_code()).
    bool exited();
    int exit_code() const { return code_; }
    /// Sends `sig` to the child only (never a group or a name).
    void signal(int sig);
    /// SIGINT (the launcher's clean stop), then SIGKILL after `grace`; returns the exit code.
    int stop(int first_signal, std::chrono::milliseconds grace);
    pid_t pid() const { return pid_; }

private:
    pid_t pid_ = -1;
    int code_ = -1;
    std::string argv0_;
};

/// Runs a command to completion (spawn + wait). An exit code != 0 is an error naming the command
/// and the last lines of its log.
Result<void> run(const std::vector<std::string>& argv, const std::filesystem::path& log,
                 std::chrono::milliseconds timeout, const std::vector<std::string>& extra_env = {});

/// Installs SIGINT/SIGTERM handlers that only set a flag, so the driver can stop the launches it
/// started instead of leaving them running; stop_requested() reads it (async-signal-safe).
void install_stop_handlers();
bool stop_requested();

/// The last `lines` lines of a text file (for error messages).
std::string tail_of(const std::filesystem::path& file, int lines = 8);

}  // namespace holo::eval
