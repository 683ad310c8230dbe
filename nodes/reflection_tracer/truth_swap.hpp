#pragma once
// Ground truth swapped into stages of ours (holo eval's error budget, shared/eval/budget.hpp):
// the tracer renders ours as usual, then replaces the terms of the named stages in psi_f by the
// path tracer's (shared/pathtracer) for the same psi_r samples, in the exhibit's full scene at the
// frame's time. Off unless the node's `truth` parameter names a stage; never used by an exhibit.
//
// With psi_f = D + S per psi_r sample (D = psi_d w (F0 A + B), S = psi_s (1 - w) (F0 A + B)) and the
// sample's true paths split by where they end (A: on an actor, R: on the room; W: the actors' share
// of the paths' throughput):
//   radiance  D = A and w = W: the true reflected radiance of the foreground at the hit point
//             (replaces everything upstream: mask, depth, cloud, pyramid lookup and weight);
//   static    S = (1 - w) R / (1 - W): the true reflected radiance of the room over the part of
//             the lobe the foreground leaves free, instead of rho_theta x split sum;
//   psi_r     the paths jitter over each sample's cell (the pixel integral the ground truth
//             forms) instead of leaving through its centre; terms of ours are scaled by the share
//             of jittered primary rays that meet the object.
// All three: psi_f = A + R, the ground truth's own estimator with other random numbers.
//
// Thread-safety: one TruthSwap per node; apply() runs the rows on opt.threads threads.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nodes/reflection_tracer/scene_types.hpp"
#include "nodes/reflection_tracer/tracer.hpp"
#include "shared/core/result.hpp"

namespace holo::scene {
class Exhibit;
class RayScene;
}  // namespace holo::scene

namespace holo::rt {

struct TruthStages {
    bool radiance = false;  ///< "radiance": true foreground radiance and weight at each hit point
    bool statics = false;   ///< "static": true static background instead of the prefiltered IBL
    bool psi_r = false;     ///< "psi_r": exact pixel integral of psi_r instead of its samples
    bool any() const { return radiance || statics || psi_r; }
};

/// Parses a comma-separated list of tracer stages (radiance, static, psi_r; "" = none). The
/// front-end stages (mask, depth, cloud) are accepted and left to their nodes. An unknown name is
/// an error naming it and the allowed ones.
Result<TruthStages> parse_truth_stages(const std::string& list);

struct TruthOptions {
    std::string exhibit;            ///< the exhibit file the tracer renders
    int view_size = 0;              ///< as SetupOptions::view_size
    TruthStages stages;
    int spp = 64;                   ///< paths per view pixel (split over its psi_r samples)
    int bounces = 5;                ///< as `holo scene gt --bounces`
    uint64_t seed = 3;              ///< independent of the ground truth (seed 1) and the noise floor (2)
    int start_frame = 0;            ///< exhibit frame of the first non-background seq
    int background_frames = 0;      ///< seqs before it are gamma_s frames (no truth)
    std::vector<int> frames;        ///< exhibit frames that get the truth (empty = all)
    int threads = 2;
};

class TruthSwap {
public:
    static Result<std::unique_ptr<TruthSwap>> create(const TruthOptions& opt);
    ~TruthSwap();

    /// True when the capture `seq` is one the options give the truth to; sets the scene's time.
    bool begin_frame(uint64_t seq);
    /// Replaces the stages' terms in out.psi_f of one view (psi_r = `hits` of camera `cam`, n x n
    /// samples per view pixel, out filled by ours' passes). `tick` is called between row blocks
    /// from the calling thread (the node's heartbeat: a frame of truth takes seconds).
    void apply(int view, uint64_t seq, const ViewCamera& cam, const HitBuffer& hits, const StaticScene& scene,
               int n, ViewBuffers& out, const std::function<void()>& tick) const;

private:
    TruthSwap() = default;
    TruthOptions opt_;
    std::unique_ptr<scene::Exhibit> exhibit_;
    std::unique_ptr<scene::RayScene> scene_;
};

}  // namespace holo::rt
