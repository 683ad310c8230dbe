#pragma once
// What the compositor's overlay says about the rest of the graph: which nodes are not delivering
// (gone, failed, stalled, stopping) and which are starved because an input's writer is one of
// them, followed upstream through running nodes as `holo node list` does (shared/launch's
// supervisor). Read from the nodes' status segments (shared/node/status.hpp), read-only; the
// launcher knows more (a backoff's reason, the respawn count), the overlay only needs who.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace holo::compositor {

enum class NodeCondition { kRunning, kStarting, kGone, kFailed, kStalled, kStopping };

/// One node as its status segment shows it.
struct NodeHealth {
    std::string name;
    NodeCondition condition = NodeCondition::kRunning;
    double silent_s = 0.0;              ///< seconds since its last heartbeat (kStalled)
    std::vector<std::string> inputs;    ///< topics it reads
    std::vector<std::string> outputs;   ///< topics it writes
};

/// "gone", "failed", "stalled", "stopping", "starting", "running".
const char* condition_name(NodeCondition c);

/// A node is stalled after this long without a heartbeat, or three of its own frames when those
/// are longer (the launcher's rule for `stalled`).
inline constexpr double kStallS = 5.0;

/// Every node of launch prefix `prefix` with a status segment in /dev/shm, sorted by name.
/// `now_ns`: CLOCK_MONOTONIC. A segment that is not a status segment of this build is skipped.
std::vector<NodeHealth> read_graph_health(std::string_view prefix, int64_t now_ns);

/// The overlay's lines: "<node> stalled: no heartbeat for 6.2 s", "<node> gone" (died: respawning
/// or failed), "<node> failed: start-up failed", and for running nodes an input of which comes
/// from one of those, "<node> starved (<writer> stalled)" naming the first node upstream that is
/// not delivering. Empty when every node runs. Pure; the order follows `nodes`.
std::vector<std::string> health_lines(const std::vector<NodeHealth>& nodes);

}  // namespace holo::compositor
