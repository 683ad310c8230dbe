#pragma once
// The evaluation plan, configs/scenarios/eval.yaml: how the graph is launched (launch file,
// argument templates per method and sweep knob, the Table 3 step mapping) and the quick / full
// profiles (exhibits x objects x methods, frames, view size, ground-truth spp, sweeps).
// Parsed with holo::Params, so a typo is an error naming file:line and the key.
//
// Thread-safety: value types.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::eval {

struct GraphConfig {
    std::string launch;                 ///< relative to the repository root
    std::string views_topic = "tracer/views";
    std::string tracer_node = "reflection_tracer";
    std::string cloud_topic;            ///< merged PointCloud ring (points per frame), optional
    std::vector<std::string> args;      ///< templates: {exhibit} {frames} {start} {size}
    /// Frames the camera drivers publish before the first exhibit frame (the static background
    /// gamma_s): a frame's Header.seq is background_frames + (frame - start_frame).
    int background_frames = 0;
    std::vector<std::string> gate_cameras, gate_after;  ///< CameraGate (graph_runner.hpp)
    std::map<std::string, std::vector<std::string>> method_args;
    std::map<std::string, std::string> knob_args;  ///< knob -> "arg:={value}"
    /// CPU-time groups (Table 3, CPU version): name -> ring topic patterns whose writer processes
    /// form the group ('*' at the end matches any suffix), in file order.
    std::vector<std::pair<std::string, std::vector<std::string>>> cpu_groups;
    /// method -> [(paper step, node[:step] patterns)], in file order.
    std::map<std::string, std::vector<std::pair<std::string, std::vector<std::string>>>> table3;
};

struct Sweep {
    std::string knob;
    std::vector<std::string> values;
};

struct Profile {
    std::string name;
    std::vector<std::string> exhibits;  ///< names under configs/exhibits/ ("all" = every file)
    std::vector<std::string> objects;   ///< names under configs/scenarios/objects/
    std::vector<std::string> methods;
    int start_frame = 0;                ///< first exhibit frame the graph plays
    int frames = 12;                    ///< frames played from start_frame
    std::vector<int> eval_frames;       ///< exhibit frames scored (in [start, start + frames))
    int view_size = 64;
    int camera_width = 0, camera_height = 0;  ///< RGBD camera size override (0 = the exhibit's)
    int gt_spp = 64;
    std::vector<int> mcpt_spp;
    std::map<std::string, std::vector<Sweep>> sweeps;  ///< method -> knobs
    std::vector<std::string> sweep_exhibits;           ///< where the sweeps run (default: the first)
    /// Methods whose sweeps run on every exhibit of the profile (first object), not only on
    /// sweep_exhibits (e.g. mcpt, for the per-exhibit MCPT comparison).
    std::vector<std::string> sweep_every_exhibit;
    /// The pass criterion `require.ours_over_ibl_max`: on every exhibit x object with base runs of
    /// both, ours' region MSE must be below this factor x IBL's (0 = not checked). A run that
    /// misses it fails `holo eval` (exit 1) like a failed stage.
    double ours_over_ibl_max = 0.0;
    /// Methods also run on every exhibit (first object) with the camera sensor model switched off
    /// (`sensor.enabled: false`: exact depth, noise-free colour; the front end still runs), the
    /// setting closest to the paper's synthetic Table 1, whose point cloud was extracted directly
    /// from noise-free frames. Scored against the same ground truth; knob "sensor", value "off".
    std::vector<std::string> ideal_sensor_methods;
    /// Stability scenarios (configs/scenarios/stability.yaml) run by this profile after the graph
    /// runs; ["all"] = every scenario. A scenario that does not hold fails `holo eval`.
    std::vector<std::string> stability;
    /// The error budget (`budget:`; shared/eval/budget.hpp): ours' stages swapped for ground truth
    /// one after another in this order (cumulative), on every exhibit x object of the profile.
    /// Empty = no budget runs.
    std::vector<std::string> budget_stages;
    bool budget_all_only = false;    ///< `steps: all`: only the run with every stage swapped
    int budget_spp_factor = 4;       ///< the swaps' paths per pixel = this x gt_spp (and the floor's)
    /// Pass criterion: with every stage swapped, ours' region MSE must be below this x the ground
    /// truth's noise floor (0 = not checked).
    double budget_floor_max = 0.0;
};

struct EvalConfig {
    std::string file;
    GraphConfig graph;
    std::map<std::string, Profile> profiles;
};

Result<EvalConfig> load_eval_config(const std::string& path);

/// Replaces every "{key}" in `text` by vars[key] (unknown keys stay as they are).
std::string substitute(std::string text, const std::map<std::string, std::string>& vars);

/// True when `name` matches `pattern`: equal, or pattern ends with '*' and name starts with the
/// rest.
bool glob_match(const std::string& pattern, const std::string& name);

}  // namespace holo::eval
