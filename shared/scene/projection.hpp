#pragma once
// Projection conventions shared by the renderer, the panorama and every consumer of theta.exr.
//
// Pinhole (msgs::CameraInfo): camera frame x right, y down, z forward; pixel (u, v) covers
// [u, u+1) x [v, v+1) and its centre is (u + 0.5, v + 0.5); x_img = fx * X/Z + cx.
//
// Equirectangular panorama of W x H pixels, centred at the panoramic camera position, axes of the
// MR world frame (no rotation):
//   phi   = atan2(d.y, d.x)            longitude, 0 along +x, increasing towards +y
//   theta = acos(d.z)                  colatitude, 0 straight up
//   u     = W * (0.5 - phi / (2 pi))   so +x is the image centre column and +y lies left of it
//                                      (the view from inside is not mirrored)
//   v     = H * theta / pi             row 0 = up (zenith), row H-1 = down (nadir)
// Pixel (i, j) has its centre at (i + 0.5, j + 0.5).

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "msgs/camera.hpp"

namespace holo::scene {

inline constexpr double kPiD = 3.14159265358979323846;

/// Unit world direction of panorama image point (u, v) (continuous coordinates, pixel centres at +0.5).
inline glm::dvec3 equirect_direction(double u, double v, int width, int height) {
    double phi = (0.5 - u / width) * 2.0 * kPiD;
    double theta = v / height * kPiD;
    double s = std::sin(theta);
    return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}

/// Continuous image point (u, v) of a world direction (need not be unit).
inline glm::dvec2 equirect_pixel(const glm::dvec3& d, int width, int height) {
    double len = glm::length(d);
    double phi = std::atan2(d.y, d.x);
    double theta = std::acos(std::clamp(d.z / len, -1.0, 1.0));
    double u = width * (0.5 - phi / (2.0 * kPiD));
    if (u >= width) u -= width;
    if (u < 0) u += width;
    return {u, height * theta / kPiD};
}

/// Camera-frame ray direction (not normalised, z = 1) through continuous image point (u, v).
inline glm::dvec3 pinhole_ray(const msgs::CameraInfo& c, double u, double v) {
    return {(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0};
}

/// Continuous image point of a camera-frame point with z > 0.
inline glm::dvec2 pinhole_project(const msgs::CameraInfo& c, const glm::dvec3& p_cam) {
    return {c.fx * p_cam.x / p_cam.z + c.cx, c.fy * p_cam.y / p_cam.z + c.cy};
}

/// Column-major 4x4 of a CameraInfo as a glm matrix.
inline glm::dmat4 world_from_camera_d(const msgs::CameraInfo& c) {
    glm::dmat4 m;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) m[col][row] = c.world_from_camera[col * 4 + row];
    return m;
}

/// World point seen at pixel point (u, v) with z-depth `depth_m` (metres along the optical axis).
inline glm::dvec3 back_project(const msgs::CameraInfo& c, double u, double v, double depth_m) {
    glm::dvec3 p = pinhole_ray(c, u, v) * depth_m;
    return glm::dvec3(world_from_camera_d(c) * glm::dvec4(p, 1.0));
}

}  // namespace holo::scene
