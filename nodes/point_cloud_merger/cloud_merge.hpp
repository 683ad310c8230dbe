#pragma once
// The merger's kernel: lifts each camera's filtered foreground to the MR world frame, thins and
// cleans it with PCL, and expands omega_i as paper Section 3.3 does: pixels whose weight in the top
// layer of the blurred mask pyramid rho_g lies strictly between 0 and 1 are added at depth d_bor,
// the mean depth of the mask's edge pixels. Pure: no rings, no logging, no YAML. PCL stays inside
// cloud_merge.cpp.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"

namespace holo::merger {

/// One camera's foreground frame as the kernel reads it (rows `*_step` bytes apart).
struct CameraFrame {
    msgs::CameraInfo info{};
    uint8_t camera_index = 0;
    int width = 0, height = 0;
    const uint8_t* color = nullptr;  ///< rgb8
    size_t color_step = 0;
    const float* depth = nullptr;    ///< metres, 0 = invalid
    size_t depth_step = 0;
    const uint8_t* mask = nullptr;   ///< 0 background, > 0 foreground
    size_t mask_step = 0;
};

enum class OutlierFilter { kNone, kStatistical, kRadius };

struct MergeOptions {
    float voxel_leaf_m = 0.01f;          ///< pcl::VoxelGrid leaf; 0 = no thinning
    OutlierFilter outlier = OutlierFilter::kStatistical;
    int sor_mean_k = 8;                  ///< StatisticalOutlierRemoval: neighbours
    float sor_stddev_mul = 1.5f;         ///< StatisticalOutlierRemoval: threshold in std devs
    float ror_radius_m = 0.03f;          ///< RadiusOutlierRemoval: radius
    int ror_min_neighbors = 3;           ///< RadiusOutlierRemoval: neighbours within it
    uint32_t max_points = 80000;         ///< point budget of the published cloud
    int pixel_stride = 1;                ///< lift every n-th pixel in u and v
    bool expand = true;                  ///< the d_bor expansion of Section 3.3
    int expand_levels = 6;               ///< layers of rho_g (must equal the tracer's `levels`)
    int expand_stride = 2;               ///< expansion samples every n-th pixel
    float radius_scale = 0.71f;          ///< disc radius = scale * pixel footprint (0.71: covers the pixel square)
};

struct MergeStats {
    uint32_t lifted = 0;        ///< measured foreground points before filtering
    uint32_t after_voxel = 0;
    uint32_t after_outlier = 0;
    uint32_t expanded = 0;      ///< points added by the expansion
    uint32_t budget_dropped = 0;
    uint32_t output = 0;
    float d_bor_m[4] = {0, 0, 0, 0};  ///< per camera (0 = no edge pixels)
    double lift_ms = 0, voxel_ms = 0, outlier_ms = 0, expand_ms = 0;
};

/// Mean depth of the mask's edge pixels (foreground with a 4-neighbour outside the mask) that
/// have valid depth; 0 when there are none.
float border_depth(const CameraFrame& f);

/// The point of pixel (u, v) of `f` at depth z along the optical axis, in the world frame; its disc
/// covers radius_px pixels (times opt.radius_scale).
msgs::CloudPoint lift_point(const CameraFrame& f, int u, int v, float z, float radius_px,
                            const MergeOptions& opt, uint8_t expanded);

/// The expansion's points before thinning: for every camera whose border_depth d_bor is > 0
/// (stored in d_bor_m[camera_index] for all of them), every expand_stride-th pixel whose weight in
/// the top layer of rho_g lies strictly between 0 and 1 and that has no measured foreground depth,
/// lifted at d_bor.
void expand_border(std::span<const CameraFrame> frames, const MergeOptions& opt,
                   std::vector<msgs::CloudPoint>& extra, float d_bor_m[4]);

/// Indices (ascending) of the points pcl::StatisticalOutlierRemoval keeps: those whose mean
/// distance to their k nearest neighbours is at most the mean of that over all points plus
/// stddev_mul standard deviations. Exact k-nearest search over a uniform grid of cells, the same
/// distances and arithmetic as PCL's FLANN k-d tree, so the same points survive.
void statistical_inliers(std::span<const msgs::CloudPoint> pts, int k, float stddev_mul,
                         std::vector<uint32_t>& keep);
/// per_point: each point's search on its own instead of the points of a cell together from the
/// block of cells around it (the same result; bench_merger's baseline for the batched search).
void statistical_inliers(std::span<const msgs::CloudPoint> pts, int k, float stddev_mul,
                         std::vector<uint32_t>& keep, bool per_point);
/// The same through PCL itself (the reference the test and bench_merger compare with).
void statistical_inliers_pcl(std::span<const msgs::CloudPoint> pts, int k, float stddev_mul,
                             std::vector<uint32_t>& keep);

/// Merges the cameras into `out` (world frame). Points keep their source camera and pixel.
void merge(std::span<const CameraFrame> frames, const MergeOptions& opt,
           std::vector<msgs::CloudPoint>& out, MergeStats& stats);

}  // namespace holo::merger
