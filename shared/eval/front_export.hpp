#pragma once
// `holo eval --export-front`: the speed-accuracy front of one exhibit x object x method, taken from
// a sweep run's runs.csv, as the front file the reflection_tracer's quality governor reads
// (frame_budget_ms, governor_front; format in nodes/reflection_tracer/README.md and
// docs/perf/governor.md).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::eval {

struct FrontExportOptions {
    std::string exhibit, object, method;
    /// The governed tracer parameters and their values in the base run (the tracer's defaults,
    /// overridden by the base run's launch arguments).
    std::map<std::string, std::string> base = {{"render_scale", "1"}, {"supersample", "1"}};
    /// Sweep knob -> its launch arguments (eval.yaml graph.knob_args, e.g. "render_scale:={value}
    /// supersample:=1"). A sweep row's level is the base with these set; a row whose arguments set
    /// anything but the governed parameters is not a governor level and is left out.
    std::map<std::string, std::string> knob_args;
    std::string source;   ///< the commands that produced it (written into the file)
};

/// Reads `runs_csv` (runs.csv of `holo eval`), keeps the rows of the exhibit x object x method whose
/// knob is "base" or a sweep of governed parameters only, and returns the front file's text: the Pareto front
/// of (median frame ms, MSE), cheapest first, each level with all governed knobs (the base's where
/// its row swept another), its frame ms, the tracer's CPU ms per frame and its MSE. An error names
/// the file and what is missing (no such rows, a column, a malformed number).
Result<std::string> export_front(const std::filesystem::path& runs_csv, const FrontExportOptions& o);

}  // namespace holo::eval
