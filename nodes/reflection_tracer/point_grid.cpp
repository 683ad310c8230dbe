#include "nodes/reflection_tracer/point_grid.hpp"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace holo::rt {

void PointGrid::build(std::span<const Disc> points, float target_per_cell, float cell_size_m) {
    kept_mask_.valid = false;
    points_.assign(points.begin(), points.end());
    refs_.clear();
    blocks_.clear();
    start_.clear();
    dims_ = glm::ivec3(0);
    if (points_.empty()) return;
    max_radius_ = 0.0f;
    lo_ = glm::vec3(1e30f);
    hi_ = glm::vec3(-1e30f);
    for (const Disc& s : points_) {
        lo_ = glm::min(lo_, s.p - glm::vec3(s.radius));
        hi_ = glm::max(hi_, s.p + glm::vec3(s.radius));
        max_radius_ = std::max(max_radius_, s.radius);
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
    // Prefix sum over the counts rounded up to whole blocks of four.
    for (size_t c = 0; c < cells; ++c) start_[c + 1] = start_[c] + ((start_[c + 1] + 3u) & ~3u);
    refs_.assign(start_[cells], UINT32_MAX);
    blocks_.assign(start_[cells] / 4, DiscBlock{{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {-1, -1, -1, -1}});
    mdims_ = (dims_ + kMacro - 1) / kMacro;
    macro_.assign(size_t(mdims_.x) * size_t(mdims_.y) * size_t(mdims_.z), 0);
    for (int z = 0; z < dims_.z; ++z)
        for (int y = 0; y < dims_.y; ++y)
            for (int x = 0; x < dims_.x; ++x) {
                size_t c = cell_index(x, y, z);
                if (start_[c + 1] > start_[c])
                    macro_[(size_t(z / kMacro) * size_t(mdims_.y) + size_t(y / kMacro)) * size_t(mdims_.x) +
                           size_t(x / kMacro)] |= uint64_t(1) << ((x % kMacro) + kMacro * (y % kMacro) +
                                                                  kMacro * kMacro * (z % kMacro));
            }
    build_distance();
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t i = 0; i < points_.size(); ++i) {
        range(points_[i], a, b);
        for (int z = a.z; z <= b.z; ++z)
            for (int y = a.y; y <= b.y; ++y)
                for (int x = a.x; x <= b.x; ++x) {
                    uint32_t r = fill[cell_index(x, y, z)]++;
                    refs_[r] = i;
                    DiscBlock& k = blocks_[r / 4];
                    const Disc& s = points_[i];
                    k.x[r % 4] = s.p.x;
                    k.y[r % 4] = s.p.y;
                    k.z[r % 4] = s.p.z;
                    k.r2[r % 4] = s.radius * s.radius;
                }
    }
}

void PointGrid::build_distance() {
    // Two-pass chamfer transform with unit weights over the 26-neighbourhood: exact for the
    // Chebyshev distance. Outside the grid counts as empty.
    const int nx = mdims_.x, ny = mdims_.y, nz = mdims_.z;
    distance_.assign(macro_.size(), 255);
    auto at = [&](int x, int y, int z) -> uint8_t& {
        return distance_[(size_t(z) * size_t(ny) + size_t(y)) * size_t(nx) + size_t(x)];
    };
    for (size_t i = 0; i < macro_.size(); ++i)
        if (macro_[i]) distance_[i] = 0;
    auto relax = [&](int x, int y, int z, int sgn) {
        uint8_t& v = at(x, y, z);
        int best = v;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    // Only the neighbours already swept in this pass's order.
                    int order = (dz * 3 + dy) * 3 + dx;
                    if (order * sgn >= 0) continue;
                    int qx = x + dx, qy = y + dy, qz = z + dz;
                    if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
                    best = std::min(best, int(at(qx, qy, qz)) + 1);
                }
        v = uint8_t(std::min(best, 255));
    };
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) relax(x, y, z, +1);
    for (int z = nz - 1; z >= 0; --z)
        for (int y = ny - 1; y >= 0; --y)
            for (int x = nx - 1; x >= 0; --x) relax(x, y, z, -1);
}

