#include "nodes/reflection_tracer/tracer.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "nodes/reflection_tracer/parallel.hpp"

namespace holo::rt {

void ViewBuffers::resize(int w, int h) {
    if (psi_f.width == w && psi_f.height == h) return;
    psi_d = Image3(w, h);
    phi_w = ImageF(w, h);
    psi_s = Image3(w, h);
    psi_f = Image3(w, h);
    reflectance = Image3(w, h);
    reflectance_ready = false;
    ibl_pixels.clear();
    ibl_ready = false;
    coverage.assign(size_t(w) * size_t(h), 0);
    covered.clear();
    covered_generation = fg_cleared = composite_cleared = hit_box_generation = by_cell_generation = 0;
    cell_zero.clear();
}

const std::vector<ViewBuffers::Covered>& ViewBuffers::covered_of(const HitBuffer& hits) {
    if (covered_generation == hits.generation && hits.generation != 0) return covered;
    covered.clear();
    for (size_t i = 0; i < hits.valid.size(); ++i)
        if (hits.valid[i])
            covered.push_back({uint32_t(i), uint32_t(DirectionMask::cell_of(hits.reflected[i]))});
    covered_generation = hits.generation;
    return covered;
}

void hit_points_sphere(const ViewCamera& cam, const glm::vec3& centre, float radius,
                       uint16_t material, HitBuffer& out) {
    out.resize(cam.width, cam.height);
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            glm::vec3 d = cam.ray_dir(float(x) + 0.5f, float(y) + 0.5f);
            glm::vec3 oc = cam.eye - centre;
            float b = glm::dot(oc, d);
            float c = glm::dot(oc, oc) - radius * radius;
            float disc = b * b - c;
            if (disc < 0.0f) continue;
            float t = -b - std::sqrt(disc);
            if (t <= 0.0f) continue;
            glm::vec3 p = cam.eye + d * t;
            out.set(size_t(y) * size_t(cam.width) + size_t(x), p, glm::normalize(p - centre), d,
                    material);
        }
}

namespace {

const ggx::Material& material_of(const StaticScene& s, uint16_t id) {
    return s.materials[std::min<size_t>(id, s.materials.size() - 1)];
}

// PCG-style hash to [0, 1) for the Monte Carlo baselines.
inline float rand01(uint32_t& state) {
    state = state * 747796405u + 2891336453u;
    uint32_t w = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    w = (w >> 22u) ^ w;
    return float(w >> 8) * (1.0f / 16777216.0f);
}

inline uint32_t seed(size_t pixel, uint32_t frame) {
    uint32_t s = uint32_t(pixel) * 9781u + frame * 6271u + 1u;
    rand01(s);
    return s;
}

// A GGX sample around the hit's normal: world direction and weight F G2 / G1.
struct WorldSample {
    glm::vec3 wi;
    glm::vec3 weight;
};
inline WorldSample sample_world(const ggx::Material& m, const glm::vec3& n, const glm::vec3& refl,
                                float u1, float u2) {
    glm::vec3 t, b;
    ggx::basis(n, t, b);
    glm::vec3 wo_w = ggx::reflect_dir(refl, n);
    glm::vec3 wo(glm::dot(wo_w, t), glm::dot(wo_w, b), glm::dot(wo_w, n));
    ggx::Sample s = ggx::sample(m, wo, u1, u2);
    return {t * s.wi.x + b * s.wi.y + n * s.wi.z, s.weight};
}

}  // namespace

FgSample foreground_radiance(const Foreground& fg, uint32_t point, const glm::vec3& x,
                             float layer, float t_m, float roughness, const TraceOptions& opt,
                             float extra_sigma_rad) {
    FgSample out;
    const FgCamera& cam = fg.cameras[fg.sources[point].camera & 3u];
    if (!cam.present || cam.pyramid.levels() == 0) return out;
    glm::vec3 c = cam.to_camera(x);
    if (c.z <= 1e-4f) return out;
    float u = cam.fx * c.x / c.z + cam.cx;
    float v = cam.fy * c.y / c.z + cam.cy;
    if (layer < 0.0f) {
        if (extra_sigma_rad > 0.0f) {
            float lobe = opt.lobe_scale * lobe_sigma_rad(roughness);
            float sigma = std::sqrt(lobe * lobe + extra_sigma_rad * extra_sigma_rad);
            layer = layer_for_sigma(sigma * t_m * cam.fx / c.z, cam.pyramid.levels());
        } else {
            layer = layer_for_collision(roughness, t_m, c.z, cam.fx, cam.pyramid.levels(),
                                        opt.lobe_scale);
        }
    }
    out = sample_foreground(cam.pyramid, u, v, layer);
    out.radiance *= opt.fg_radiance_scale;
    return out;
}

