#pragma once
// The launch model: what a launch file (docs/launch_format.md) describes once arguments are
// substituted and includes expanded, plus the loader and the checks `holo launch --check` runs.
//
//   launch:
//     - arg: {name: rate_hz, default: "30"}
//     - topic: {name: demo/pattern, type: holo/Blob, slot_size: 1MiB, slots: 6}
//     - node:
//         name: publisher
//         executable: demo_publisher          # build/bin/holo_demo_publisher
//         params: {rate_hz: $(var rate_hz)}
//         remap: ["out:=demo/pattern"]
//
// Every error names file:line:col of the offending key. Nothing here starts a process except
// describe(), which runs `holo_X --describe` to learn a node's ports.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/node/node.hpp"
#include "shared/params/params.hpp"

namespace holo::launch {

struct TopicDecl {
    std::string name;
    std::string type;          ///< message type name, e.g. "holo/Blob"
    uint64_t slot_size = 0;    ///< bytes per slot
    uint32_t slots = 0;        ///< 0 = not given: readers + 2 (ring::recommended_slot_count)
    Location loc;              ///< the `- topic:` entry
    Location type_loc;
};

/// Restart policy after an unexpected exit (a clean exit 0 or kExitConfig is never respawned).
struct RespawnPolicy {
    bool enabled = false;
    double delay_s = 0.5;       ///< first delay; doubles per consecutive crash
    double max_delay_s = 10.0;
    int max_restarts = 5;       ///< restarts allowed within window_s; one more crash gives up
    double window_s = 60.0;
};

struct Remap {
    std::string port;
    std::string topic;
    Location loc;
};

struct NodeDecl {
    std::string name;
    std::string executable;     ///< as written ("demo_publisher")
    std::string exe_path;       ///< resolved: <bin_dir>/holo_<executable>
    std::string params_file;    ///< resolved path, empty = none
    std::string params_file_shown;  ///< as written (relative to the launch file)
    std::vector<std::string> param_args;  ///< "--origin F:L --param k:=v" pairs for the command line
    std::vector<Remap> remaps;
    RespawnPolicy respawn;
    bool wait_ready = true;
    double ready_timeout_s = 10.0;
    bool lockstep = false;
    std::string log_level = "info";
    std::string timing_topic;
    bool shutdown_on_exit = false;  ///< `on_exit: shutdown`: the launch ends when this node ends
    std::vector<std::string> extra_args;  ///< `args:`, passed to the executable verbatim
    Location loc, exe_loc, params_file_loc;
    std::vector<PortDecl> ports;  ///< filled by validate() from --describe
};

struct LaunchModel {
    std::string file;            ///< top launch file
    std::string name;            ///< launch name (file stem unless given)
    std::vector<TopicDecl> topics;
    std::vector<NodeDecl> nodes;
    std::map<std::string, std::string> args;  ///< top-level arguments after overrides
};

struct LoadOptions {
    std::vector<std::string> arg_overrides;  ///< "name:=value" from the command line
    std::string bin_dir;                     ///< where holo_<executable> lives
};

/// Reads the launch file and its includes, substitutes arguments, checks keys and values.
/// Errors (all of them, one per line) name file:line:col.
Result<LaunchModel> load(const std::string& file, const LoadOptions& options);

/// Learns every node's ports (runs `holo_X --describe`, once per executable) and checks the
/// graph: missing executables and params files, remaps of unknown ports, ports bound to
/// undeclared topics, type mismatches, topics with no writer or several, slots too small.
Result<void> validate(LaunchModel& model);

/// The ports an executable declares (`EXE --describe`).
Result<std::vector<PortDecl>> describe(const std::string& exe_path);

/// The topic port `p` of node `n` is bound to (remap or "<node>/<port>").
std::string topic_of(const NodeDecl& n, const std::string& port);

/// Directory of the running executable (/proc/self/exe), the default bin dir.
std::string self_dir();

}  // namespace holo::launch