namespace {

// Cube-map face f (0..5 = +x -x +y -y +z -z) at face coordinates (u, v) in [-1, 1]: a direction.
glm::vec3 face_dir(int f, float u, float v) {
    switch (f) {
        case 0: return {1.0f, u, v};
        case 1: return {-1.0f, u, v};
        case 2: return {u, 1.0f, v};
        case 3: return {u, -1.0f, v};
        case 4: return {u, v, 1.0f};
        default: return {u, v, -1.0f};
    }
}

// Per map cell: the unit direction of its centre and its angular radius (the largest angle from
// the centre to a corner; the cell is a convex spherical quadrilateral, so a corner is farthest).
// Two levels: the map's cells (n = kRes per face edge) and groups of kGroup x kGroup of them.
struct CellLevel {
    std::vector<glm::vec3> centre;
    std::vector<float> radius, cos_r, sin_r;
    explicit CellLevel(int n) {
        for (int f = 0; f < 6; ++f)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    auto coord = [&](float k) { return -1.0f + 2.0f * k / float(n); };
                    glm::vec3 c = glm::normalize(face_dir(f, coord(float(i) + 0.5f), coord(float(j) + 0.5f)));
                    float r = 0.0f;
                    for (int cj = 0; cj <= 1; ++cj)
                        for (int ci = 0; ci <= 1; ++ci) {
                            glm::vec3 k = glm::normalize(face_dir(f, coord(float(i + ci)), coord(float(j + cj))));
                            r = std::max(r, std::acos(std::clamp(glm::dot(k, c), -1.0f, 1.0f)));
                        }
                    centre.push_back(c);
                    radius.push_back(r);
                    cos_r.push_back(std::cos(r));
                    sin_r.push_back(std::sin(r));
                }
    }
};

constexpr int kGroup = 4;
static_assert(DirectionMask::kRes % kGroup == 0, "map cells come in whole groups");

struct MapCells {
    CellLevel fine{DirectionMask::kRes};
    CellLevel group{DirectionMask::kRes / kGroup};
};

const MapCells& map_cells() {
    static const MapCells cells;
    return cells;
}

}  // namespace

int DirectionMask::cell_of(const glm::vec3& d) {
    const float ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    int f;
    float u, v, m;
    if (ax >= ay && ax >= az) {
        f = d.x >= 0.0f ? 0 : 1; u = d.y; v = d.z; m = ax;
    } else if (ay >= az) {
        f = d.y >= 0.0f ? 2 : 3; u = d.x; v = d.z; m = ay;
    } else {
        f = d.z >= 0.0f ? 4 : 5; u = d.x; v = d.y; m = az;
    }
    const float s = 0.5f * float(kRes) / m;
    int i = std::clamp(int((u + m) * s), 0, kRes - 1);
    int j = std::clamp(int((v + m) * s), 0, kRes - 1);
    return (f * kRes + j) * kRes + i;
}

