#include "nodes/point_cloud_merger/cloud_merge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "shared/image/kawase.hpp"

namespace holo::merger {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Pose {
    double m[16];
    void apply(double x, double y, double z, float out[3]) const {
        out[0] = float(m[0] * x + m[4] * y + m[8] * z + m[12]);
        out[1] = float(m[1] * x + m[5] * y + m[9] * z + m[13]);
        out[2] = float(m[2] * x + m[6] * y + m[10] * z + m[14]);
    }
};

msgs::CloudPoint make_point(const CameraFrame& f, const Pose& pose, int u, int v, float z,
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

// Thins `pts` with pcl::VoxelGrid. The label carries the point's index so each voxel's centroid
// keeps the camera and pixel of one member (VoxelGrid keeps the most frequent label, and with
// unique labels that is a member of the voxel).
void voxel_thin(std::vector<msgs::CloudPoint>& pts, float leaf) {
    if (leaf <= 0.0f || pts.size() < 2) return;
    pcl::PointCloud<pcl::PointXYZL>::Ptr in(new pcl::PointCloud<pcl::PointXYZL>);
    in->resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
        (*in)[i].x = pts[i].x; (*in)[i].y = pts[i].y; (*in)[i].z = pts[i].z;
        (*in)[i].label = uint32_t(i);
    }
    pcl::VoxelGrid<pcl::PointXYZL> vg;
    vg.setInputCloud(in);
    vg.setLeafSize(leaf, leaf, leaf);
    vg.setDownsampleAllData(true);
    pcl::PointCloud<pcl::PointXYZL> out;
    vg.filter(out);
    std::vector<msgs::CloudPoint> thinned;
    thinned.reserve(out.size());
    // A thinned point stands for its voxel: its disc must cover the leaf, not just one pixel.
    const float min_radius = 0.5f * leaf * 1.2f;
    for (const auto& q : out) {
        if (q.label >= pts.size()) continue;
        msgs::CloudPoint p = pts[q.label];
        p.x = q.x; p.y = q.y; p.z = q.z;
        p.radius = std::max(p.radius, min_radius);
        thinned.push_back(p);
    }
    pts.swap(thinned);
}

void remove_outliers(std::vector<msgs::CloudPoint>& pts, const MergeOptions& opt) {
    if (opt.outlier == OutlierFilter::kNone || pts.size() < 4) return;
    pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
    in->resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) (*in)[i] = pcl::PointXYZ(pts[i].x, pts[i].y, pts[i].z);
    pcl::Indices keep;
    if (opt.outlier == OutlierFilter::kStatistical) {
        pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;  // FLANN k-d tree inside
        sor.setInputCloud(in);
        sor.setMeanK(opt.sor_mean_k);
        sor.setStddevMulThresh(opt.sor_stddev_mul);
        sor.filter(keep);
    } else {
        pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
        ror.setInputCloud(in);
        ror.setRadiusSearch(opt.ror_radius_m);
        ror.setMinNeighborsInRadius(opt.ror_min_neighbors);
        ror.filter(keep);
    }
    std::vector<msgs::CloudPoint> kept;
    kept.reserve(keep.size());
    for (auto i : keep) kept.push_back(pts[size_t(i)]);
    pts.swap(kept);
}

}  // namespace

float border_depth(const CameraFrame& f) {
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

void merge(std::span<const CameraFrame> frames, const MergeOptions& opt,
           std::vector<msgs::CloudPoint>& out, MergeStats& stats) {
    stats = MergeStats{};
    out.clear();
    auto t0 = std::chrono::steady_clock::now();
    const int stride = std::max(opt.pixel_stride, 1);
    for (const CameraFrame& f : frames) {
        Pose pose;
        std::copy(f.info.world_from_camera, f.info.world_from_camera + 16, pose.m);
        for (int v = 0; v < f.height; v += stride)
            for (int u = 0; u < f.width; u += stride) {
                if (!fg_at(f, u, v)) continue;
                float z = depth_at(f, u, v);
                if (!depth_ok(f, z)) continue;
                out.push_back(make_point(f, pose, u, v, z, float(stride), opt, 0));
            }
    }
    stats.lifted = uint32_t(out.size());
    stats.lift_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    voxel_thin(out, opt.voxel_leaf_m);
    stats.after_voxel = uint32_t(out.size());
    stats.voxel_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    remove_outliers(out, opt);
    stats.after_outlier = uint32_t(out.size());
    stats.outlier_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    if (opt.expand) {
        std::vector<msgs::CloudPoint> extra;
        const int es = std::max(opt.expand_stride, 1);
        for (const CameraFrame& f : frames) {
            float d_bor = border_depth(f);
            if (f.camera_index < 4) stats.d_bor_m[f.camera_index] = d_bor;
            if (d_bor <= 0.0f) continue;
            image::ImageF mask(f.width, f.height, 0.0f);
            for (int v = 0; v < f.height; ++v)
                for (int u = 0; u < f.width; ++u) mask.at(u, v) = fg_at(f, u, v) ? 1.0f : 0.0f;
            std::vector<image::ImageF> rho_g = image::build_weight_pyramid(mask, opt.expand_levels);
            const int top = int(rho_g.size()) - 1;
            Pose pose;
            std::copy(f.info.world_from_camera, f.info.world_from_camera + 16, pose.m);
            for (int v = es / 2; v < f.height; v += es)
                for (int u = es / 2; u < f.width; u += es) {
                    float w = image::sample_layer(rho_g[size_t(top)], top, u + 0.5f, v + 0.5f);
                    if (!(w > 1e-4f && w < 1.0f - 1e-4f)) continue;
                    // Pixels already in the cloud keep their measured depth.
                    if (fg_at(f, u, v) && depth_ok(f, depth_at(f, u, v))) continue;
                    extra.push_back(make_point(f, pose, u, v, d_bor, float(es), opt, 1));
                }
        }
        voxel_thin(extra, opt.voxel_leaf_m);
        stats.expanded = uint32_t(extra.size());
        out.insert(out.end(), extra.begin(), extra.end());
    }
    stats.expand_ms = ms_since(t0);

    if (opt.max_points > 0 && out.size() > opt.max_points) {
        // Even subsampling over the whole cloud; the survivors' discs grow to cover the gaps.
        const double step = double(out.size()) / double(opt.max_points);
        const float grow = float(std::sqrt(step));
        std::vector<msgs::CloudPoint> kept;
        kept.reserve(opt.max_points);
        for (uint32_t i = 0; i < opt.max_points; ++i) {
            msgs::CloudPoint p = out[size_t(double(i) * step)];
            p.radius *= grow;
            kept.push_back(p);
        }
        stats.budget_dropped = uint32_t(out.size() - kept.size());
        out.swap(kept);
    }
    stats.output = uint32_t(out.size());
}

}  // namespace holo::merger
