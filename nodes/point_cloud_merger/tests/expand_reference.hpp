#pragma once
// The d_bor expansion as first written (border depth and float mask over the whole image, a new
// weight pyramid per camera through the whole-image Kawase reference, every sample read): the
// reference cloud_merge_test compares expand_border with and bench_merger times it against.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "shared/image/tests/kawase_reference.hpp"

namespace holo::merger::reference {

inline float depth_at(const CameraFrame& f, int u, int v) {
    return reinterpret_cast<const float*>(reinterpret_cast<const uint8_t*>(f.depth) +
                                          size_t(v) * f.depth_step)[u];
}
inline bool fg_at(const CameraFrame& f, int u, int v) { return f.mask[size_t(v) * f.mask_step + size_t(u)] != 0; }
inline bool depth_ok(const CameraFrame& f, float z) {
    return z > 0.0f && std::isfinite(z) && z >= f.info.min_depth_m &&
           (f.info.max_depth_m <= 0.0f || z <= f.info.max_depth_m);
}

inline float border_depth(const CameraFrame& f) {
    double sum = 0.0;
    size_t n = 0;
    for (int v = 0; v < f.height; ++v)
        for (int u = 0; u < f.width; ++u) {
            if (!fg_at(f, u, v)) continue;
            bool edge = (u == 0 || !fg_at(f, u - 1, v)) || (u == f.width - 1 || !fg_at(f, u + 1, v)) ||
                        (v == 0 || !fg_at(f, u, v - 1)) || (v == f.height - 1 || !fg_at(f, u, v + 1));
            if (!edge) continue;
            float z = depth_at(f, u, v);
            if (!depth_ok(f, z)) continue;
            sum += z;
            ++n;
        }
    return n ? float(sum / double(n)) : 0.0f;
}

inline void expand_border(std::span<const CameraFrame> frames, const MergeOptions& opt,
                          std::vector<msgs::CloudPoint>& extra, float d_bor_m[4]) {
    extra.clear();
    const int es = std::max(opt.expand_stride, 1);
    for (const CameraFrame& f : frames) {
        float d_bor = reference::border_depth(f);
        if (f.camera_index < 4) d_bor_m[f.camera_index] = d_bor;
        if (d_bor <= 0.0f) continue;
        image::ImageF mask(f.width, f.height, 0.0f);
        for (int v = 0; v < f.height; ++v)
            for (int u = 0; u < f.width; ++u) mask.at(u, v) = reference::fg_at(f, u, v) ? 1.0f : 0.0f;
        std::vector<image::ImageF> rho_g = image::reference::build_weight_pyramid(mask, opt.expand_levels);
        const int top = int(rho_g.size()) - 1;
        for (int v = es / 2; v < f.height; v += es)
            for (int u = es / 2; u < f.width; u += es) {
                float w = image::sample_layer(rho_g[size_t(top)], top, u + 0.5f, v + 0.5f);
                if (!(w > 1e-4f && w < 1.0f - 1e-4f)) continue;
                if (reference::fg_at(f, u, v) && reference::depth_ok(f, reference::depth_at(f, u, v))) continue;
                extra.push_back(lift_point(f, u, v, d_bor, float(es), opt, 1));
            }
    }
}

}  // namespace holo::merger::reference
