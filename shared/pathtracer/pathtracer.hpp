#pragma once
// The ground-truth Monte Carlo path tracer (paper Section 4.1.2): renders a pyramid view of the
// virtual object with the full scene geometry. The object is the GGX conductor of
// shared/material/ggx.hpp, sampled by visible normals (ggx::sample), so each bounce multiplies the
// path throughput by F * G2 / G1 and there is no light sampling to get wrong: every other surface
// is an emitter (the exhibit's light model), so a path ends at the first non-object hit and adds
// throughput * emitted radiance. max_bounces object reflections (paper: 5) give self-reflection.
//
// Determinism: sample s of pixel (u, v) draws its random numbers from a generator seeded by
// hash(seed, u, v, s), so an image depends only on (scene, view, seed, spp), not on thread count,
// pass size or scheduling. The same seed with and without actors uses the same random numbers,
// so the two images differ only where a path meets an actor (the Table 1 region is not noise).
//
// Thread-safety: render_view is reentrant; the RayScene must not change while it runs.

#include <cstdint>
#include <functional>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "msgs/camera.hpp"
#include "shared/scene/ray_scene.hpp"

namespace holo::pathtracer {

struct Options {
    int spp = 256;                 ///< samples per pixel
    int max_bounces = 5;           ///< reflections on the object; longer paths contribute nothing
    uint64_t seed = 1;
    int threads = 0;               ///< 0 = all cores
    int pass_spp = 16;             ///< progressive pass size (callback after each pass)
    glm::vec3 environment{0.0f};   ///< radiance of rays that leave the scene (rooms are closed: 0)
    bool progress_bar = false;     ///< draw a progress bar on stderr
    const char* label = "";        ///< shown in the progress bar
};

struct ViewImage {
    cv::Mat radiance;   ///< CV_32FC3 linear radiance, RGB; 0 where the object does not cover the pixel centre
    cv::Mat coverage;   ///< CV_8UC1, 255 where the object covers the pixel centre
    uint64_t rays = 0;  ///< rays traced (for rays/s)
    double seconds = 0.0;
};

/// Called after each progressive pass with the image so far (radiance averaged over spp_done).
using PassCallback = std::function<void(const ViewImage& partial, int spp_done)>;

/// Renders one view (a pinhole CameraInfo, e.g. Exhibit::view_info(k)).
ViewImage render_view(const scene::RayScene& scene, const msgs::CameraInfo& view, const Options& options,
                      const PassCallback& on_pass = {});

/// Where a path ended: the kind of the first non-object surface it met (kNone when it left the
/// scene, missed the object or ran out of bounces) and its throughput there.
struct PathEnd {
    scene::HitKind kind = scene::HitKind::kNone;
    glm::vec3 throughput{0.0f};
};

/// Paths of one image sample split by where they end: on an actor (the dynamic foreground) or on
/// the room (the static background). Sums, so several calls accumulate; radiance / samples is the
/// sample's estimate as render_view forms it (paths that miss the object add nothing).
struct SplitRadiance {
    glm::dvec3 actors{0.0}, room{0.0};         ///< radiance of the paths that end there
    double actor_weight = 0.0, room_weight = 0.0;  ///< their throughput (mean of R, G, B)
    int samples = 0;                           ///< paths traced
    int on_object = 0;                         ///< of those, whose primary ray met the object
};

/// The primary ray's direction for the jitter (jx, jy) in [0, 1)^2 drawn for each path.
using JitterRay = std::function<glm::vec3(float jx, float jy)>;

/// Adds `spp` paths from `eye` along ray(jx, jy) to `acc`, traced exactly as render_view traces a
/// pixel's samples (the primary ray passes through everything but the object, GGX sampling,
/// opt.max_bounces). Path s draws its random numbers from hash(key, s): calls with different keys
/// are independent of each other and of render_view (whose keys hash the pixel and opt.seed).
/// Reentrant; adds the rays traced to *rays when given.
void trace_split(const scene::RayScene& scene, const glm::vec3& eye, const JitterRay& ray, int spp, uint64_t key,
                 const Options& options, SplitRadiance& acc, uint64_t* rays = nullptr);

/// The dynamic foreground reflection region (paper Table 1): covered pixels whose RGB differs by a
/// Euclidean distance >= threshold between the render with actors and the one without, measured
/// on display values (linear radiance clamped to [0, 1] and sRGB-encoded, as the paper's images
/// are; shared/eval's dynamic_region uses the same definition). CV_8UC1 0/255.
cv::Mat foreground_region(const ViewImage& with_actors, const ViewImage& without_actors, float threshold = 0.2f);

}  // namespace holo::pathtracer
