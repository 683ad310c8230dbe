#include "shared/synth/synthetic_camera.hpp"

#include <fmt/format.h>

#include "shared/synth/image_io.hpp"

namespace holo::synth {

Result<std::unique_ptr<SyntheticCamera>> SyntheticCamera::create(const scene::Exhibit& ex, int camera_index,
                                                                 int threads) {
    if (camera_index < 0 || camera_index >= scene::kSideCount)
        return make_error("camera index {} out of range [0, 3]", camera_index);
    std::unique_ptr<SyntheticCamera> cam(new SyntheticCamera(ex, camera_index));
    cam->threads_ = threads;
    cam->info_ = ex.camera_info(camera_index);
    auto live = camera_scene(ex);
    if (!live) return live.error();
    auto stat = background_scene(ex);
    if (!stat) return stat.error();
    cam->live_ = std::move(live.value());
    cam->static_ = std::move(stat.value());
    return cam;
}

void SyntheticCamera::finish(uint64_t frame_index, float gain, RgbdImage& img, CameraFrame& out) {
    out.radiance = img.radiance;
    out.gt_depth = img.depth;
    out.exposure_gain = gain;
    apply_sensor_model(ex_.sensor, info_, index_, frame_index, img.radiance, img.depth, out.rgb8, out.depth,
                       &out.stats, gain);
}

void SyntheticCamera::render(uint64_t frame_index, CameraFrame& out) {
    const double t = ex_.timeline.frame_time(static_cast<int>(frame_index));
    live_->set_time(t);
    RgbdImage img;
    render_camera(*live_, info_, img, 1, threads_);
    finish(frame_index, ex_.sensor.exposure_gain(index_, t), img, out);
}

void SyntheticCamera::render_background(CameraFrame& out, uint64_t frame_index) {
    RgbdImage img;
    render_camera(*static_, info_, img, 1, threads_);
    // Background frames draw sensor noise from their own range of frame numbers, so gamma_s and
    // sequence frame 0 do not share one noise pattern (a real camera never repeats its noise).
    finish(kBackgroundNoiseBase + frame_index, 1.0f, img, out);
}

namespace {
std::string index_name(int64_t index) {
    return index == kBackgroundIndex ? std::string("background") : fmt::format("{:05d}", index);
}
}  // namespace

std::filesystem::path cache_color_path(const std::filesystem::path& dir, int camera, int64_t index) {
    return dir / fmt::format("cam{}", camera) / ("color_" + index_name(index) + ".png");
}

std::filesystem::path cache_depth_path(const std::filesystem::path& dir, int camera, int64_t index) {
    return dir / fmt::format("cam{}", camera) / ("depth_" + index_name(index) + ".exr");
}

Result<void> write_cached_frame(const std::filesystem::path& dir, int camera, int64_t index, const cv::Mat& rgb8,
                                const cv::Mat& depth) {
    std::error_code ec;
    std::filesystem::create_directories(cache_color_path(dir, camera, index).parent_path(), ec);
    if (ec) return make_error("{}: cannot create directory: {}", dir.string(), ec.message());
    if (auto r = write_png(cache_color_path(dir, camera, index), rgb8); !r) return r;
    return write_exr(cache_depth_path(dir, camera, index), depth);
}

Result<void> read_cached_frame(const std::filesystem::path& dir, int camera, int64_t index, cv::Mat& rgb8,
                               cv::Mat& depth) {
    auto c = read_png(cache_color_path(dir, camera, index));
    if (!c) return c.error();
    auto d = read_exr(cache_depth_path(dir, camera, index));
    if (!d) return d.error();
    rgb8 = c.value();
    depth = d.value();
    if (depth.channels() != 1 || depth.size() != rgb8.size())
        return make_error("{}: depth does not match colour", cache_depth_path(dir, camera, index).string());
    return ok();
}

}  // namespace holo::synth
