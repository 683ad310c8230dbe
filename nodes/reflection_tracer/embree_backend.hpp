#pragma once
// Every Embree 3 call of the project lives in embree_backend.cpp (Debian ships Embree 3.13, whose
// API differs from Embree 4's): the object mesh BVH for psi_r, and a disc-point BVH over the
// foreground cloud used as the measured alternative to the voxel grid (docs/perf/reflection.md).

#include <memory>
#include <span>

#include "nodes/reflection_tracer/point_grid.hpp"
#include "nodes/reflection_tracer/scene_types.hpp"

namespace holo::rt {

/// Threads of the process's one Embree device; effective only before the first BVH is built
/// (the benchmark compares 1 and 2).
void set_embree_threads(int threads);

/// The virtual object's BVH. Thread-safety: hit_points may run while no rebuild is in progress.
class MeshBvh {
public:
    MeshBvh();
    ~MeshBvh();
    MeshBvh(const MeshBvh&) = delete;
    MeshBvh& operator=(const MeshBvh&) = delete;

    void build(const Mesh& mesh);
    bool empty() const;
    /// Primary rays of one view: fills psi_r with interpolated normals.
    void hit_points(const ViewCamera& cam, HitBuffer& out, int threads) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

enum class BuildQuality { kLow, kMedium, kHigh };

/// Embree BVH over ray-facing discs (RTC_GEOMETRY_TYPE_DISC_POINT).
class DiscBvh {
public:
    DiscBvh();
    ~DiscBvh();
    DiscBvh(const DiscBvh&) = delete;
    DiscBvh& operator=(const DiscBvh&) = delete;

    void build(std::span<const Disc> discs, BuildQuality quality);
    GridHit intersect(const glm::vec3& o, const glm::vec3& d, float t_min, float t_max) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace holo::rt