void trace_foreground(const HitBuffer& hits, const StaticScene& scene, const Foreground& fg,
                      const TraceOptions& opt, ViewBuffers& out) {
    out.resize(hits.width, hits.height);
    const bool any = !fg.grid.empty();
    // The ball around this view's ray origins decides which directions can reach the cloud at all;
    // rays in the others skip the walk (the mask is conservative: the output does not change).
    // The fallback rays all start at the object centre: with opt.centre_mask they get a mask of
    // their own (a ball of ~0 radius there, which culls far more directions than the hits' ball
    // grown to hold the centre); without it the one mask's ball holds the centre too.
    // The box of the hit points depends on psi_r only: it is kept per fill of the hits. The
    // centre's mask is the same for the four views: the grid keeps it for the frame.
    DirectionMask mask;
    static const DirectionMask kAll;
    const DirectionMask* centre_mask = &kAll;
    const bool own_centre_mask = opt.miss_fallback && opt.centre_mask;
    const std::vector<ViewBuffers::Covered>& cov = out.covered_of(hits);
    if (any) {
        if (out.hit_box_generation != hits.generation || hits.generation == 0) {
            glm::vec3 lo(1e30f), hi(-1e30f);
            for (const ViewBuffers::Covered& c : cov) {
                lo = glm::min(lo, hits.position[c.index]);
                hi = glm::max(hi, hits.position[c.index]);
            }
            out.hit_lo = lo;
            out.hit_hi = hi;
            out.hit_box_generation = hits.generation;
        }
        glm::vec3 lo = out.hit_lo, hi = out.hit_hi;
        if (opt.miss_fallback && !own_centre_mask) {
            lo = glm::min(lo, opt.object_centre);
            hi = glm::max(hi, opt.object_centre);
        }
        if (lo.x <= hi.x) mask = fg.grid.direction_mask(0.5f * (lo + hi), 0.5f * glm::length(hi - lo) * 1.001f + 1e-5f);
        if (own_centre_mask) centre_mask = &fg.grid.direction_mask_kept(opt.object_centre, 1e-5f);
    }
    // The covered pixels grouped by the direction-mask cell of their reflected ray, once per fill
    // of psi_r: a cell that neither mask flags sends no ray, so its pixels are 0, and a cell whose
    // pixels are all 0 already (cell_zero) is skipped whole. Most cells are culled on a frame
    // whose visitors fill a small part of the sky around the object.
    constexpr uint32_t kCells = uint32_t(DirectionMask::kRes) * DirectionMask::kRes * 6;
    if (out.by_cell_generation != hits.generation || hits.generation == 0) {
        out.cell_start.assign(kCells + 1, 0);
        for (const ViewBuffers::Covered& c : cov) ++out.cell_start[c.cell + 1];
        for (uint32_t c = 0; c < kCells; ++c) out.cell_start[c + 1] += out.cell_start[c];
        out.by_cell.resize(cov.size());
        std::vector<uint32_t> fill(out.cell_start.begin(), out.cell_start.end() - 1);
        for (const ViewBuffers::Covered& c : cov) out.by_cell[fill[c.cell]++] = c.index;
        out.by_cell_generation = hits.generation;
    }
    if (out.fg_cleared != hits.generation || hits.generation == 0) {
        std::fill(out.psi_d.px.begin(), out.psi_d.px.end(), glm::vec3(0.0f));
        std::fill(out.phi_w.px.begin(), out.phi_w.px.end(), 0.0f);
        out.cell_zero.assign(kCells, 1);
        out.fg_cleared = hits.generation;
    }
    parallel_for(int(kCells), opt.threads, [&](int ci) {
        const uint32_t c = uint32_t(ci);
        const uint32_t b = out.cell_start[c], e = out.cell_start[c + 1];
        if (b == e) return;
        const bool may_hit = any && (mask.all || mask.flag[c] != 0);
        // The fallback rays of this cell: the centre's own mask, or the one mask (which holds the
        // centre then), as the previous per-pixel test decided.
        const bool may_fall = any && opt.miss_fallback &&
                              (own_centre_mask ? (centre_mask->all || centre_mask->flag[c] != 0) : may_hit);
        if (!may_hit && !may_fall) {
            if (!out.cell_zero[c]) {
                for (uint32_t k = b; k < e; ++k) {
                    out.psi_d.px[out.by_cell[k]] = glm::vec3(0.0f);
                    out.phi_w.px[out.by_cell[k]] = 0.0f;
                }
                out.cell_zero[c] = 1;
            }
            return;
        }
        bool any_hit = false;
        for (uint32_t k = b; k < e; ++k) {
            const size_t i = out.by_cell[k];
            out.psi_d.px[i] = glm::vec3(0.0f);
            out.phi_w.px[i] = 0.0f;
            const glm::vec3& o = hits.position[i];
            const glm::vec3& d = hits.reflected[i];
            // Rays that cannot reach the cloud's bounds cost one inline slab test (intersect's own
            // first test) and no call; 1 / d serves both of the pixel's rays.
            const glm::vec3 inv = 1.0f / d;
            GridHit h = may_hit && fg.grid.reaches(o, inv, 1e-4f, 1e4f) ? fg.grid.intersect(o, d, inv, 1e-4f, 1e4f)
                                                                        : GridHit{};
            glm::vec3 from = o;
            float parallax = 0.0f;  // radians: how far off the centre's view of x may be
            if (!h && may_fall && fg.grid.reaches(opt.object_centre, inv, 1e-4f, 1e4f)) {
                from = opt.object_centre;
                h = fg.grid.intersect(from, d, inv, 1e-4f, 1e4f);
                if (h) parallax = glm::length(o - from) / std::max(h.t, 1e-3f);
            }
            if (!h) continue;
            any_hit = true;
            float rough = material_of(scene, hits.material[i]).roughness;
            FgSample s = foreground_radiance(fg, h.index, from + d * h.t, -1.0f, h.t, rough, opt,
                                             parallax);
            out.psi_d.px[i] = s.radiance;
            out.phi_w.px[i] = s.weight;
        }
        out.cell_zero[c] = any_hit ? 0 : 1;
    }, 4);
}

