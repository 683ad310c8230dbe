#pragma once
// Which camera sees which actor: the fraction of a camera's pixels whose nearest surface is each
// actor part, from one ray per pixel centre against the scene the cameras see (background and
// actors). `holo scene actors` prints it over the timeline (the actor table of docs/exhibits.md)
// and tests check that each exhibit's dynamic foreground stays in its facing camera's view.
// Thread-safety: reentrant; the RayScene must not change (set_time) meanwhile.

#include <vector>

#include "msgs/camera.hpp"
#include "shared/scene/ray_scene.hpp"

namespace holo::synth {

/// pixels[a][p]: pixels of `info` whose primary hit is part p of actor a; total = width x height.
struct ActorCoverage {
    std::vector<std::vector<long>> pixels;
    long total = 0;
    long actor_pixels(size_t actor) const;
};

/// One ray per pixel centre of `info` (render at a reduced size for speed: scale the intrinsics
/// with scaled_camera). threads 0 = all cores.
ActorCoverage actor_coverage(const scene::RayScene& scene, const msgs::CameraInfo& info, int threads = 0);

/// The same camera at `factor` times its resolution (same field of view).
msgs::CameraInfo scaled_camera(const msgs::CameraInfo& info, double factor);

}  // namespace holo::synth
