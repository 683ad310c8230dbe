#pragma once
// The `truth` parameters of a node that can publish ground truth for holo eval's error budget
// (shared/eval/budget.hpp): truth (the stage list), truth_exhibit, truth_start_frame,
// truth_background_frames. Header-only, for the node's Config::parse (nodes link shared/params).

#include <string>

#include "shared/params/params.hpp"
#include "shared/synth/truth_frames.hpp"

namespace holo::synth {

/// Reads the truth parameters for `stage` (e.g. "mask", "depth") into `opt` and returns whether
/// `truth` names the stage; an unknown stage name, or the stage on without truth_exhibit, is an
/// error added to `p` naming the key.
inline bool parse_truth_params(Params& p, const std::string& stage, TruthFrames::Options& opt) {
    bool on = false;
    if (auto names = truth_names(p.get<std::string>("truth", ""), stage); !names)
        p.add_error("truth", names.error().message);
    else
        on = *names;
    opt.exhibit = p.get<std::string>("truth_exhibit", "");
    opt.start_frame = p.get("truth_start_frame", opt.start_frame, Range<int>{0, 1 << 24});
    opt.background_frames = p.get("truth_background_frames", opt.background_frames, Range<int>{0, 1 << 20});
    if (on && opt.exhibit.empty())
        p.add_error("truth_exhibit",
                    "required with truth " + stage + ": the exhibit file the camera drivers play, found nothing");
    return on;
}

}  // namespace holo::synth
