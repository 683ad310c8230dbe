#include "nodes/reflection_tracer/point_grid.hpp"

#include <algorithm>
#include <cmath>

namespace holo::rt {

void PointGrid::build(std::span<const Disc> points, float target_per_cell, float cell_size_m) {
    points_.assign(points.begin(), points.end());
    refs_.clear();
    start_.clear();
    dims_ = glm::ivec3(0);
    if (points_.empty()) return;
    lo_ = glm::vec3(1e30f);
    hi_ = glm::vec3(-1e30f);
    for (const Disc& s : points_) {
        lo_ = glm::min(lo_, s.p - glm::vec3(s.radius));
        hi_ = glm::max(hi_, s.p + glm::vec3(s.radius));
    }
    glm::vec3 ext = glm::max(hi_ - lo_, glm::vec3(1e-4f));
    if (cell_size_m > 0.0f) {
        cell_ = cell_size_m;
    } else {
        // Points lie on surfaces, so the occupied cells grow with area, not volume: size cells
        // from the surface-like count (cells^(2/3)) rather than from the box volume.
        float area = 2.0f * (ext.x * ext.y + ext.y * ext.z + ext.x * ext.z);
        cell_ = std::sqrt(area * std::max(target_per_cell, 0.1f) / float(points_.size()));
    }
    // Cap the grid at ~4M cells so a pathological cloud cannot allocate without bound.
    for (;;) {
        dims_ = glm::max(glm::ivec3(glm::ceil(ext / cell_)), glm::ivec3(1));
        if (double(dims_.x) * dims_.y * dims_.z <= 4.0e6) break;
        cell_ *= 1.25f;
    }
    hi_ = lo_ + glm::vec3(dims_) * cell_;
    const size_t cells = size_t(dims_.x) * size_t(dims_.y) * size_t(dims_.z);
    start_.assign(cells + 1, 0);
    auto range = [&](const Disc& s, glm::ivec3& a, glm::ivec3& b) {
        a = glm::clamp(glm::ivec3(glm::floor((s.p - glm::vec3(s.radius) - lo_) / cell_)),
                       glm::ivec3(0), dims_ - 1);
        b = glm::clamp(glm::ivec3(glm::floor((s.p + glm::vec3(s.radius) - lo_) / cell_)),
                       glm::ivec3(0), dims_ - 1);
    };
    auto cell_index = [&](int x, int y, int z) {
        return (size_t(z) * size_t(dims_.y) + size_t(y)) * size_t(dims_.x) + size_t(x);
    };
    glm::ivec3 a, b;
    for (const Disc& s : points_) {
        range(s, a, b);
        for (int z = a.z; z <= b.z; ++z)
            for (int y = a.y; y <= b.y; ++y)
                for (int x = a.x; x <= b.x; ++x) ++start_[cell_index(x, y, z) + 1];
    }
    for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    refs_.resize(start_[cells]);
    mdims_ = (dims_ + kMacro - 1) / kMacro;
    macro_.assign(size_t(mdims_.x) * size_t(mdims_.y) * size_t(mdims_.z), 0);
    for (int z = 0; z < dims_.z; ++z)
        for (int y = 0; y < dims_.y; ++y)
            for (int x = 0; x < dims_.x; ++x) {
                size_t c = cell_index(x, y, z);
                if (start_[c + 1] > start_[c])
                    macro_[(size_t(z / kMacro) * size_t(mdims_.y) + size_t(y / kMacro)) * size_t(mdims_.x) +
                           size_t(x / kMacro)] = 1;
            }
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t i = 0; i < points_.size(); ++i) {
        range(points_[i], a, b);
        for (int z = a.z; z <= b.z; ++z)
            for (int y = a.y; y <= b.y; ++y)
                for (int x = a.x; x <= b.x; ++x) refs_[fill[cell_index(x, y, z)]++] = i;
    }
}

bool PointGrid::clip(const glm::vec3& o, const glm::vec3& inv_d, float& t0, float& t1) const {
    glm::vec3 ta = (lo_ - o) * inv_d, tb = (hi_ - o) * inv_d;
    glm::vec3 tn = glm::min(ta, tb), tf = glm::max(ta, tb);
    t0 = std::max({t0, tn.x, tn.y, tn.z});
    t1 = std::min({t1, tf.x, tf.y, tf.z});
    return t0 <= t1;
}