void shade_static(const HitBuffer& hits, const StaticScene& scene, const TraceOptions& opt,
                  ViewBuffers& out) {
    out.resize(hits.width, hits.height);
    parallel_for(hits.height, opt.threads, [&](int y) {
        for (int x = 0; x < hits.width; ++x) {
            size_t i = size_t(y) * size_t(hits.width) + size_t(x);
            if (!hits.valid[i]) {
                out.psi_s.px[i] = out.reflectance.px[i] = glm::vec3(0.0f);
                continue;
            }
            const ggx::Material& m = material_of(scene, hits.material[i]);
            out.psi_s.px[i] = scene.environment.lookup(hits.reflected[i], m.roughness);
            out.reflectance.px[i] = scene.lut.reflectance(m.f0, hits.n_dot_v[i], m.roughness);
        }
    });
    out.reflectance_ready = true;
}

void composite_view(const HitBuffer& hits, const StaticScene& scene, const TraceOptions& opt,
                    ViewBuffers& out) {
    out.resize(hits.width, hits.height);
    const std::vector<ViewBuffers::Covered>& cov = out.covered_of(hits);
    if (out.composite_cleared != hits.generation || hits.generation == 0) {
        for (size_t i = 0; i < hits.valid.size(); ++i) {
            out.coverage[i] = hits.valid[i] ? 255 : 0;
            if (!hits.valid[i]) out.psi_f.px[i] = glm::vec3(0.0f);
        }
        out.composite_cleared = hits.generation;
    }
    const bool ready = out.reflectance_ready;
    constexpr int kBlock = 4096;
    const int blocks = int((cov.size() + kBlock - 1) / kBlock);
    parallel_for(blocks, opt.threads, [&](int b) {
        const size_t end = std::min(cov.size(), size_t(b + 1) * kBlock);
        for (size_t k = size_t(b) * kBlock; k < end; ++k) {
            const size_t i = cov[k].index;
            glm::vec3 refl;
            if (ready) {
                refl = out.reflectance.px[i];
            } else {
                const ggx::Material& m = material_of(scene, hits.material[i]);
                refl = scene.lut.reflectance(m.f0, hits.n_dot_v[i], m.roughness);
            }
            out.psi_f.px[i] = composite(out.psi_d.px[i], out.phi_w.px[i], out.psi_s.px[i]) * refl;
        }
    }, 1);
}

