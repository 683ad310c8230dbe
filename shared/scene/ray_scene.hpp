#pragma once
// The Embree 3 scene of an exhibit: background, virtual object and each actor are child scenes,
// instanced into one top-level scene whose actor transforms set_time() updates. All rtc* calls of
// the project's synthetic side live in ray_scene.cpp (Debian ships Embree 3, whose API differs
// from Embree 4's).
//
// Thread-safety: intersect()/emitted() are const and safe from many threads at once; set_time()
// must not run concurrently with them.

#include <memory>

#include <glm/glm.hpp>

#include "shared/core/result.hpp"
#include "shared/material/ggx.hpp"
#include "shared/scene/scene.hpp"

namespace holo::scene {

enum class HitKind : uint8_t { kNone = 0, kBackground = 1, kActor = 2, kObject = 3 };

struct Hit {
    HitKind kind = HitKind::kNone;
    float t = 0.0f;                  ///< ray parameter (metres for a unit direction)
    glm::vec3 position{0.0f};        ///< world
    glm::vec3 geometric_normal{0.0f};///< world, unit, the triangle's winding side
    glm::vec3 shading_normal{0.0f};  ///< world, unit, interpolated vertex normal
    glm::vec3 local_point{0.0f};     ///< hit point in the surface's mesh frame (texture lookup)
    int index = -1;                  ///< background surface / actor / object part index
    int part = -1;                   ///< actor part index (actors only)
};

/// What a scene contains (the ground truth renders once with actors and once without).
struct SceneContents {
    bool background = true;
    bool actors = true;
    bool object = true;
};

class RayScene {
public:
    /// Builds the child scenes and the top-level scene at t = 0. Resource failure (Embree device)
    /// comes back as an error. The exhibit must outlive the RayScene (it is referenced, not copied).
    static Result<std::unique_ptr<RayScene>> build(const Exhibit& exhibit, SceneContents contents = {});
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    /// Moves the actors to their poses at time t, sets the background emission of the exhibit's
    /// lighting_steps at t, and recommits the top-level scene. build() starts at t = 0.
    void set_time(double t_s);
    double time() const { return time_s_; }

    /// Nearest hit along org + t * dir for t in (t_near, t_far); false when nothing is hit.
    bool intersect(const glm::vec3& org, const glm::vec3& dir, float t_near, float t_far, Hit& hit) const;
    /// Up to 16 rays from one origin at once (coherent camera rays: Embree's packet path).
    /// hits[i].kind is kNone where ray i hits nothing; n <= 16.
    void intersect16(int n, const glm::vec3& org, const glm::vec3* dir, float t_near, float t_far, Hit* hits) const;
    /// Emitted radiance of a non-object hit (its texture, for background surfaces times their
    /// lighting scale at time()); zero for the virtual object.
    glm::vec3 emitted(const Hit& hit) const;
    /// Material of an object hit.
    const ggx::Material& material(const Hit& hit) const;
    const Exhibit& exhibit() const { return exhibit_; }
    /// The top-level RTCScene, for raw-throughput baselines only.
    void* embree_top() const;

    struct Impl;

private:
    explicit RayScene(const Exhibit& exhibit);
    const Exhibit& exhibit_;
    double time_s_ = 0.0;
    std::unique_ptr<Impl> impl_;
};

/// Raw Embree throughput: `rays` random-direction rtcIntersect1 calls from `origin` on `threads`
/// threads; returns rays per second (a baseline for docs/perf/scene.md).
double measure_raw_embree_rays_per_s(const RayScene& scene, const glm::vec3& origin, int rays, int threads);

}  // namespace holo::scene