bool PointGrid::ray_hits_bounds(const glm::vec3& o, const glm::vec3& d, float t_min,
                                float t_max) const {
    if (points_.empty()) return false;
    glm::vec3 inv = 1.0f / d;
    return clip(o, inv, t_min, t_max);
}

namespace {

// Amanatides-Woo over cells of size `cell` whose index range is [lo_idx, hi_idx] (inclusive),
// from parameter t0 to t1. visit(cell, t_exit) returns true to stop.
template <typename Visit>
void dda(const glm::vec3& o, const glm::vec3& d, const glm::vec3& inv, const glm::vec3& origin, float cell,
         glm::ivec3 lo_idx, glm::ivec3 hi_idx, float t0, float t1, Visit&& visit) {
    glm::vec3 p = (o + d * t0 - origin) / cell;
    glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor(p)), lo_idx, hi_idx);
    glm::ivec3 step;
    glm::vec3 t_next, t_delta;
    for (int a = 0; a < 3; ++a) {
        if (d[a] > 0.0f) {
            step[a] = 1;
            t_next[a] = ((float(c[a]) + 1.0f) * cell + origin[a] - o[a]) * inv[a];
            t_delta[a] = cell * inv[a];
        } else if (d[a] < 0.0f) {
            step[a] = -1;
            t_next[a] = (float(c[a]) * cell + origin[a] - o[a]) * inv[a];
            t_delta[a] = -cell * inv[a];
        } else {
            step[a] = 0;
            t_next[a] = 1e30f;
            t_delta[a] = 1e30f;
        }
    }
    for (;;) {
        float t_exit = std::min({t_next.x, t_next.y, t_next.z});
        if (visit(c, std::min(t_exit, t1))) return;
        if (t_exit >= t1) return;
        int a = (t_next.x <= t_next.y && t_next.x <= t_next.z) ? 0 : (t_next.y <= t_next.z ? 1 : 2);
        c[a] += step[a];
        if (c[a] < lo_idx[a] || c[a] > hi_idx[a]) return;
        t_next[a] += t_delta[a];
    }
}

}  // namespace

GridHit PointGrid::intersect(const glm::vec3& o, const glm::vec3& d, float t_min,
                             float t_max) const {
    GridHit best;
    if (points_.empty()) return best;
    const glm::vec3 inv = 1.0f / d;
    float t0 = t_min, t1 = t_max;
    if (!clip(o, inv, t0, t1)) return best;
    float best_t = t_max;
    const float macro_size = cell_ * float(kMacro);
    float t_macro_in = t0;
    dda(o, d, inv, lo_, macro_size, glm::ivec3(0), mdims_ - 1, t0, t1, [&](glm::ivec3 m, float t_macro_out) {
        float t_in = t_macro_in;
        t_macro_in = t_macro_out;
        if (!macro_[(size_t(m.z) * size_t(mdims_.y) + size_t(m.y)) * size_t(mdims_.x) + size_t(m.x)]) return false;
        glm::ivec3 a = m * kMacro, b = glm::min(a + kMacro - 1, dims_ - 1);
        bool done = false;
        dda(o, d, inv, lo_, cell_, a, b, t_in, t_macro_out, [&](glm::ivec3 c, float t_exit) {
            size_t ci = (size_t(c.z) * size_t(dims_.y) + size_t(c.y)) * size_t(dims_.x) + size_t(c.x);
            for (uint32_t r = start_[ci]; r < start_[ci + 1]; ++r) {
                uint32_t i = refs_[r];
                float t;
                if (hit_disc(points_[i], o, d, t) && t > t_min && t < best_t) {
                    best_t = t;
                    best.index = i;
                    best.t = t;
                }
            }
            // A disc is filed in every voxel it touches, so a hit nearer than this voxel's exit
            // cannot be beaten by anything further along.
            done = best && best_t <= t_exit;
            return done;
        });
        return done;
    });
    return best;
}

}  // namespace holo::rt