const CoveredRows& covered_rows(const ViewBuffers& b, CoveredRows& rows) {
    if (rows.generation == b.composite_cleared && b.composite_cleared != 0 &&
        rows.x0.size() == size_t(b.psi_f.height))
        return rows;
    const int w = b.psi_f.width, h = b.psi_f.height;
    rows.x0.assign(size_t(h), 0);
    rows.x1.assign(size_t(h), -1);
    for (int y = 0; y < h; ++y) {
        const uint8_t* c = &b.coverage[size_t(y) * size_t(w)];
        int a = 0, z = w - 1;
        while (a < w && !c[a]) ++a;
        if (a == w) continue;
        while (z > a && !c[z]) --z;
        rows.x0[size_t(y)] = a;
        rows.x1[size_t(y)] = z;
    }
    rows.generation = b.composite_cleared;
    return rows;
}

void write_view(const ViewBuffers& b, uint8_t* radiance, size_t radiance_step, uint8_t* coverage,
                size_t coverage_step, const CoveredRows* rows) {
    const int w = b.psi_f.width, h = b.psi_f.height;
    for (int y = 0; y < h; ++y) {
        const glm::vec3* src = &b.psi_f.px[size_t(y) * size_t(w)];
        uint8_t* dst = radiance + size_t(y) * radiance_step;
        if (rows) {
            const int x0 = rows->x0[size_t(y)], x1 = rows->x1[size_t(y)];
            if (x1 >= x0)
                std::memcpy(dst + size_t(x0) * sizeof(glm::vec3), src + x0, size_t(x1 - x0 + 1) * sizeof(glm::vec3));
            continue;
        }
        std::memcpy(dst, src, size_t(w) * sizeof(glm::vec3));
        std::memcpy(coverage + size_t(y) * coverage_step, &b.coverage[size_t(y) * size_t(w)], size_t(w));
    }
}

void foreground_input(const uint8_t* rgb, size_t rgb_step, const uint8_t* m, size_t mask_step,
                      int width, int height, Image3& color, ImageF& mask, MaskBox& box) {
    if (color.width != width || color.height != height) color = Image3(width, height);
    if (mask.width != width || mask.height != height) {
        mask = ImageF(width, height, 0.0f);
        box = MaskBox{};
    }
    // This frame's box: rows without a set byte are found eight bytes at a time.
    MaskBox now{width, -1, height, -1};
    for (int y = 0; y < height; ++y) {
        const uint8_t* row = m + size_t(y) * mask_step;
        int x = 0;
        for (; x + 8 <= width; x += 8) {
            uint64_t v;
            std::memcpy(&v, row + x, 8);
            if (v) break;
        }
        while (x < width && !row[x]) ++x;
        if (x == width) continue;
        int last = width - 1;
        while (last > x && !row[last]) --last;
        now.x0 = std::min(now.x0, x);
        now.x1 = std::max(now.x1, last);
        now.y0 = std::min(now.y0, y);
        now.y1 = std::max(now.y1, y);
    }
    MaskBox u = now;
    if (!box.empty()) {
        if (u.empty()) {
            u = box;
        } else {
            u.x0 = std::min(u.x0, box.x0);
            u.x1 = std::max(u.x1, box.x1);
            u.y0 = std::min(u.y0, box.y0);
            u.y1 = std::max(u.y1, box.y1);
        }
    }
    // srgb_to_linear's values, read without its guard per call.
    static const std::array<float, 256> lut = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[size_t(i)] = srgb_to_linear(uint8_t(i));
        return t;
    }();
    for (int y = u.y0; y <= u.y1 && !u.empty(); ++y) {
        const uint8_t* c = rgb + size_t(y) * rgb_step;
        const uint8_t* row = m + size_t(y) * mask_step;
        float* mrow = &mask.px[size_t(y) * size_t(width)];
        glm::vec3* crow = &color.px[size_t(y) * size_t(width)];
        for (int x = u.x0; x <= u.x1; ++x) {
            mrow[x] = row[x] ? 1.0f : 0.0f;
            if (row[x]) crow[x] = glm::vec3(lut[c[3 * x]], lut[c[3 * x + 1]], lut[c[3 * x + 2]]);
        }
    }
    box = now;
}

