#pragma once
// Ideal renders of an exhibit's radiance (every non-virtual surface is an emitter, so one ray per
// sample is the whole light transport): pinhole RGBD frames and the equirectangular panorama.
// The RGBD cameras and the panorama never see the virtual object (it is virtual): build their
// RayScene with SceneContents{.object = false} (camera_scene / background_scene below).
// Thread-safety: the functions are reentrant; the RayScene must not change (set_time) meanwhile.

#include <memory>

#include <opencv2/core.hpp>

#include "msgs/camera.hpp"
#include "shared/scene/ray_scene.hpp"

namespace holo::synth {

/// An ideal RGBD render: radiance CV_32FC3 (linear, RGB), depth CV_32FC1 (z along the optical axis,
/// metres, 0 where nothing is hit; no range clipping), kind CV_8UC1 (scene::HitKind per pixel).
struct RgbdImage {
    cv::Mat radiance;
    cv::Mat depth;
    cv::Mat kind;
};

/// Renders camera `info` at pixel centres; colour is averaged over ss x ss samples per pixel
/// (depth and kind come from the centre sample). threads 0 = all cores.
void render_camera(const scene::RayScene& scene, const msgs::CameraInfo& info, RgbdImage& out, int ss = 1,
                   int threads = 0);

/// Renders the equirectangular panorama (conventions: shared/scene/projection.hpp) at `position`,
/// ss x ss samples per pixel, CV_32FC3 linear radiance.
cv::Mat render_panorama(const scene::RayScene& scene, const glm::vec3& position, int width, int height, int ss = 2,
                        int threads = 0);

/// Scene the RGBD cameras see at run time: background + actors (no virtual object).
Result<std::unique_ptr<scene::RayScene>> camera_scene(const scene::Exhibit& ex);
/// Static background only (gamma_s and theta): no actors, no virtual object.
Result<std::unique_ptr<scene::RayScene>> background_scene(const scene::Exhibit& ex);

}  // namespace holo::synth