DirectionMask PointGrid::direction_mask(const glm::vec3& centre, float radius) const {
    DirectionMask mask;
    if (points_.empty() || !(radius >= 0.0f) || !std::isfinite(radius)) return mask;
    // A disc filed in a cell lies in the cell's box grown by 2 max_radius_ per side (its own box
    // overlaps the cell), so a ball around that grown box bounds every disc of the cell.
    const float grow = 2.0f * max_radius_;
    // Angles get a margin for rounding in cell_of and in the cones below.
    constexpr float kMargin = 2e-3f;
    const MapCells& mc = map_cells();
    struct Cone {
        glm::vec3 axis;
        float alpha, cos_a, sin_a;
    };
    // Cone of a box [a, b]; false when the ball reaches into it (then every direction can hit).
    auto cone_of = [&](const glm::vec3& a, const glm::vec3& b, Cone& c) {
        glm::vec3 q = 0.5f * (a + b);
        float rho = 0.5f * glm::length(b - a);
        glm::vec3 v = q - centre;
        float dist = glm::length(v);
        if (dist <= (radius + rho) * 1.001f + 1e-6f) return false;
        c.axis = v / dist;
        c.alpha = std::asin((radius + rho) / dist) + kMargin;
        c.cos_a = std::cos(c.alpha);
        c.sin_a = std::sin(c.alpha);
        return true;
    };
    auto reaches = [&](const Cone& c, const CellLevel& l, size_t k) {
        // angle(axis, centre) <= alpha + r, with cos(alpha + r) by the addition formula.
        return c.alpha + l.radius[k] >= 3.14159f ||
               glm::dot(c.axis, l.centre[k]) >= c.cos_a * l.cos_r[k] - c.sin_a * l.sin_r[k];
    };
    struct Macro {
        Cone cone;
        std::vector<Cone> fine;
    };
    std::vector<Macro> macros;
    for (int z = 0; z < mdims_.z; ++z)
        for (int y = 0; y < mdims_.y; ++y)
            for (int x = 0; x < mdims_.x; ++x) {
                const uint64_t occ = macro_[(size_t(z) * size_t(mdims_.y) + size_t(y)) * size_t(mdims_.x) + size_t(x)];
                if (!occ) continue;
                glm::ivec3 m(x, y, z);
                glm::ivec3 a = m * kMacro, b = glm::min(a + kMacro, dims_);
                Macro mac;
                if (!cone_of(lo_ + glm::vec3(a) * cell_ - grow, lo_ + glm::vec3(b) * cell_ + grow, mac.cone)) {
                    mac.cone.alpha = 4.0f;  // the ball is near: test the fine cells one by one
                }
                for (int bit = 0; bit < kMacro * kMacro * kMacro; ++bit) {
                    if (!((occ >> bit) & 1u)) continue;
                    glm::ivec3 c = a + glm::ivec3(bit % kMacro, (bit / kMacro) % kMacro, bit / (kMacro * kMacro));
                    Cone fc;
                    if (!cone_of(lo_ + glm::vec3(c) * cell_ - grow, lo_ + glm::vec3(c + 1) * cell_ + grow, fc))
                        return mask;  // the ball touches an occupied cell: no culling
                    mac.fine.push_back(fc);
                }
                macros.push_back(std::move(mac));
            }
    // A group of map cells first: a macro cone that reaches no direction of the group reaches
    // none of its cells (the group holds them), so each cell tests only the group's candidates.
    constexpr int n = DirectionMask::kRes, ng = n / kGroup;
    std::vector<const Macro*> candidates;
    for (int f = 0; f < 6; ++f)
        for (int gj = 0; gj < ng; ++gj)
            for (int gi = 0; gi < ng; ++gi) {
                const size_t g = (size_t(f) * ng + size_t(gj)) * ng + size_t(gi);
                candidates.clear();
                for (const Macro& mac : macros)
                    if (reaches(mac.cone, mc.group, g)) candidates.push_back(&mac);
                for (int j = gj * kGroup; j < (gj + 1) * kGroup; ++j)
                    for (int i = gi * kGroup; i < (gi + 1) * kGroup; ++i) {
                        const size_t k = (size_t(f) * n + size_t(j)) * n + size_t(i);
                        bool hit = false;
                        for (const Macro* mac : candidates) {
                            if (!reaches(mac->cone, mc.fine, k)) continue;
                            for (const Cone& fc : mac->fine)
                                if (reaches(fc, mc.fine, k)) {
                                    hit = true;
                                    break;
                                }
                            if (hit) break;
                        }
                        mask.flag[k] = hit ? 1 : 0;
                    }
            }
    mask.all = false;
    return mask;
}

const DirectionMask& PointGrid::direction_mask_kept(const glm::vec3& centre, float radius) const {
    if (!kept_mask_.valid || kept_mask_.centre != centre || kept_mask_.radius != radius) {
        kept_mask_.mask = direction_mask(centre, radius);
        kept_mask_.centre = centre;
        kept_mask_.radius = radius;
        kept_mask_.valid = true;
    }
    return kept_mask_.mask;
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
// Amanatides-Woo set-up for a ray in cell c of a grid of `cell`-sized cells starting at `origin`:
// the step per axis, the ray parameter of the next cell boundary and the parameter per cell.
inline void dda_axes(const glm::vec3& o, const glm::vec3& d, const glm::vec3& inv, const glm::vec3& origin,
                     float cell, const glm::ivec3& c, glm::ivec3& step, glm::vec3& t_next, glm::vec3& t_delta) {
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
}

template <typename Visit>
void dda(const glm::vec3& o, const glm::vec3& d, const glm::vec3& inv, const glm::vec3& origin, float cell,
         glm::ivec3 lo_idx, glm::ivec3 hi_idx, float t0, float t1, Visit&& visit) {
    glm::vec3 p = (o + d * t0 - origin) / cell;
    glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor(p)), lo_idx, hi_idx);
    glm::ivec3 step;
    glm::vec3 t_next, t_delta;
    dda_axes(o, d, inv, origin, cell, c, step, t_next, t_delta);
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

