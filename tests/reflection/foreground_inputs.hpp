// The reflection tracer's inputs built in-process from camera images, masks and depths, the way
// the graph builds them (merger kernel -> omega_i; per camera rho_gamma / rho_g; the disc grid):
// used by reflection_ideal_test.cpp (exact inputs) and reflection_ablation.cpp (the front end
// replayed stage by stage), so the two feed the tracer identically.
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "msgs/point_cloud.hpp"
#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "nodes/reflection_tracer/tracer.hpp"

namespace holo::test {

/// One camera's frame for merger::merge: 8-bit sRGB colour, float depth (m), 8-bit mask.
inline merger::CameraFrame camera_frame(const msgs::CameraInfo& info, int camera, const cv::Mat& srgb,
                                        const cv::Mat& depth, const cv::Mat& mask) {
    merger::CameraFrame f;
    f.info = info;
    f.camera_index = uint8_t(camera);
    f.width = int(info.width);
    f.height = int(info.height);
    f.color = srgb.data;
    f.color_step = srgb.step;
    f.depth = reinterpret_cast<const float*>(depth.data);
    f.depth_step = depth.step;
    f.mask = mask.data;
    f.mask_step = mask.step;
    return f;
}

/// Camera `camera` of the tracer's foreground: its pose and intrinsics from `info`, and the
/// pyramids rho_gamma / rho_g (`levels` layers) of its linearised colour and 0/1 mask. With
/// `colour_in_mask_only` the colour outside the mask is left black.
inline void add_camera(rt::Foreground& fg, int camera, const msgs::CameraInfo& info, const cv::Mat& srgb,
                       const cv::Mat& mask, bool colour_in_mask_only, int levels = 6) {
    rt::FgCamera& cam = fg.cameras[size_t(camera)];
    cam.present = true;
    glm::mat4 w;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) w[col][row] = float(info.world_from_camera[col * 4 + row]);
    cam.camera_from_world = glm::inverse(w);
    cam.fx = float(info.fx);
    cam.fy = float(info.fy);
    cam.cx = float(info.cx);
    cam.cy = float(info.cy);
    cam.width = int(info.width);
    cam.height = int(info.height);
    rt::Image3 colour(cam.width, cam.height);
    rt::ImageF m(cam.width, cam.height);
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const uint8_t* p = srgb.ptr<uint8_t>(y) + 3 * x;
            const bool on = mask.at<uint8_t>(y, x) != 0;
            m.at(x, y) = on ? 1.0f : 0.0f;
            if (on || !colour_in_mask_only)
                colour.at(x, y) =
                    glm::vec3(rt::srgb_to_linear(p[0]), rt::srgb_to_linear(p[1]), rt::srgb_to_linear(p[2]));
        }
    rt::build_foreground_pyramid(colour, m, levels, cam.pyramid);
}

/// The merged cloud as the tracer's discs and their sources (camera, linear colour).
inline void add_cloud(rt::Foreground& fg, const std::vector<msgs::CloudPoint>& pts) {
    for (const msgs::CloudPoint& p : pts) {
        fg.discs.push_back({{p.x, p.y, p.z}, p.radius});
        fg.sources.push_back(
            {p.camera, glm::vec3(rt::srgb_to_linear(p.r), rt::srgb_to_linear(p.g), rt::srgb_to_linear(p.b))});
    }
}

}  // namespace holo::test
