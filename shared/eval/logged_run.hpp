#pragma once
// Child processes of the evaluation driver: the other verbs (`holo-scene gt`, `holo-launch`) run as
// children (holo::process, shared/process) with their output appended to a log file, so a failing
// stage leaves its log behind and the driver's own progress bar stays readable.
//
// Thread-safety: run() is reentrant.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::eval {

/// Runs a command to completion with stdout and stderr appended to `log` (created with its
/// parents). An exit code != 0 (128 + the signal when killed by one) is an error naming the
/// command and the last lines of its log; so is a command still running after `timeout` (or, for
/// a timeout above 30 s, when a stop was requested), which is then stopped (SIGTERM, SIGKILL
/// after 2 s).
Result<void> run(const std::vector<std::string>& argv, const std::filesystem::path& log,
                 std::chrono::milliseconds timeout, const std::vector<std::string>& extra_env = {});

/// Installs SIGINT/SIGTERM handlers that only set a flag, so the driver can stop the launches it
/// started instead of leaving them running; stop_requested() reads it (async-signal-safe).
void install_stop_handlers();
bool stop_requested();

/// The last `lines` lines of a text file (for error messages).
std::string tail_of(const std::filesystem::path& file, int lines = 8);

}  // namespace holo::eval
