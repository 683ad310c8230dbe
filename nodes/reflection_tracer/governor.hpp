#pragma once
// The quality governor of reflection_tracer: given a frame-time budget, it moves the node along a
// measured speed-accuracy front (a small YAML file beside the exhibit, exported from `holo eval`'s
// sweeps) so the frame time stays within the budget at the best accuracy the front allows.
//
// Pure and deterministic: the node feeds it each frame's measured time and applies the knobs of
// the level it returns; tests drive it with synthetic times. A level's knobs are those that can
// change between two frames without a restart and without changing what the node publishes:
// `render_scale` renders the views at a fraction of their size and resamples them to the
// published size (so the compositor's layout and window stay as they are), `supersample` sets the
// psi_r samples per pixel. Either change re-traces psi_r once (one slower frame, which the
// controller does not judge).
//
// The controller (docs/perf/governor.md): a frame counts as over when it takes longer than the
// budget. After `down_after` such frames in a row it steps down at once to the best level whose
// predicted time fits `down_target` x budget (prediction: the current level's smoothed measured
// frame time scaled by the front's ratio of CPU ms, so the front's absolute figures, measured on
// another machine or view size, only order and space the levels). It steps up one level at a time, only after
// `up_after` judged frames at the current level whose smoothed time predicts the next level
// under `up_margin` x budget. The ratio between two neighbouring levels starts as the front's ratio
// of CPU ms and is replaced by the ratio measured on this machine at each up-step between them
// (within 2x of the front's), so an up-step that did not fit is not tried again on the front's
// word alone. An up-step that is stepped down from again within `up_after`
// frames bars that level for `retry_after` frames, doubling with each failure (up to 16x), so a
// budget between two levels does not make it oscillate.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/reflection_tracer/image.hpp"
#include "nodes/reflection_tracer/scene_types.hpp"
#include "shared/core/result.hpp"

namespace holo::rt {

/// What a governor level sets in the tracer.
struct QualityKnobs {
    float render_scale = 1.0f;  ///< views rendered at round(size x scale), resampled to size
    int supersample = 1;        ///< N x N psi_r samples per rendered pixel
    bool operator==(const QualityKnobs&) const = default;
};

/// One point of the speed-accuracy front.
struct FrontLevel {
    std::string name;       ///< for logs and the status line ("" = made from the knobs)
    QualityKnobs knobs;
    double frame_ms = 0;    ///< the tracer's median frame time (wall) where it was measured; informative
    double cpu_ms = 0;      ///< the tracer's CPU ms per frame at this level: the level's cost
    double error = 0;       ///< its measured error (MSE in the dynamic region); informative
};

/// A front: levels cheapest first, each one costlier (cpu_ms) and more accurate than the one before.
struct Front {
    std::string exhibit;    ///< what it was measured on
    std::string method;     ///< the tracer method it is for (ours, ibl, ssrt, mcpt)
    std::string source;     ///< the command that produced it
    std::vector<FrontLevel> levels;
};

/// Parses a front file. Errors name the file, line and key and what was expected (an unknown key,
/// a value out of range, a level that is not slower and more accurate than the one before it).
Result<Front> load_front(const std::string& path);
Result<Front> parse_front(std::string_view yaml, const std::string& source_name);
/// A short name for the level: its `name`, else "scale 0.75 ss 2".
std::string level_label(const FrontLevel& l);

struct GovernorOptions {
    double budget_ms = 33.0;    ///< > 0
    int down_after = 4;         ///< frames over budget in a row before a step down
    double down_target = 0.85;  ///< a step down aims the predicted time at this x budget
    int up_after = 40;          ///< judged frames at a level before a step up
    double up_margin = 0.8;     ///< step up when the next level is predicted under this x budget
    int settle = 2;             ///< frames after a change that are not judged (psi_r re-trace)
    int retry_after = 120;      ///< frames a failed up-step bars its level (doubles per failure)
    double smoothing = 0.15;    ///< weight of the newest frame in the smoothed frame time
    int learn_after = 8;        ///< judged frames after an up-step that measure the step's ratio
};

/// The controller. Not thread-safe; one per node.
class Governor {
public:
    enum class Change { kNone, kDown, kUp };
    struct Decision {
        int level = 0;          ///< the level for the next frame
        Change change = Change::kNone;
        std::string why;        ///< for the log when changed
    };
    /// `front` must be valid (load_front checked it); starts at `start_level` (clamped).
    Governor(Front front, GovernorOptions opt, int start_level);
    /// One frame's measured time at the current level; returns the level for the next frame.
    Decision update(double frame_ms);
    int level() const { return level_; }
    int top() const { return int(front_.levels.size()) - 1; }
    const Front& front() const { return front_; }
    const GovernorOptions& options() const { return opt_; }
    /// The smoothed frame time at the current level (0 before the first judged frame).
    double smoothed_ms() const { return smoothed_ms_; }
    /// "quality 2/4 (scale 0.75 ss 1): 28.1 ms of 33.0 (last 30.2)": the level, the smoothed
    /// frame time, the budget and the last frame's time (what `holo node list` shows).
    std::string status() const;

private:
    double predict(int to) const;
    void learn_step_ratio(double upper_ms);
    void set_level(int to, Change c, double left_ms);

    Front front_;
    GovernorOptions opt_;
    int level_ = 0;
    int since_change_ = 0;      ///< frames since the last change
    int judged_ = 0;            ///< judged frames at this level
    int over_run_ = 0;          ///< judged frames over budget in a row
    double run_min_ms_ = 0;     ///< the fastest of them
    double smoothed_ms_ = 0;
    double last_ms_ = 0;
    Change last_change_ = Change::kNone;
    int64_t frame_ = 0;
    std::vector<int64_t> barred_until_;   ///< per level: no up-step into it before this frame
    std::vector<int> failures_;           ///< per level: failed up-steps into it in a row
    std::vector<double> step_ratio_;      ///< [i]: frame time of level i + 1 / level i
    int from_level_ = -1;                 ///< the level left by the last up-step
    double from_ms_ = 0;                  ///< its frame time then
};

/// `v` with its image size set to `width` x `height` (the intrinsics scaled with it): the same
/// view at another resolution.
ViewCamera resized_view(const ViewCamera& v, int width, int height);
/// The render size of a view of `size` px at `scale` (at least 8 px, at most `size`).
int render_size(int size, float scale);
/// Bilinear resampling of a rendered view (radiance and coverage) to `width` x `height`; the
/// uncovered pixels' radiance (black) is filtered with the covered ones, as the supersampling box
/// filter counts uncovered samples black, so radiance and coverage stay consistent at silhouettes.
void resample_view(const Image3& radiance, const std::vector<uint8_t>& coverage, int width, int height,
                   Image3& out_radiance, std::vector<uint8_t>& out_coverage);

}  // namespace holo::rt
