#pragma once
// The supervisor behind `holo launch`: creates the rings, starts the nodes in file order (waiting
// for each to report ready when asked), captures and prefixes their output, respawns crashed
// nodes per policy, answers the control socket, and on SIGINT/SIGTERM (or after --duration)
// stops every node (SIGTERM, then SIGKILL after stop_timeout_s) and removes what it created.
//
// Cleanliness: every node gets PR_SET_PDEATHSIG, so a SIGKILLed launcher takes its nodes along;
// the segments it leaves are stale (owner dead) and the next start reclaims them (ring
// create_segment), as it does a control socket nobody answers.
// Thread-safety: one Supervisor per process, driven from its thread (run()).

#include <string>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/launch/model.hpp"

namespace holo::launch {

struct SupervisorOptions {
    std::string prefix;           ///< shm prefix (default: the launch name)
    std::string socket_path;      ///< default: socket_path_for(launch name)
    double duration_s = 0;        ///< > 0: stop cleanly after this long
    double stop_timeout_s = 5.0;  ///< SIGTERM -> SIGKILL
    std::vector<std::string> arg_overrides;  ///< kept for --reload-params (reloads the launch file)
    std::string bin_dir;
};

/// Runs the launch until stopped. Returns the process exit code: 0 after a clean stop, 1 when
/// set-up failed (the error is logged) or when a node with `on_exit: shutdown` failed.
int supervise(LaunchModel model, const SupervisorOptions& options);

/// Removes what SIGKILLed launches left in /dev/shm: every node status segment whose launcher
/// is gone (and whose node has exited), then the rings of those launches' prefixes that have no
/// live owner or writer. Every start of a launch calls it; `holo launch --clean` runs it alone.
/// Returns the shm names removed.
std::vector<std::string> reclaim_stale_launches();

/// The launch name made shm-safe (letters, digits, '_', '-'): the default shm prefix.
std::string default_prefix(const std::string& launch_name);

/// The command line the supervisor runs node `n` with. `params_path` replaces the params file's
/// path (the supervisor passes its snapshot, /proc/self/fd/3); `status_name` may be empty.
std::vector<std::string> node_command(const NodeDecl& n, const std::string& prefix, const std::string& status_name,
                                      const std::string& params_path, const std::vector<std::string>& overrides);

}  // namespace holo::launch