namespace {

#if defined(__x86_64__) && defined(__GNUC__)
// test_cell's disc tests two blocks (eight discs) at a time, on AVX2: block k's lanes in the low
// half, k + 1's in the high half, every lane's operations those of the SSE2 loop in the same
// order (no FMA: each rounds as there), and the lanes' hits taken in order with the same strict
// comparison, so the nearest hit and its ties come out the same. A block left over (a cell of an
// odd number of blocks) goes through the SSE2 code. `blocks`: 16 floats per block (x[4], y[4],
// z[4], r2[4]).
// Component `off` (0 x, 4 y, 8 z, 12 r2) of the blocks at a and a + 16 floats, as one register.
__attribute__((target("avx2"))) inline __m256 block_pair(const float* a, int off) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(a + off)), _mm_load_ps(a + 16 + off), 1);
}

__attribute__((target("avx2"))) void test_blocks_avx2(const float* blocks, const uint32_t* refs, uint32_t b0,
                                                      uint32_t b1, const glm::vec3& o, const glm::vec3& d,
                                                      float t_min, float& best_t, GridHit& best) {
    const __m256 ox = _mm256_set1_ps(o.x), oy = _mm256_set1_ps(o.y), oz = _mm256_set1_ps(o.z);
    const __m256 dx = _mm256_set1_ps(d.x), dy = _mm256_set1_ps(d.y), dz = _mm256_set1_ps(d.z);
    const __m256 tmin = _mm256_set1_ps(t_min);
    uint32_t k = b0;
    for (; k + 1 < b1; k += 2) {
        const float* a = blocks + size_t(k) * 16;
        __m256 px = _mm256_sub_ps(block_pair(a, 0), ox);
        __m256 py = _mm256_sub_ps(block_pair(a, 4), oy);
        __m256 pz = _mm256_sub_ps(block_pair(a, 8), oz);
        __m256 t = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(px, dx), _mm256_mul_ps(py, dy)), _mm256_mul_ps(pz, dz));
        __m256 qx = _mm256_sub_ps(px, _mm256_mul_ps(t, dx));
        __m256 qy = _mm256_sub_ps(py, _mm256_mul_ps(t, dy));
        __m256 qz = _mm256_sub_ps(pz, _mm256_mul_ps(t, dz));
        __m256 qq = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(qx, qx), _mm256_mul_ps(qy, qy)), _mm256_mul_ps(qz, qz));
        __m256 ok = _mm256_and_ps(_mm256_cmp_ps(qq, block_pair(a, 12), _CMP_LE_OQ),
                                  _mm256_and_ps(_mm256_cmp_ps(t, tmin, _CMP_GT_OQ),
                                                _mm256_cmp_ps(t, _mm256_set1_ps(best_t), _CMP_LT_OQ)));
        int mask = _mm256_movemask_ps(ok);
        if (mask == 0) continue;
        alignas(32) float ts[8];
        _mm256_store_ps(ts, t);
        for (int l = 0; l < 8; ++l)
            if (((mask >> l) & 1) && ts[l] < best_t) {
                best_t = ts[l];
                best.index = refs[size_t(k) * 4 + uint32_t(l)];
                best.t = ts[l];
            }
    }
    if (k < b1) {
        const float* a = blocks + size_t(k) * 16;
        const __m128 sx = _mm_set1_ps(o.x), sy = _mm_set1_ps(o.y), sz = _mm_set1_ps(o.z);
        const __m128 ex = _mm_set1_ps(d.x), ey = _mm_set1_ps(d.y), ez = _mm_set1_ps(d.z);
        __m128 px = _mm_sub_ps(_mm_load_ps(a), sx);
        __m128 py = _mm_sub_ps(_mm_load_ps(a + 4), sy);
        __m128 pz = _mm_sub_ps(_mm_load_ps(a + 8), sz);
        __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(px, ex), _mm_mul_ps(py, ey)), _mm_mul_ps(pz, ez));
        __m128 qx = _mm_sub_ps(px, _mm_mul_ps(t, ex));
        __m128 qy = _mm_sub_ps(py, _mm_mul_ps(t, ey));
        __m128 qz = _mm_sub_ps(pz, _mm_mul_ps(t, ez));
        __m128 qq = _mm_add_ps(_mm_add_ps(_mm_mul_ps(qx, qx), _mm_mul_ps(qy, qy)), _mm_mul_ps(qz, qz));
        __m128 ok = _mm_and_ps(_mm_cmple_ps(qq, _mm_load_ps(a + 12)),
                               _mm_and_ps(_mm_cmpgt_ps(t, _mm_set1_ps(t_min)), _mm_cmplt_ps(t, _mm_set1_ps(best_t))));
        int mask = _mm_movemask_ps(ok);
        if (mask != 0) {
            alignas(16) float ts[4];
            _mm_store_ps(ts, t);
            for (int l = 0; l < 4; ++l)
                if (((mask >> l) & 1) && ts[l] < best_t) {
                    best_t = ts[l];
                    best.index = refs[size_t(k) * 4 + uint32_t(l)];
                    best.t = ts[l];
                }
        }
    }
}
const bool kCpuAvx2 = __builtin_cpu_supports("avx2");
#else
const bool kCpuAvx2 = false;
#endif
bool g_allow_avx2 = true;

}  // namespace

