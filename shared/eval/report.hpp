#pragma once
// The evaluation's outputs: every scored run, and the tables, CSV files and Markdown summary
// written from them (docs/results/ for a full run).
//
// Thread-safety: value types; write_report is reentrant.

#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/eval/config.hpp"
#include "shared/eval/metrics.hpp"

namespace holo::eval {

/// One scored run: a method at one knob setting on one exhibit variant.
struct RunResult {
    std::string exhibit, object, method;
    std::string knob = "base", value = "-";
    RegionError error;                    ///< pooled over the four views and the evaluated frames
    std::vector<std::pair<int, RegionError>> per_frame;  ///< by scored exhibit frame (four views pooled)
    TimingStats frame;                    ///< per-frame time of the reflection step (ms)
    std::map<std::string, double> steps;  ///< Table 3 paper steps (ms per frame)
    double pipeline_fps = 0.0;            ///< frames delivered per second by the lockstep graph
    size_t frames_delivered = 0;
    uint64_t views_missed = 0;
    double fg_points = 0.0;               ///< mean PointCloud.count over the scored frames
    std::map<std::string, double> tracer_steps;  ///< the tracer node's own steps (ms per frame)
    std::map<std::string, double> cpu_ms_per_frame;  ///< CPU time per frame by cpu_groups name
    std::vector<std::string> cpu_group_order;        ///< the groups in config order
    uint64_t gate_timeouts = 0;           ///< camera frames the gate released by timeout
};

/// Where a report's numbers come from (written at the top of summary.md and stability.md).
struct Provenance {
    std::string command, commit, commit_subject, dirty_files, machine, started, load_start, load_end;
    std::string dirty_list;  ///< paths that differed from the commit (git status), space-separated
    double wall_s = 0.0;
};
/// Markdown lines stating the provenance.
std::string provenance_markdown(const Provenance& p);

/// A pass criterion of the profile and its outcome (e.g. ours below 1.0 x IBL on living_room/vase).
struct Criterion {
    std::string what, detail;
    bool holds = false;
};

struct Report {
    Provenance provenance;
    std::vector<Criterion> criteria;
    std::vector<std::string> stability_verdicts;  ///< one line per scenario run by the profile
    Profile profile;
    std::string config_file;
    std::filesystem::path out;
    std::vector<RunResult> runs;
    std::map<std::tuple<std::string, std::string, int>, size_t> gt_region_px;
    /// The ground truth's noise floor per exhibit x object (budget.hpp): the ground truth at
    /// spp_factor x gt_spp with another seed, scored against the gt_spp one, pooled over frames.
    std::map<std::pair<std::string, std::string>, RegionError> budget_floor;
    std::vector<std::string> failures;   ///< stages that failed (with reasons)
    std::vector<std::string> blocked;    ///< stages not run (missing dependencies)
};

/// Writes runs.csv, table1.{md,csv}, table3.md, mcpt.md, speed_accuracy.csv, step_scaling.csv and
/// summary.md into report.out.
Result<void> write_report(const Report& report);

/// The Pareto flags of the speed-accuracy rows of one exhibit (index-aligned with `runs`).
std::vector<bool> front_flags(const std::vector<const RunResult*>& runs);

}  // namespace holo::eval
