#pragma once
// The error budget of ours (issue 15, item 2): for each exhibit x object, ours is run with ground
// truth swapped into its stages one after another, in pipeline order (the profile's
// `budget.stages`, e.g. mask, depth, cloud, radiance, static, psi_r; each node's README documents
// its `truth` parameter), and each step's drop in region MSE is the share of ours' error that
// stage accounts for. The steps telescope: the shares add up to ours' error minus what is left
// with every stage swapped, and that rest must be the ground truth's own noise floor (the same
// frame rendered at gt_spp and, with another seed, at spp_factor x gt_spp, scored like a method):
// more is an error no stage owns, i.e. a convention that differs between ours and the ground
// truth. A downstream stage makes the upstream ones moot (true radiance at the hit points needs no
// mask), so the order is the pipeline's and the steps are cumulative.
//
// Thread-safety: value types and pure functions.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shared/eval/metrics.hpp"
#include "shared/eval/report.hpp"

namespace holo::eval {

/// The `truth` value of budget step `i` (0-based: stages[0..i] swapped), e.g. "mask+depth".
std::string budget_step_value(const std::vector<std::string>& stages, size_t i);

/// One row of a case's budget table.
struct BudgetRow {
    std::string label;    ///< "ours", "+ mask", ..., "noise floor"
    std::string swapped;  ///< the `truth` value ("-" for ours, "gt x4" for the floor)
    double mse = 0.0;     ///< region MSE (NaN when not measured)
    size_t pixels = 0;
    double drop = 0.0;    ///< MSE drop from the previous row (NaN for the first)
    double share = 0.0;   ///< drop / (ours - floor) (NaN when either is not measured)
};

/// The budget table of one case from the report's runs of ours (knob "base" and "truth") and the
/// case's noise floor; rows of runs that were not scored have NaN errors.
std::vector<BudgetRow> budget_rows(const Report& r, const std::string& exhibit, const std::string& object);

/// budget.md (one table per case), budget.csv (exhibit, object, step, swapped, mse, region_px,
/// drop, share) into r.out; nothing when the profile has no budget.
Result<void> write_budget(const Report& r);

/// The profile's budget criterion per case: with every stage swapped, ours' MSE is below
/// floor_max x the floor. Empty when the profile sets no floor_max.
std::vector<Criterion> budget_criteria(const Report& r);

}  // namespace holo::eval