void downsample_view(const ViewBuffers& in, int n, Image3& radiance, std::vector<uint8_t>& coverage) {
    const int w = in.psi_f.width / n, h = in.psi_f.height / n;
    if (radiance.width != w || radiance.height != h) radiance = Image3(w, h);
    coverage.assign(size_t(w) * size_t(h), 0);
    const float inv = 1.0f / float(n * n);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::vec3 sum(0.0f);
            int covered = 0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    size_t s = size_t(y * n + j) * size_t(in.psi_f.width) + size_t(x * n + i);
                    sum += in.psi_f.px[s];
                    covered += in.coverage[s] ? 1 : 0;
                }
            radiance.at(x, y) = sum * inv;
            coverage[size_t(y) * size_t(w) + size_t(x)] = uint8_t(std::lround(255.0f * float(covered) * inv));
        }
}

namespace {
// Names the S a DynamicEnvironment holds: the map's size and prefilter options, and rho_theta's
// level 0 (its address, size and a sparse sample of its texels).
uint64_t ibl_key(const StaticScene& scene, int width, const PrefilterOptions& po) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&](const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) { h ^= b[i]; h *= 1099511628211ull; }
    };
    int hdr[4] = {width, po.levels, po.min_width, po.samples};
    mix(hdr, sizeof(hdr));
    if (scene.environment.levels.empty()) return h;
    const Image3& l0 = scene.environment.levels[0];
    const void* data = l0.px.data();
    mix(&data, sizeof(data));
    int wh[2] = {l0.width, l0.height};
    mix(wh, sizeof(wh));
    for (size_t i = 0; i < l0.px.size(); i += std::max<size_t>(1, l0.px.size() / 61))
        mix(&l0.px[i], sizeof(glm::vec3));
    return h;
}
}  // namespace

uint32_t ibl_levels_read(const StaticScene& scene, int levels) {
    // EnvPyramid::lookup's choice of levels for each material's roughness.
    uint32_t mask = 1u;
    for (const ggx::Material& m : scene.materials) {
        float f = std::clamp(m.roughness, 0.0f, 1.0f) * float(levels - 1);
        int l0 = std::min(int(f), levels - 1);
        int l1 = std::min(l0 + 1, levels - 1);
        if (l0 < 32) mask |= 1u << l0;
        if (f - float(l0) > 1e-6f && l1 < 32) mask |= 1u << l1;
    }
    return mask;
}

void build_dynamic_environment(const StaticScene& scene, const Foreground& fg,
                               const TraceOptions& opt, BaselineCache& cache) {
    const int w = std::max(opt.ibl_env_width, 8);
    PrefilterOptions po;
    po.levels = int(std::max<size_t>(scene.environment.levels.size(), 2));
    po.base_width = w / 2;
    po.min_width = 16;
    po.samples = opt.ibl_samples;
    po.threads = opt.threads;
    const uint64_t key = ibl_key(scene, w, po);
    DynamicEnvironment& de = cache.ibl;
    if (!de.ready() || cache.ibl_key != key) {
        // S: the panorama along each texel's direction, prefiltered once.
        Image3 s(w, w / 2);
        parallel_for(s.height, opt.threads, [&](int y) {
            for (int x = 0; x < s.width; ++x)
                s.at(x, y) = scene.environment.lookup(
                    equirect_direction(float(x) + 0.5f, float(y) + 0.5f, s.width, s.height), 0.0f);
        });
        de.set_static(s, po);
        cache.ibl_key = key;
    }
    const glm::vec3 c = opt.object_centre;
    const bool any = !fg.grid.empty();
    // Directions from the centre that cannot reach the cloud (a conservative mask) keep S.
    const DirectionMask mask = any ? fg.grid.direction_mask(c, 1e-5f) : DirectionMask{};
    const Image3& bg = de.static_map();
    Image3& env = de.map();
    de.clear_marks();
    // One tile row per chunk, so each tile's mark is written by one thread.
    parallel_for(env.height, opt.threads, [&](int y) {
        for (int x = 0; x < env.width; ++x) {
            const size_t i = size_t(y) * size_t(env.width) + size_t(x);
            glm::vec3 col = bg.px[i];
            const glm::vec3& d = de.direction(i);
            if (any && mask.may_hit(d)) {
                GridHit h = fg.grid.intersect(c, d, 1e-4f, 1e4f);
                if (h) {
                    FgSample s = foreground_radiance(fg, h.index, c + d * h.t, 0.0f, h.t, 0.0f, opt);
                    col = composite(s.radiance, s.weight, bg.px[i]);
                    if (col != bg.px[i]) de.mark_tile(x, y);
                }
            }
            env.px[i] = col;
        }
    }, DynamicEnvironment::kTile0);
    de.update(opt.threads, ibl_levels_read(scene, int(de.environment().levels.size())));
}

