#pragma once
// expand_border as it was before it converted the mask to floats over the union of two masks'
// boxes only (every pixel of every camera converted): bench_merger's baseline, and a second
// reference of cloud_merge_test (the same points in the same order).

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "shared/image/kawase.hpp"

namespace holo::merger::previous {

struct Pose {
    double m[16];
    void apply(double x, double y, double z, float out[3]) const {
        out[0] = float(m[0] * x + m[4] * y + m[8] * z + m[12]);
        out[1] = float(m[1] * x + m[5] * y + m[9] * z + m[13]);
        out[2] = float(m[2] * x + m[6] * y + m[10] * z + m[14]);
    }
};

inline msgs::CloudPoint make_point(const CameraFrame& f, const Pose& pose, int u, int v, float z,
                            float radius_px, const MergeOptions& opt, uint8_t expanded) {
    msgs::CloudPoint p{};
    const msgs::CameraInfo& c = f.info;
    double x = (u + 0.5 - c.cx) / c.fx * z, y = (v + 0.5 - c.cy) / c.fy * z;
    float w[3];
    pose.apply(x, y, z, w);
    p.x = w[0]; p.y = w[1]; p.z = w[2];
    p.radius = float(opt.radius_scale * radius_px * z / c.fx);
    const uint8_t* rgb = f.color + size_t(v) * f.color_step + size_t(u) * 3;
    p.r = rgb[0]; p.g = rgb[1]; p.b = rgb[2];
    p.camera = f.camera_index;
    p.u = uint16_t(u);
    p.v = uint16_t(v);
    p.expanded = expanded;
    return p;
}

inline float depth_at(const CameraFrame& f, int u, int v) {
    return reinterpret_cast<const float*>(reinterpret_cast<const uint8_t*>(f.depth) +
                                          size_t(v) * f.depth_step)[u];
}
inline bool fg_at(const CameraFrame& f, int u, int v) {
    return f.mask[size_t(v) * f.mask_step + size_t(u)] != 0;
}
inline bool depth_ok(const CameraFrame& f, float z) {
    return z > 0.0f && std::isfinite(z) && z >= f.info.min_depth_m &&
           (f.info.max_depth_m <= 0.0f || z <= f.info.max_depth_m);
}

struct MaskBox {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return y1 < y0; }
};

inline MaskBox mask_box(const CameraFrame& f) {
    MaskBox b;
    b.x0 = f.width;
    b.y0 = f.height;
    for (int v = 0; v < f.height; ++v) {
        const uint8_t* m = f.mask + size_t(v) * f.mask_step;
        int first = -1;
        for (int u = 0; u < f.width; ++u)
            if (m[u]) {
                first = u;
                break;
            }
        if (first < 0) continue;
        int last = first;
        for (int u = f.width - 1; u > first; --u)
            if (m[u]) {
                last = u;
                break;
            }
        b.x0 = std::min(b.x0, first);
        b.x1 = std::max(b.x1, last);
        b.y0 = std::min(b.y0, v);
        b.y1 = v;
    }
    return b.x1 < 0 ? MaskBox{} : b;
}

// border_depth over the mask's box (no foreground pixel lies outside it; the same pixels are
// summed in the same order).
inline float border_depth_in(const CameraFrame& f, const MaskBox& b) {
    double sum = 0.0;
    size_t n = 0;
    for (int v = b.y0; v <= b.y1; ++v)
        for (int u = b.x0; u <= b.x1; ++u) {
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

// The two texels sample_bilinear reads along one axis of n texels at continuous coordinate x.
inline void bilinear_taps(float x, int n, int& a, int& b) {
    const int x0 = int(std::floor(x - 0.5f));
    a = std::clamp(x0, 0, n - 1);
    b = std::clamp(x0 + 1, 0, n - 1);
}


inline void expand_border(std::span<const CameraFrame> frames, const MergeOptions& opt,
                   std::vector<msgs::CloudPoint>& extra, float d_bor_m[4]) {
    extra.clear();
    const int es = std::max(opt.expand_stride, 1);
    static thread_local image::ImageF mask;  // reused: no allocation per cloud once sized
    static thread_local std::vector<image::ImageF> rho_g;
    static thread_local std::vector<uint8_t> row_live, col_live, u_live;
    for (const CameraFrame& f : frames) {
        const MaskBox box = mask_box(f);
        const float d_bor = border_depth_in(f, box);
        if (f.camera_index < 4) d_bor_m[f.camera_index] = d_bor;
        if (d_bor <= 0.0f) continue;
        if (mask.width != f.width || mask.height != f.height) mask = image::ImageF(f.width, f.height);
        for (int v = 0; v < f.height; ++v) {
            float* row = &mask.px[size_t(v) * size_t(f.width)];
            const uint8_t* m = f.mask + size_t(v) * f.mask_step;
            for (int u = 0; u < f.width; ++u) row[u] = m[u] ? 1.0f : 0.0f;
        }
        image::build_weight_pyramid(mask, opt.expand_levels, rho_g);
        const int top = int(rho_g.size()) - 1;
        const image::ImageF& layer = rho_g[size_t(top)];
        // The top layer's rows and columns that hold a non-zero weight: a sample whose bilinear
        // taps all lie in other rows, or all in other columns, reads 0 and is not in the band.
        row_live.assign(size_t(layer.height), 0);
        col_live.assign(size_t(layer.width), 0);
        for (int y = 0; y < layer.height; ++y)
            for (int x = 0; x < layer.width; ++x)
                if (layer.at(x, y) != 0.0f) row_live[size_t(y)] = col_live[size_t(x)] = 1;
        const float s = 1.0f / float(1 << top);  // as sample_layer scales
        u_live.assign(size_t(f.width), 0);
        for (int u = es / 2; u < f.width; u += es) {
            int a, b;
            bilinear_taps((float(u) + 0.5f) * s, layer.width, a, b);
            u_live[size_t(u)] = col_live[size_t(a)] | col_live[size_t(b)];
        }
        Pose pose;
        std::copy(f.info.world_from_camera, f.info.world_from_camera + 16, pose.m);
        for (int v = es / 2; v < f.height; v += es) {
            int a, b;
            bilinear_taps((float(v) + 0.5f) * s, layer.height, a, b);
            if (!row_live[size_t(a)] && !row_live[size_t(b)]) continue;
            for (int u = es / 2; u < f.width; u += es) {
                if (!u_live[size_t(u)]) continue;
                float w = image::sample_layer(layer, top, u + 0.5f, v + 0.5f);
                if (!(w > 1e-4f && w < 1.0f - 1e-4f)) continue;
                // Pixels already in the cloud keep their measured depth.
                if (fg_at(f, u, v) && depth_ok(f, depth_at(f, u, v))) continue;
                extra.push_back(make_point(f, pose, u, v, d_bor, float(es), opt, 1));
            }
        }
    }
}

}  // namespace holo::merger::previous
