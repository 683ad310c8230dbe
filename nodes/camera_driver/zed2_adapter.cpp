#include "nodes/camera_driver/zed2_adapter.hpp"

#ifdef HOLO_HAVE_ZED2
#include <optional>

#include <fmt/format.h>

#include "nodes/camera_driver/calibration_pose.hpp"
#include "shared/scene/scene.hpp"
#include "nodes/camera_driver/zed2_adapter_testing.hpp"
#include "shared/zed2/zed2_backend.hpp"
#endif

namespace holo::camera_driver {

#ifdef HOLO_HAVE_ZED2
namespace {

class Zed2Adapter final : public CameraBackend {
public:
    Zed2Adapter(zed2::Zed2BackendConfig cfg, Zed2Config params, std::string error,
                std::optional<zed2::StereoCalibration> rig = std::nullopt, zed2::Zed2Backend::SourceFactory factory = {})
        : cfg_(std::move(cfg)), params_(std::move(params)), error_(std::move(error)), rig_(std::move(rig)),
          factory_(std::move(factory)) {}
    Result<void> open() override {
        if (!error_.empty()) return Error{error_};
        // The pose is resolved at every open (start, retry, restart), so a new calibration file
        // takes effect with `holo node restart`.
        // The exhibit is loaded once per process (open() is retried while no camera is there).
        if (params_.calibration.empty() && !params_.exhibit.empty() && !exhibit_calibration_) {
            auto ex = scene::load_exhibit(params_.exhibit);
            if (!ex) return ex.error();
            exhibit_calibration_ = ex->calibration.string();
        }
        const std::string file = calibration_file(params_.calibration, exhibit_calibration_.value_or(""));
        auto pose = calibrated_pose(file, params_.camera_index);
        if (!pose) return pose.error();
        zed2::Zed2BackendConfig c = cfg_;
        if (*pose) c.world_from_camera = pose->value().world_from_camera;
        pose_ = describe_pose(*pose, file, params_.camera_index, "zed2.world_from_camera");
        impl_ = rig_ ? std::make_unique<zed2::Zed2Backend>(std::move(c), *rig_, factory_)
                     : std::make_unique<zed2::Zed2Backend>(std::move(c));
        auto r = impl_->open();
        if (!r) impl_.reset();
        return r;
    }
    msgs::CameraInfo camera_info() const override { return impl_ ? impl_->camera_info() : msgs::CameraInfo{}; }
    size_t frame_bytes() const override { return impl_ ? impl_->frame_bytes() : 0; }
    bool self_paced() const override { return true; }
    GrabOutcome grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) override {
        zed2::FrameOutcome o = impl_->grab(slot, timeout);
        GrabOutcome out;
        out.bytes = o.bytes;
        out.message = std::move(o.message);
        switch (o.status) {
            case zed2::FrameStatus::kFrame: out.status = GrabStatus::kFrame; break;
            case zed2::FrameStatus::kDropped: out.status = GrabStatus::kDropped; break;
            case zed2::FrameStatus::kNoFrame:
            case zed2::FrameStatus::kReconnecting: out.status = GrabStatus::kNoFrame; break;
        }
        return out;
    }
    std::string describe() const override {
        if (!impl_) return fmt::format("zed2 serial {} {}", cfg_.serial, cfg_.camera_id);
        const auto& m = impl_->matcher();
        return fmt::format("zed2 serial {} {} {} {} disparities block {}, {}",
                           impl_->serial().empty() ? cfg_.serial : impl_->serial(), cfg_.camera_id,
                           m.matcher == zed2::Matcher::kBm ? "bm" : "sgbm", m.num_disparities, m.block_size, pose_);
    }

private:
    zed2::Zed2BackendConfig cfg_;
    Zed2Config params_;
    std::string error_;
    std::string pose_;
    std::optional<std::string> exhibit_calibration_;
    std::optional<zed2::StereoCalibration> rig_;
    zed2::Zed2Backend::SourceFactory factory_;
    std::unique_ptr<zed2::Zed2Backend> impl_;
};

}  // namespace

bool zed2_available() { return true; }

namespace {
std::pair<zed2::Zed2BackendConfig, std::string> backend_config(const Zed2Config& c) {
    zed2::Zed2BackendConfig z;
    z.serial = c.serial;
    std::string error;
    auto res = zed2::parse_resolution(c.resolution);
    if (res)
        z.resolution = res.value();
    else
        error = res.error().message;
    auto matcher = zed2::parse_matcher(c.matcher);
    if (matcher)
        z.matcher.matcher = matcher.value();
    else if (error.empty())
        error = matcher.error().message;
    z.matcher.num_disparities = c.num_disparities;
    z.matcher.block_size = c.block_size;
    z.near_m = c.near_m;
    z.fps = c.fps;
    z.depth_scale = c.depth_scale;
    z.calibration_file = c.calibration_file;
    if (!c.calibration_dirs.empty()) z.calibration_dirs = c.calibration_dirs;
    z.backoff_initial = std::chrono::milliseconds(c.backoff_initial_ms);
    z.backoff_max = std::chrono::milliseconds(c.backoff_max_ms);
    z.camera_index = c.camera_index;
    z.camera_id = fmt::format("cam{}", c.camera_index);
    z.world_from_camera = c.world_from_camera;
    return {std::move(z), std::move(error)};
}
}  // namespace

std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config& c) {
    auto [z, error] = backend_config(c);
    return std::make_unique<Zed2Adapter>(std::move(z), c, std::move(error));
}

std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config& c, zed2::StereoCalibration rig,
                                                 zed2::Zed2Backend::SourceFactory factory) {
    auto [z, error] = backend_config(c);
    return std::make_unique<Zed2Adapter>(std::move(z), c, std::move(error), std::move(rig), std::move(factory));
}

#else

bool zed2_available() { return false; }
std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config&) { return nullptr; }

#endif

}  // namespace holo::camera_driver