void prepare_ibl(const HitBuffer& hits, const StaticScene& scene, const BaselineCache& cache,
                 const TraceOptions& opt, ViewBuffers& out) {
    const EnvPyramid& env = cache.dynamic_env();
    out.resize(hits.width, hits.height);
    out.ibl_pixels.clear();
    for (size_t i = 0; i < hits.valid.size(); ++i) {
        out.coverage[i] = hits.valid[i] ? 255 : 0;
        out.psi_d.px[i] = glm::vec3(0.0f);
        out.phi_w.px[i] = 0.0f;
        if (!hits.valid[i]) {
            out.psi_s.px[i] = out.psi_f.px[i] = glm::vec3(0.0f);
            continue;
        }
        const ggx::Material& m = material_of(scene, hits.material[i]);
        out.ibl_pixels.push_back({uint32_t(i), env.taps_unit(equirect_unit(hits.reflected[i]), m.roughness),
                                  scene.lut.reflectance(m.f0, hits.n_dot_v[i], m.roughness)});
    }
    (void)opt;
    out.ibl_key = cache.ibl_key;
    out.ibl_ready = true;
}

void shade_ibl(const HitBuffer& hits, const StaticScene& scene, const BaselineCache& cache,
               const TraceOptions& opt, ViewBuffers& out) {
    const EnvPyramid& env = cache.dynamic_env();
    if (out.ibl_ready && out.ibl_key == cache.ibl_key && out.psi_f.width == hits.width &&
        out.psi_f.height == hits.height) {
        // lookup(reflected) = lookup_taps(taps_unit(equirect_unit(reflected))), bit for bit
        constexpr int kBlock = 2048;
        const int blocks = int((out.ibl_pixels.size() + kBlock - 1) / kBlock);
        parallel_for(blocks, opt.threads, [&](int b) {
            const size_t end = std::min(out.ibl_pixels.size(), size_t(b + 1) * kBlock);
            for (size_t k = size_t(b) * kBlock; k < end; ++k) {
                const ViewBuffers::IblPixel& p = out.ibl_pixels[k];
                out.psi_f.px[p.index] = env.lookup_taps(p.taps) * p.reflectance;
            }
        }, 1);
        return;
    }
    out.resize(hits.width, hits.height);
    parallel_for(hits.height, opt.threads, [&](int y) {
        for (int x = 0; x < hits.width; ++x) {
            size_t i = size_t(y) * size_t(hits.width) + size_t(x);
            out.coverage[i] = hits.valid[i] ? 255 : 0;
            out.psi_d.px[i] = glm::vec3(0.0f);
            out.phi_w.px[i] = 0.0f;
            if (!hits.valid[i]) {
                out.psi_s.px[i] = out.psi_f.px[i] = glm::vec3(0.0f);
                continue;
            }
            const ggx::Material& m = material_of(scene, hits.material[i]);
            out.psi_s.px[i] = env.lookup(hits.reflected[i], m.roughness);
            out.psi_f.px[i] =
                out.psi_s.px[i] * scene.lut.reflectance(m.f0, hits.n_dot_v[i], m.roughness);
        }
    });
}