void PointGrid::allow_avx2(bool on) { g_allow_avx2 = on; }

GridHit PointGrid::intersect(const glm::vec3& o, const glm::vec3& d, const glm::vec3& inv, float t_min,
                             float t_max) const {
    GridHit best;
    if (points_.empty()) return best;
    float t0 = t_min, t1 = t_max;
    if (!clip(o, inv, t0, t1)) return best;
    float best_t = t_max;

    // The discs of blocks [b0, b1): the nearest hit with t in (t_min, best_t). Same arithmetic as
    // hit_disc, lane by lane, and ties go to the earlier reference, as in a scalar loop.
    const bool avx2 = kCpuAvx2 && g_allow_avx2;
    auto test_cell = [&](uint32_t b0, uint32_t b1) {
#if defined(__x86_64__) && defined(__GNUC__)
        if (avx2 && b1 - b0 >= 2) {
            static_assert(sizeof(DiscBlock) == 16 * sizeof(float), "a block is 16 floats");
            test_blocks_avx2(reinterpret_cast<const float*>(blocks_.data()), refs_.data(), b0, b1, o, d, t_min,
                             best_t, best);
            return;
        }
#endif
#if defined(__SSE2__)
        const __m128 ox = _mm_set1_ps(o.x), oy = _mm_set1_ps(o.y), oz = _mm_set1_ps(o.z);
        const __m128 dx = _mm_set1_ps(d.x), dy = _mm_set1_ps(d.y), dz = _mm_set1_ps(d.z);
        const __m128 tmin = _mm_set1_ps(t_min);
        for (uint32_t k = b0; k < b1; ++k) {
            const DiscBlock& blk = blocks_[k];
            __m128 px = _mm_sub_ps(_mm_load_ps(blk.x), ox);
            __m128 py = _mm_sub_ps(_mm_load_ps(blk.y), oy);
            __m128 pz = _mm_sub_ps(_mm_load_ps(blk.z), oz);
            __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(px, dx), _mm_mul_ps(py, dy)), _mm_mul_ps(pz, dz));
            __m128 qx = _mm_sub_ps(px, _mm_mul_ps(t, dx));
            __m128 qy = _mm_sub_ps(py, _mm_mul_ps(t, dy));
            __m128 qz = _mm_sub_ps(pz, _mm_mul_ps(t, dz));
            __m128 qq = _mm_add_ps(_mm_add_ps(_mm_mul_ps(qx, qx), _mm_mul_ps(qy, qy)), _mm_mul_ps(qz, qz));
            __m128 ok = _mm_and_ps(_mm_cmple_ps(qq, _mm_load_ps(blk.r2)),
                                   _mm_and_ps(_mm_cmpgt_ps(t, tmin), _mm_cmplt_ps(t, _mm_set1_ps(best_t))));
            int mask = _mm_movemask_ps(ok);
            if (mask == 0) continue;
            alignas(16) float ts[4];
            _mm_store_ps(ts, t);
            for (int l = 0; l < 4; ++l)
                if (((mask >> l) & 1) && ts[l] < best_t) {
                    best_t = ts[l];
                    best.index = refs_[k * 4 + uint32_t(l)];
                    best.t = ts[l];
                }
        }
