#pragma once
// Uniform voxel grid over the foreground point cloud omega_i and a one-bounce voxel walk
// (Amanatides & Woo 1987), the structure of paper Section 3.3. A point is a ray-facing disc of its
// own radius (the pixel footprint it came from); it is filed in every voxel its bounding box
// touches, so a walk that visits voxels in ray order can stop at the first voxel that holds a hit
// inside itself. Building is two counting passes, O(points), which is why it is rebuilt every
// frame instead of a BVH (docs/perf/reflection.md has the measurement). The walk is two-level: a
// DDA over macro cells skips empty space (an empty macro cell at Chebyshev distance k from the
// nearest occupied one is left with the whole empty cube of radius k - 1 around it), a DDA over the
// fine cells of each occupied one finds the discs, four per SSE2 test.

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace holo::rt {

struct Disc {
    glm::vec3 p;
    float radius;
};

struct GridHit {
    float t = 0.0f;
    uint32_t index = UINT32_MAX;  ///< into the points the grid was built from; UINT32_MAX = miss
    explicit operator bool() const { return index != UINT32_MAX; }
};

/// Which ray directions can reach the grid's discs at all from origins inside a ball: a cube map of
/// flags, conservative (a clear flag is a proof of a miss), built per view from the ball around
/// its psi_r hit points. A disc seen from the ball's centre C at distance D within a ball of
/// radius rho can only be hit along directions within asin((R + rho) / D) of its direction; a map
/// cell is flagged when that cone, widened by the cell's own angular radius, reaches its centre.
struct DirectionMask {
    static constexpr int kRes = 16;  ///< cells per cube face edge
    bool all = true;                ///< no culling (empty mask, or the ball touches the cloud)
    std::array<uint8_t, 6 * kRes * kRes> flag{};
    /// Cube-map cell of a direction (any length but 0).
    static int cell_of(const glm::vec3& d);
    bool may_hit(const glm::vec3& d) const { return all || flag[size_t(cell_of(d))] != 0; }
};

class PointGrid {
public:
    /// target_per_cell sets the voxel size from the bounds' volume; cell_size_m > 0 overrides it.
    void build(std::span<const Disc> points, float target_per_cell = 8.0f, float cell_size_m = 0.0f);

    /// First disc along o + t d (d unit) with t in (t_min, t_max).
    GridHit intersect(const glm::vec3& o, const glm::vec3& d, float t_min, float t_max) const {
        return intersect(o, d, 1.0f / d, t_min, t_max);
    }
    /// The same with inv_d = 1 / d computed by the caller (a ray cast from two origins).
    GridHit intersect(const glm::vec3& o, const glm::vec3& d, const glm::vec3& inv_d, float t_min,
                      float t_max) const;
    /// Whether o + t d, t in [t_min, t_max], meets the grid's bounds (intersect's own first test,
    /// inline: most of the tracer's rays end here, and a call to intersect costs more than it).
    bool reaches(const glm::vec3& o, const glm::vec3& inv_d, float t_min, float t_max) const {
        return !points_.empty() && clip(o, inv_d, t_min, t_max);
    }

    /// Whether intersect tests a cell's discs eight at a time on AVX2 where the CPU has it (true,
    /// the default) or four at a time on SSE2 (the same hits; for tests and bench_tracer).
    static void allow_avx2(bool on);

    /// Whether the ray can reach the grid's bounds at all (cheap pre-test for skipping the cloud).
    bool ray_hits_bounds(const glm::vec3& o, const glm::vec3& d, float t_min, float t_max) const;

    /// The direction mask of rays starting inside the ball (centre, radius).
    DirectionMask direction_mask(const glm::vec3& centre, float radius) const;
    /// The same, kept until the next build() and returned again for the same ball (the tracer's
    /// fallback rays of all four views share the object centre's). Not for concurrent callers.
    const DirectionMask& direction_mask_kept(const glm::vec3& centre, float radius) const;

    bool empty() const { return points_.empty(); }
    glm::ivec3 dims() const { return dims_; }
    float cell_size() const { return cell_; }
    glm::vec3 lo() const { return lo_; }
    glm::vec3 hi() const { return hi_; }
    size_t references() const { return refs_.size(); }

private:
    void build_distance();
    bool clip(const glm::vec3& o, const glm::vec3& inv_d, float& t0, float& t1) const {
        glm::vec3 ta = (lo_ - o) * inv_d, tb = (hi_ - o) * inv_d;
        glm::vec3 tn = glm::min(ta, tb), tf = glm::max(ta, tb);
        t0 = std::max({t0, tn.x, tn.y, tn.z});
        t1 = std::min({t1, tf.x, tf.y, tf.z});
        return t0 <= t1;
    }

    std::vector<Disc> points_;
    glm::vec3 lo_{0.0f}, hi_{0.0f};
    float cell_ = 1.0f;
    float max_radius_ = 0.0f;
    glm::ivec3 dims_{0};
    std::vector<uint32_t> start_;  ///< per cell, prefix sum into refs_ (size cells + 1)
    std::vector<uint32_t> refs_;   ///< point index of each reference; UINT32_MAX = padding
    // The discs again in reference order, four to a block in structure-of-arrays form: each cell's
    // run of references is padded to a multiple of four (padding lanes never hit), so the walk
    // tests a cell's discs four at a time from one contiguous run instead of chasing refs_ into
    // points_ one by one (rays that hit test ~100 discs each; docs/perf/reflection.md section 5).
    struct alignas(16) DiscBlock {
        float x[4], y[4], z[4], r2[4];  ///< centre and squared radius; r2 < 0 = padding
    };
    std::vector<DiscBlock> blocks_;
    // Empty-space skipping: macro cells of kMacro^3 cells, each with a bit per fine cell that holds
    // a disc (bit x + 4 y + 16 z of the cell's position inside the macro cell); 0 = empty macro cell.
    // Most of the room around the pyramid is empty, and most reflected rays cross it; inside an
    // occupied macro cell the bit spares the empty fine cells the two loads of start_.
    static constexpr int kMacro = 4;
    static_assert(kMacro * kMacro * kMacro <= 64, "one bit per fine cell of a macro cell");
    glm::ivec3 mdims_{0};
    std::vector<uint64_t> macro_;
    // Per macro cell, the Chebyshev distance (in macro cells, capped at 255) to the nearest occupied
    // one: 0 = occupied; k >= 1 = the cube of macro cells within k - 1 of this one is empty, so
    // the walk leaves that whole cube in one slab test instead of one DDA step per macro cell
    // (rays that miss the cloud took ~10 macro steps each, the bulk of the walk).
    std::vector<uint8_t> distance_;
    struct KeptMask {
        bool valid = false;
        glm::vec3 centre{0.0f};
        float radius = 0.0f;
        DirectionMask mask;
    };
    mutable KeptMask kept_mask_;
};

/// Ray versus ray-facing disc: t of the closest approach, if within the radius.
inline bool hit_disc(const Disc& s, const glm::vec3& o, const glm::vec3& d, float& t) {
    glm::vec3 op = s.p - o;
    t = glm::dot(op, d);
    glm::vec3 q = op - t * d;
    return glm::dot(q, q) <= s.radius * s.radius;
}

}  // namespace holo::rt
