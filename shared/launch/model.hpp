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
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/node/node.hpp"
#include "shared/params/params.hpp"
#include "shared/shm/shm.hpp"

namespace holo::launch {

struct TopicDecl {
    std::string name;
    std::string type;          ///< message type name, e.g. "holo/Blob"
    uint64_t slot_size = 0;    ///< bytes per slot
    uint32_t slots = 0;        ///< 0 = not given: readers + 2 (ring::recommended_slot_count)
    /// `expect_writer: false`: no writer is not an error (a ring a node opens but reads only when
    /// configured to, e.g. eye/<k> while eye tracking is off and no eye_tracker runs).
    bool expect_writer = true;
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

/// A topic the node opens by itself, declared in the launch file (`writes:` / `reads:`) because
/// its executable cannot know it from --describe (bag_player: the topics come from the bag).
struct DeclaredTopic {
    std::string topic;
    std::string type;          ///< message type name as written
    PortDirection direction = PortDirection::kOut;
    Location loc;              ///< the `topic: type` pair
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
    /// > 0: a ready node whose heartbeat is older than this is killed and respawned (the
    /// supervisor's watchdog); 0 = no watchdog.
    double watchdog_s = 0;
    bool lockstep = false;
    std::string log_level = "info";
    std::string timing_topic;
    bool shutdown_on_exit = false;  ///< `on_exit: shutdown`: the launch ends when this node ends
    std::vector<std::string> extra_args;  ///< `args:`, passed to the executable verbatim
    Location loc, exe_loc, params_file_loc;
    std::vector<DeclaredTopic> declared;  ///< `writes:` then `reads:`
    std::vector<PortDecl> ports;  ///< filled by validate() from --describe
    bool ports_known = false;     ///< set by validate() once `ports` is what the executable declares
};

/// One end of a topic: a described port (remapped or not) or a declared `writes:`/`reads:` entry.
struct Binding {
    std::string topic;
    std::string who;   ///< "node.port", or "node.writes[topic]" / "node.reads[topic]"
    PortDecl port;     ///< for a declared topic of an unknown type: only direction and type_name
    bool declared = false;
    bool known_type = true;  ///< false: a declared type name no message in msgs/ has
    Location loc;
};
/// The bindings of node `n`: its ports (needs ports_known), then its declared topics.
std::vector<Binding> bindings(const NodeDecl& n);

/// The port description (type name, version, hash, fixed size) of message type `type_name`
/// (every type in msgs/), or nullopt. The launcher needs it for topics only declared nodes touch.
std::optional<PortDecl> message_type(std::string_view type_name);
/// The type names message_type() knows, comma-separated (for error messages).
std::string known_message_types();

struct LaunchModel {
    std::string file;            ///< top launch file
    std::string name;            ///< launch name (file stem unless given)
    std::vector<TopicDecl> topics;
    std::vector<NodeDecl> nodes;
    std::map<std::string, std::string> args;  ///< top-level arguments after overrides
    /// Who may map the launch's ring and status segments: owner only (0600, the default), or a
    /// group named by the top file's `shm_group:` key (0660; the user must be a member).
    std::string shm_group;
    shm::ShmAccess shm_access;
    /// Entries an `if:` / `unless:` left out, e.g. "node eye_tracker0 (launch/x.yaml:12:5)", in
    /// file order: their keys were checked, nothing of them runs.
    std::vector<std::string> skipped;
};

struct LoadOptions {
    std::vector<std::string> arg_overrides;  ///< "name:=value" from the command line
    std::string bin_dir;                     ///< where holo_<executable> lives
    /// Reads a launch file (the top file and every include) given its resolved path; unset, from
    /// disk. An error means "no such file". The fuzz target serves files from memory with it.
    std::function<Result<std::string>(const std::string& path)> read_file;
};

/// Reads the launch file and its includes, substitutes arguments, checks keys and values.
/// Errors (all of them, one per line) name file:line:col.
Result<LaunchModel> load(const std::string& file, const LoadOptions& options);

/// Learns every node's ports (runs `holo_X --describe`, once per executable) and checks the
/// graph: missing executables and params files, remaps of unknown ports, ports bound to
/// undeclared topics, type mismatches, topics with no writer or several, slots too small.
Result<void> validate(LaunchModel& model);

/// The graph half of validate(), on nodes whose `ports` are known (ports_known): remaps of
/// unknown ports, undeclared topics, type mismatches, unknown declared types, slots too small,
/// topics with no writer (only when every node's ports are known) or several. Starts nothing.
/// Each error is appended to `errors` with its file:line:col.
void check_graph(const LaunchModel& model, std::vector<std::string>& errors);

/// The slot count the launcher gives topic `t`: `slots:` or the readers' recommended count plus
/// two (needs the nodes' ports known).
uint32_t slot_count(const LaunchModel& model, const TopicDecl& t);

/// Appends a located error when the rings of `model` (slot_count() each) need more than the size
/// of /dev/shm, naming the largest topic. validate() runs it, so `--check` says so; the free
/// space, which changes from run to run, is checked when the launch creates the rings.
void check_shm_budget(const LaunchModel& model, std::vector<std::string>& errors);

/// The ports an executable declares (`EXE --describe`).
Result<std::vector<PortDecl>> describe(const std::string& exe_path);

/// The topic port `p` of node `n` is bound to (remap or "<node>/<port>").
std::string topic_of(const NodeDecl& n, const std::string& port);

/// Directory of the running executable (/proc/self/exe), the default bin dir.
std::string self_dir();

}  // namespace holo::launch
