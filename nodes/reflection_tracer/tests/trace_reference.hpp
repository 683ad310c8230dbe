#pragma once
// The foreground trace (step 3) and the composite (step 5) as they ran over every pixel of the
// view, covered or not, each frame: trace_foreground and composite_view walk the covered pixels
// alone (the others are zeroed once per fill of psi_r) and must give the same buffers; the
// tracer tests compare the two, bench_tracer times them in one run.

#include <algorithm>

#include "nodes/reflection_tracer/parallel.hpp"
#include "nodes/reflection_tracer/tracer.hpp"

namespace holo::rt::testing {

namespace detail {
inline const ggx::Material& material_of(const StaticScene& s, uint16_t id) {
    return s.materials[std::min<size_t>(id, s.materials.size() - 1)];
}
}  // namespace detail
using detail::material_of;

inline void trace_foreground_reference(const HitBuffer& hits, const StaticScene& scene, const Foreground& fg,
                      const TraceOptions& opt, ViewBuffers& out) {
    out.resize(hits.width, hits.height);
    const bool any = !fg.grid.empty();
    // The ball around this view's ray origins decides which directions can reach the cloud at all;
    // rays in the others skip the walk (the mask is conservative: the output does not change).
    // The fallback rays all start at the object centre: with opt.centre_mask they get a mask of
    // their own (a ball of ~0 radius there, which culls far more directions than the hits' ball
    // grown to hold the centre); without it the one mask's ball holds the centre too.
    DirectionMask mask, centre_mask;
    const bool own_centre_mask = opt.miss_fallback && opt.centre_mask;
    if (any) {
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (size_t i = 0; i < hits.valid.size(); ++i)
            if (hits.valid[i]) {
                lo = glm::min(lo, hits.position[i]);
                hi = glm::max(hi, hits.position[i]);
            }
        if (opt.miss_fallback && !own_centre_mask) {
            lo = glm::min(lo, opt.object_centre);
            hi = glm::max(hi, opt.object_centre);
        }
        if (lo.x <= hi.x) mask = fg.grid.direction_mask(0.5f * (lo + hi), 0.5f * glm::length(hi - lo) * 1.001f + 1e-5f);
        if (own_centre_mask) centre_mask = fg.grid.direction_mask(opt.object_centre, 1e-5f);
    }
    parallel_for(hits.height, opt.threads, [&](int y) {
        for (int x = 0; x < hits.width; ++x) {
            size_t i = size_t(y) * size_t(hits.width) + size_t(x);
            out.psi_d.px[i] = glm::vec3(0.0f);
            out.phi_w.px[i] = 0.0f;
            if (!hits.valid[i] || !any) continue;
            const glm::vec3& o = hits.position[i];
            const glm::vec3& d = hits.reflected[i];
            const bool may_hit = mask.may_hit(d);
            if (!may_hit && !own_centre_mask) continue;  // the one mask covers the fallback too
            // Rays that cannot reach the cloud's bounds cost one slab test (intersect's own clip;
            // a separate ray_hits_bounds pre-test repeated it for every ray).
            GridHit h = may_hit ? fg.grid.intersect(o, d, 1e-4f, 1e4f) : GridHit{};
            glm::vec3 from = o;
            float parallax = 0.0f;  // radians: how far off the centre's view of x may be
            if (!h && opt.miss_fallback && (!own_centre_mask || centre_mask.may_hit(d))) {
                from = opt.object_centre;
                h = fg.grid.intersect(from, d, 1e-4f, 1e4f);
                if (h) parallax = glm::length(o - from) / std::max(h.t, 1e-3f);
            }
            if (!h) continue;
            float rough = material_of(scene, hits.material[i]).roughness;
            FgSample s = foreground_radiance(fg, h.index, from + d * h.t, -1.0f, h.t, rough, opt,
                                             parallax);
            out.psi_d.px[i] = s.radiance;
            out.phi_w.px[i] = s.weight;
        }
    });
}

// trace_foreground as it was before the box of the hit points was kept per fill of psi_r and the
// centre's mask per grid: both computed again for every view of every frame (the same buffers).
inline void trace_foreground_previous(const HitBuffer& hits, const StaticScene& scene, const Foreground& fg,
                                      const TraceOptions& opt, ViewBuffers& out) {
    out.resize(hits.width, hits.height);
    const bool any = !fg.grid.empty();
    // The ball around this view's ray origins decides which directions can reach the cloud at all;
    // rays in the others skip the walk (the mask is conservative: the output does not change).
    // The fallback rays all start at the object centre: with opt.centre_mask they get a mask of
    // their own (a ball of ~0 radius there, which culls far more directions than the hits' ball
    // grown to hold the centre); without it the one mask's ball holds the centre too.
    DirectionMask mask, centre_mask;
    const bool own_centre_mask = opt.miss_fallback && opt.centre_mask;
    if (any) {
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (size_t i = 0; i < hits.valid.size(); ++i)
            if (hits.valid[i]) {
                lo = glm::min(lo, hits.position[i]);
                hi = glm::max(hi, hits.position[i]);
            }
        if (opt.miss_fallback && !own_centre_mask) {
            lo = glm::min(lo, opt.object_centre);
            hi = glm::max(hi, opt.object_centre);
        }
        if (lo.x <= hi.x) mask = fg.grid.direction_mask(0.5f * (lo + hi), 0.5f * glm::length(hi - lo) * 1.001f + 1e-5f);
        if (own_centre_mask) centre_mask = fg.grid.direction_mask(opt.object_centre, 1e-5f);
    }
    const std::vector<ViewBuffers::Covered>& cov = out.covered_of(hits);
    if (out.fg_cleared != hits.generation || hits.generation == 0) {
        std::fill(out.psi_d.px.begin(), out.psi_d.px.end(), glm::vec3(0.0f));
        std::fill(out.phi_w.px.begin(), out.phi_w.px.end(), 0.0f);
        out.fg_cleared = hits.generation;
    }
    constexpr int kBlock = 1024;
    const int blocks = int((cov.size() + kBlock - 1) / kBlock);
    parallel_for(blocks, opt.threads, [&](int b) {
        const size_t end = std::min(cov.size(), size_t(b + 1) * kBlock);
        for (size_t k = size_t(b) * kBlock; k < end; ++k) {
            const size_t i = cov[k].index;
            out.psi_d.px[i] = glm::vec3(0.0f);
            out.phi_w.px[i] = 0.0f;
            if (!any) continue;
            const glm::vec3& o = hits.position[i];
            const glm::vec3& d = hits.reflected[i];
            // The cell of d, computed once per fill of psi_r (DirectionMask::may_hit's own test).
            const bool may_hit = mask.all || mask.flag[cov[k].cell] != 0;
            if (!may_hit && !own_centre_mask) continue;  // the one mask covers the fallback too
            // Rays that cannot reach the cloud's bounds cost one slab test (intersect's own clip;
            // a separate ray_hits_bounds pre-test repeated it for every ray).
            GridHit h = may_hit ? fg.grid.intersect(o, d, 1e-4f, 1e4f) : GridHit{};
            glm::vec3 from = o;
            float parallax = 0.0f;  // radians: how far off the centre's view of x may be
            if (!h && opt.miss_fallback &&
                (!own_centre_mask || centre_mask.all || centre_mask.flag[cov[k].cell] != 0)) {
                from = opt.object_centre;
                h = fg.grid.intersect(from, d, 1e-4f, 1e4f);
                if (h) parallax = glm::length(o - from) / std::max(h.t, 1e-3f);
            }
            if (!h) continue;
            float rough = material_of(scene, hits.material[i]).roughness;
            FgSample s = foreground_radiance(fg, h.index, from + d * h.t, -1.0f, h.t, rough, opt,
                                             parallax);
            out.psi_d.px[i] = s.radiance;
            out.phi_w.px[i] = s.weight;
        }
    }, 1);
}

inline void composite_view_reference(const HitBuffer& hits, const StaticScene& scene, const TraceOptions& opt,
                    ViewBuffers& out) {
    out.resize(hits.width, hits.height);
    const bool ready = out.reflectance_ready;
    parallel_for(hits.height, opt.threads, [&](int y) {
        for (int x = 0; x < hits.width; ++x) {
            size_t i = size_t(y) * size_t(hits.width) + size_t(x);
            out.coverage[i] = hits.valid[i] ? 255 : 0;
            if (!hits.valid[i]) {
                out.psi_f.px[i] = glm::vec3(0.0f);
                continue;
            }
            glm::vec3 refl;
            if (ready) {
                refl = out.reflectance.px[i];
            } else {
                const ggx::Material& m = material_of(scene, hits.material[i]);
                refl = scene.lut.reflectance(m.f0, hits.n_dot_v[i], m.roughness);
            }
            out.psi_f.px[i] = composite(out.psi_d.px[i], out.phi_w.px[i], out.psi_s.px[i]) * refl;
        }
    }, 16);
}

}  // namespace holo::rt::testing
