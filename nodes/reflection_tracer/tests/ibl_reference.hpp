#pragma once
// The IBL baseline's environment at the object centre computed whole every frame: every texel's
// ray through the grid, the full map prefiltered by prefilter_environment. build_dynamic_environment
// (a static part prefiltered once, the foreground's share per frame) must give the same levels;
// ibl and tracer tests compare the two, bench_ibl times them in one run.

#include <algorithm>

#include "nodes/reflection_tracer/parallel.hpp"
#include "nodes/reflection_tracer/tracer.hpp"

namespace holo::rt::testing {

inline EnvPyramid dynamic_environment_reference(const StaticScene& scene, const Foreground& fg,
                                                const TraceOptions& opt) {
    const int w = std::max(opt.ibl_env_width, 8);
    Image3 env(w, w / 2);
    const glm::vec3 c = opt.object_centre;
    parallel_for(env.height, opt.threads, [&](int y) {
        for (int x = 0; x < env.width; ++x) {
            glm::vec3 d = equirect_direction(float(x) + 0.5f, float(y) + 0.5f, env.width, env.height);
            glm::vec3 bg = scene.environment.lookup(d, 0.0f);
            glm::vec3 col = bg;
            if (!fg.grid.empty()) {
                GridHit h = fg.grid.intersect(c, d, 1e-4f, 1e4f);
                if (h) {
                    FgSample s = foreground_radiance(fg, h.index, c + d * h.t, 0.0f, h.t, 0.0f, opt);
                    col = composite(s.radiance, s.weight, bg);
                }
            }
            env.at(x, y) = col;
        }
    });
    PrefilterOptions po;
    po.levels = int(std::max<size_t>(scene.environment.levels.size(), 2));
    po.base_width = w / 2;
    po.min_width = 16;
    po.samples = opt.ibl_samples;
    po.threads = opt.threads;
    return prefilter_environment(env, po);
}

/// Largest |a - b| over every texel of the levels in `level_mask` (bit l = level l), relative to
/// max(1, the largest |b|).
inline double max_relative_difference(const EnvPyramid& a, const EnvPyramid& b,
                                      uint32_t level_mask = ~0u) {
    if (a.levels.size() != b.levels.size()) return 1e30;
    double peak = 1.0, diff = 0.0;
    for (size_t l = 0; l < a.levels.size(); ++l) {
        if (l >= 32 || !(level_mask & (1u << l))) continue;
        if (a.levels[l].px.size() != b.levels[l].px.size()) return 1e30;
        for (size_t i = 0; i < a.levels[l].px.size(); ++i)
            for (int k = 0; k < 3; ++k) {
                peak = std::max(peak, double(std::abs(b.levels[l].px[i][k])));
                diff = std::max(diff, double(std::abs(a.levels[l].px[i][k] - b.levels[l].px[i][k])));
            }
    }
    return diff / peak;
}

}  // namespace holo::rt::testing
