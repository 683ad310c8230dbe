#pragma once
// The merged foreground point cloud omega_i in the MR world frame (paper Sections 3.2, 3.3).

#include "msgs/camera.hpp"

namespace holo::msgs {

/// One point. Keeps its source camera and pixel so radiance can be looked up in that camera's
/// blurred pyramid rho_gamma instead of being carried per point.
struct CloudPoint {
    float x, y, z;        ///< metres, MR world frame
    float radius;         ///< metres: the disc a point stands for (pixel footprint at its depth)
    uint8_t r, g, b;      ///< sRGB colour of the source pixel
    uint8_t camera;       ///< source camera index 0..3
    uint16_t u, v;        ///< source pixel
    uint8_t expanded;     ///< 1 when added by the d_bor expansion (paper 3.3), 0 for measured depth
    uint8_t reserved[3];
};
static_assert(sizeof(CloudPoint) == 28);

/// The point cloud, with the calibration of the cameras it came from.
struct PointCloud {
    static constexpr std::string_view kTypeName = "holo/PointCloud";
    static constexpr uint32_t kVersion = 1;
    Header header;                 ///< frame_id "world"
    CameraInfo cameras[4];         ///< calibration of each source camera (width 0 = camera absent)
    uint64_t source_seq[4];        ///< seq of the ForegroundFrame each camera contributed (UINT64_MAX = missing)
    uint32_t count;                ///< points that follow
    uint32_t camera_mask;          ///< bit c set when camera c contributed to this cloud
    float bounds_min[3];           ///< axis-aligned bounds of the points, metres (empty cloud: min > max)
    float bounds_max[3];
    uint64_t points_offset;        ///< bytes from message start to CloudPoint[count]
};
static_assert(sizeof(PointCloud) == 48 + 232 * 4 + 32 + 8 + 24 + 8);

inline CloudPoint* cloud_points(void* base, const PointCloud& m) {
    return reinterpret_cast<CloudPoint*>(static_cast<std::byte*>(base) + m.points_offset);
}
inline const CloudPoint* cloud_points(const void* base, const PointCloud& m) {
    return reinterpret_cast<const CloudPoint*>(static_cast<const std::byte*>(base) + m.points_offset);
}
size_t point_cloud_size(uint32_t count);

}  // namespace holo::msgs
