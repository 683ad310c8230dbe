#pragma once
// Runs the real node graph for the evaluation: starts `holo-launch FILE arg:=value ... --prefix P`
// as a child, attaches to the tracer's views ring as a lockstep reader (so no frame is skipped and
// the replay is deterministic), copies the views of the wanted source frames, and collects every
// NodeTiming published on the launch's timing rings (found by type in /dev/shm). Stops the launch
// (SIGINT, the launcher's clean stop) once the last wanted frame arrived or on timeout.
//
// Thread-safety: run_graph is reentrant (each run has its own prefix and child).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "msgs/render.hpp"
#include "shared/core/result.hpp"
#include "shared/eval/config.hpp"
#include "shared/eval/views.hpp"

namespace holo::eval {

/// Paces the camera drivers in step with each other: the harness attaches to each camera ring as
/// one more lockstep reader and takes camera frame N (which lets every driver publish N + 1) only
/// once every camera's chain has published its output for N on the `after` rings (counted from
/// the segments, read-only). So all four cameras stay on the same frame and a node that reads
/// every input eagerly (the merger keeps the newest frame per camera) still sees matching frames.
/// A chain that drops a frame holds the gate for at most `timeout`, then the gate opens anyway
/// (counted in GraphResult::gate_timeouts).
struct CameraGate {
    std::vector<std::string> cameras;       ///< e.g. cam0/rgbd .. cam3/rgbd
    std::vector<std::string> after;         ///< e.g. cam0/fg .. cam3/fg
    std::chrono::milliseconds timeout{4000};
    bool enabled() const { return !cameras.empty(); }
};

struct GraphRun {
    std::filesystem::path holo_launch;       ///< path of the holo-launch executable
    std::filesystem::path launch_file;
    std::vector<std::string> args;           ///< "name:=value" launch arguments
    std::string prefix;                      ///< unique shm prefix of this run
    std::string views_topic = "tracer/views";
    std::set<uint64_t> wanted;               ///< HdrViews header.seq values to copy
    uint64_t last_seq = 0;                   ///< stop once a frame with seq >= this arrived
    std::filesystem::path log;               ///< the launcher's output
    std::chrono::seconds timeout{600};
    std::chrono::seconds attach_timeout{60}; ///< until the views ring exists
    CameraGate gate;
    std::string cloud_topic;                 ///< PointCloud ring to count points on ("" = none)
    uint64_t cpu_from_seq = 0;               ///< start of the CPU-time window (see GraphResult)
    /// Called for every HdrViews frame delivered (seq), for the progress bar.
    std::function<void(uint64_t)> on_frame;
    /// Called after every delivered frame with its seq and the run's prefix, for scenario actions
    /// (e.g. SIGKILL the writer of a ring at some frame); may be empty.
    std::function<void(uint64_t seq, const std::string& prefix)> on_frame_action;
    /// Called before the launch is stopped (e.g. to SIGCONT a node a scenario stopped).
    std::function<void(const std::string& prefix)> before_stop;
};

/// One NodeTiming as collected (the message copied out of the ring).
struct TimingRecord {
    std::string topic;
    msgs::NodeTiming timing;
};

struct GraphResult {
    std::map<uint64_t, ViewSet> views;       ///< by HdrViews header.seq
    std::vector<uint64_t> delivered;         ///< header.seq of every frame delivered, in order
    std::vector<int64_t> publish_ns;         ///< ring publish time of each delivered frame
    std::vector<TimingRecord> timings;
    uint64_t views_missed = 0;               ///< frames the lockstep reader skipped (should be 0)
    uint64_t timing_missed = 0;              ///< NodeTiming frames skipped by the live readers
    std::map<uint64_t, uint32_t> cloud_points;  ///< PointCloud.count by header.seq (live reader)
    uint64_t gate_frames = 0;                ///< camera frames the gate let through
    uint64_t gate_timeouts = 0;              ///< of those, released by timeout (a chain dropped one)
    int launch_exit = 0;
    /// CPU time (user + system, /proc/<pid>/stat) each ring's writer process spent between the
    /// first delivered frame with seq >= GraphRun::cpu_from_seq and the last wanted frame, by
    /// topic (e.g. cam0/mask = background_subtractor0), and the frames delivered in that window.
    /// On a machine shared with other work this is the cost that does not depend on the load,
    /// unlike the nodes' wall-clock NodeTiming. A writer that was restarted in the window is left
    /// out.
    std::map<std::string, double> cpu_ms;
    uint64_t cpu_frames = 0;
};

/// Runs the graph as described; a launcher that fails to start, a views ring that never appears or
/// a timeout before last_seq is an error carrying the tail of the launcher's log.
Result<GraphResult> run_graph(const GraphRun& run);

/// A run of the evaluation's graph (eval.yaml's `graph`): holo_launch, launch_file, the views and
/// cloud topics and the camera gate from `gc`; its arguments, frames, prefix and log are the
/// caller's.
GraphRun base_graph_run(const std::filesystem::path& holo_launch, const std::filesystem::path& launch_file,
                        const GraphConfig& gc);

/// What the templates of gc.args substitute: {exhibit} {frames} {start} {bg} {size}.
std::map<std::string, std::string> graph_arg_values(const std::filesystem::path& exhibit, int frames, int start,
                                                    const GraphConfig& gc, int view_size);

}  // namespace holo::eval