#else
        for (uint32_t k = b0; k < b1; ++k) {
            const DiscBlock& blk = blocks_[k];
            for (int l = 0; l < 4; ++l) {
                glm::vec3 op = glm::vec3(blk.x[l], blk.y[l], blk.z[l]) - o;
                float t = glm::dot(op, d);
                glm::vec3 q = op - t * d;
                if (glm::dot(q, q) <= blk.r2[l] && t > t_min && t < best_t) {
                    best_t = t;
                    best.index = refs_[k * 4 + uint32_t(l)];
                    best.t = t;
                }
            }
        }
#endif
    };

    // The fine walk of one occupied macro cell m over [t_in, t_out]; true when the hit is final.
    auto fine_walk = [&](glm::ivec3 m, uint64_t occupied, float t_in, float t_out) {
        glm::ivec3 a = m * kMacro, b = glm::min(a + kMacro - 1, dims_ - 1);
        bool done = false;
        dda(o, d, inv, lo_, cell_, a, b, t_in, t_out, [&](glm::ivec3 c, float t_exit) {
            glm::ivec3 l = c - a;
            if (((occupied >> (l.x + kMacro * l.y + kMacro * kMacro * l.z)) & 1u) == 0)
                return done = best && best_t <= t_exit;
            size_t ci = (size_t(c.z) * size_t(dims_.y) + size_t(c.y)) * size_t(dims_.x) + size_t(c.x);
            test_cell(start_[ci] / 4, start_[ci + 1] / 4);
            // A disc is filed in every voxel it touches, so a hit nearer than this voxel's exit
            // cannot be beaten by anything further along.
            done = best && best_t <= t_exit;
            return done;
        });
        return done;
    };

    // The macro walk: Amanatides-Woo over macro cells, except that an empty cell at distance k
    // from the nearest occupied one is left together with the empty cube of radius k - 1 around it.
    const float msize = cell_ * float(kMacro);
    const glm::ivec3 mmax = mdims_ - 1;
    glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor((o + d * t0 - lo_) / msize)), glm::ivec3(0), mmax);
    glm::ivec3 step;
    glm::vec3 t_next, t_delta;
    auto start_axes = [&] { dda_axes(o, d, inv, lo_, msize, c, step, t_next, t_delta); };
    start_axes();
    float t_in = t0;
    for (;;) {
        if (best && best_t <= t_in) return best;
        const size_t mi = (size_t(c.z) * size_t(mdims_.y) + size_t(c.y)) * size_t(mdims_.x) + size_t(c.x);
        const int k = distance_[mi];
        if (k >= 2) {
            // Leave the empty cube [c - r, c + r] (r = k - 1) through its exit face.
            const int r = k - 1;
            float t_exit = 1e30f;
            int axis = 0;
            for (int a = 0; a < 3; ++a) {
                if (step[a] == 0) continue;
                int face = step[a] > 0 ? std::min(c[a] + r, mmax[a]) + 1 : std::max(c[a] - r, 0);
                float t = (float(face) * msize + lo_[a] - o[a]) * inv[a];
                if (t < t_exit) {
                    t_exit = t;
                    axis = a;
                }
            }
            if (t_exit >= t1) return best;
            glm::ivec3 nc = c;
            const glm::vec3 p = (o + d * t_exit - lo_) / msize;
            for (int a = 0; a < 3; ++a) {
                if (a == axis) {
                    nc[a] = step[a] > 0 ? std::min(c[a] + r, mmax[a]) + 1 : std::max(c[a] - r, 0) - 1;
                } else {
                    // Still inside the cube's extent on the other axes (up to rounding).
                    nc[a] = std::clamp(int(std::floor(p[a])), std::max(c[a] - r, 0), std::min(c[a] + r, mmax[a]));
                }
            }
            if (nc[axis] < 0 || nc[axis] > mmax[axis]) return best;
            c = nc;
            t_in = std::max(t_in, t_exit);
            start_axes();
            continue;
        }
        const float t_exit = std::min({t_next.x, t_next.y, t_next.z});
        if (k == 0 && fine_walk(c, macro_[mi], t_in, std::min(t_exit, t1))) return best;
        if (t_exit >= t1) return best;
        int a = (t_next.x <= t_next.y && t_next.x <= t_next.z) ? 0 : (t_next.y <= t_next.z ? 1 : 2);
        c[a] += step[a];
        if (c[a] < 0 || c[a] > mmax[a]) return best;
        t_in = t_exit;
        t_next[a] += t_delta[a];
    }
}

}  // namespace holo::rt
