#pragma once
// One synthetic RGBD camera of an exhibit: renders frame k (time k / timeline.frame_rate_hz) with
// the sensor model, the static background frame gamma_s, and ground-truth depth. Used by the
// camera_driver's synthetic backend and by `holo scene render`. Also reads/writes the pre-rendered
// frame cache (a directory of PNG colour + EXR depth per camera and frame).
// Thread-safety: one SyntheticCamera per thread (render moves the actors of its own RayScene).

#include <filesystem>
#include <memory>

#include <opencv2/core.hpp>

#include "shared/scene/ray_scene.hpp"
#include "shared/synth/renderer.hpp"
#include "shared/synth/sensor_model.hpp"

namespace holo::synth {

struct CameraFrame {
    cv::Mat rgb8;        ///< CV_8UC3 sRGB, RGB order (sensor colour)
    cv::Mat depth;       ///< CV_32FC1 metres, 0 invalid (sensor depth)
    cv::Mat gt_depth;    ///< CV_32FC1 ideal z-depth, 0 where nothing is hit (not range clipped)
    cv::Mat radiance;    ///< CV_32FC3 ideal linear radiance of the scene (before the exposure gain)
    float exposure_gain = 1.0f;  ///< the camera's gain for this frame (sensor.exposure_steps)
    SensorStats stats;
};

class SyntheticCamera {
public:
    /// The exhibit must outlive the camera. threads 0 = all cores.
    static Result<std::unique_ptr<SyntheticCamera>> create(const scene::Exhibit& ex, int camera_index, int threads = 1);

    /// Frame k at t = k / timeline.frame_rate_hz (actors with loop wrap around), colour at the
    /// camera's exposure gain at t (sensor.exposure_steps).
    void render(uint64_t frame_index, CameraFrame& out);
    /// The static background frame gamma_s (no actors). `frame_index` numbers background frames
    /// (their sensor noise comes from frame kBackgroundNoiseBase + frame_index, apart from the
    /// sequence's frames). gamma_s is captured before the sequence: always gain 1.
    void render_background(CameraFrame& out, uint64_t frame_index = 0);
    static constexpr uint64_t kBackgroundNoiseBase = uint64_t{1} << 40;
    const msgs::CameraInfo& info() const { return info_; }
    int index() const { return index_; }

private:
    SyntheticCamera(const scene::Exhibit& ex, int index) : ex_(ex), index_(index) {}
    void finish(uint64_t frame_index, float gain, RgbdImage& img, CameraFrame& out);
    const scene::Exhibit& ex_;
    int index_;
    int threads_ = 1;
    msgs::CameraInfo info_{};
    std::unique_ptr<scene::RayScene> live_, static_;
};

/// Frame-cache layout: dir/cam<k>/color_<index:05>.png and depth_<index:05>.exr; the background
/// frame uses the name "background" instead of the index.
std::filesystem::path cache_color_path(const std::filesystem::path& dir, int camera, int64_t index);
std::filesystem::path cache_depth_path(const std::filesystem::path& dir, int camera, int64_t index);
inline constexpr int64_t kBackgroundIndex = -1;
Result<void> write_cached_frame(const std::filesystem::path& dir, int camera, int64_t index, const cv::Mat& rgb8,
                                const cv::Mat& depth);
Result<void> read_cached_frame(const std::filesystem::path& dir, int camera, int64_t index, cv::Mat& rgb8,
                               cv::Mat& depth);

}  // namespace holo::synth