void build_ssrt_image(const Foreground& fg, const TraceOptions& opt, BaselineCache& cache) {
    const int w = std::max(opt.ssrt_width, 8);
    cache.ssrt_color = Image3(w, w / 2);
    cache.ssrt_distance = ImageF(w, w / 2, 0.0f);
    for (size_t i = 0; i < fg.discs.size(); ++i) {
        glm::vec3 q = fg.discs[i].p;  // relative to O, the MR origin
        float dist = glm::length(q);
        if (dist < 1e-4f) continue;
        glm::vec2 p = equirect_pixel(q / dist, w, w / 2);
        int px = std::clamp(int(p.x), 0, w - 1), py = std::clamp(int(p.y), 0, w / 2 - 1);
        float& stored = cache.ssrt_distance.at(px, py);
        // Nearest point wins; the others are lost, which is where SSRT's holes come from.
        if (stored == 0.0f || dist < stored) {
            stored = dist;
            cache.ssrt_color.at(px, py) = fg.sources[i].color_linear * opt.fg_radiance_scale;
        }
    }
}

namespace {
bool ssrt_march(const BaselineCache& c, const TraceOptions& opt, const glm::vec3& o,
                const glm::vec3& d, float jitter, glm::vec3& color) {
    const int w = c.ssrt_distance.width, h = c.ssrt_distance.height;
    const float step = opt.ssrt_max_distance_m / float(std::max(opt.ssrt_steps, 1));
    for (int s = 0; s < opt.ssrt_steps; ++s) {
        glm::vec3 x = o + d * (step * (float(s) + jitter));
        float dist = glm::length(x);
        if (dist < 1e-4f) continue;
        glm::vec2 p = equirect_pixel(x / dist, w, h);
        int px = std::clamp(int(p.x), 0, w - 1), py = std::clamp(int(p.y), 0, h - 1);
        float stored = c.ssrt_distance.at(px, py);
        if (stored > 0.0f && dist >= stored && dist - stored < opt.ssrt_thickness_m) {
            color = c.ssrt_color.at(px, py);
            return true;
        }
    }
    return false;
}
}  // namespace

namespace {
// The Monte Carlo loop both sampling baselines share: per covered pixel, `spp` GGX samples of the
// reflected lobe, each weighted by the sample's F*G2/G1 and shaded by `radiance(pixel, wi, rng)`.
template <typename Radiance>
void shade_sampled(const HitBuffer& hits, const StaticScene& scene, const TraceOptions& opt,
                   ViewBuffers& out, Radiance&& radiance) {
    out.resize(hits.width, hits.height);
    const int spp = std::max(opt.spp, 1);
    parallel_for(hits.height, opt.threads, [&](int y) {
        for (int x = 0; x < hits.width; ++x) {
            size_t i = size_t(y) * size_t(hits.width) + size_t(x);
            out.coverage[i] = hits.valid[i] ? 255 : 0;
            out.psi_f.px[i] = glm::vec3(0.0f);
            if (!hits.valid[i]) continue;
            const ggx::Material& m = material_of(scene, hits.material[i]);
            uint32_t st = seed(i, opt.frame);
            glm::vec3 sum(0.0f);
            for (int s = 0; s < spp; ++s) {
                float u1 = rand01(st), u2 = rand01(st);
                WorldSample ws = sample_world(m, hits.normal[i], hits.reflected[i], u1, u2);
                if (ws.weight == glm::vec3(0.0f)) continue;
                sum += radiance(i, ws.wi, st) * ws.weight;
            }
            out.psi_f.px[i] = sum / float(spp);
        }
    });
}
}  // namespace

void shade_ssrt(const HitBuffer& hits, const StaticScene& scene, const BaselineCache& cache,
                const TraceOptions& opt, ViewBuffers& out) {
    shade_sampled(hits, scene, opt, out, [&](size_t i, const glm::vec3& wi, uint32_t& st) {
        glm::vec3 col;
        if (!ssrt_march(cache, opt, hits.position[i], wi, rand01(st), col))
            col = scene.environment.lookup(wi, 0.0f);
        return col;
    });
}

void shade_mcpt(const HitBuffer& hits, const StaticScene& scene, const Foreground& fg,
                const TraceOptions& opt, ViewBuffers& out) {
    shade_sampled(hits, scene, opt, out, [&](size_t i, const glm::vec3& wi, uint32_t&) {
        glm::vec3 bg = scene.environment.lookup(wi, 0.0f);
        GridHit h = fg.grid.empty() ? GridHit{} : fg.grid.intersect(hits.position[i], wi, 1e-4f, 1e4f);
        if (!h) return bg;
        FgSample f = foreground_radiance(fg, h.index, hits.position[i] + wi * h.t, 0.0f, h.t, 0.0f, opt);
        return composite(f.radiance, f.weight, bg);
    });
}

}  // namespace holo::rt
