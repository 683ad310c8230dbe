#include "nodes/camera_driver/zed2_adapter.hpp"

#ifdef HOLO_HAVE_ZED2
#include <fmt/format.h>

#include "shared/zed2/zed2_backend.hpp"
#endif

namespace holo::camera_driver {

#ifdef HOLO_HAVE_ZED2
namespace {

class Zed2Adapter final : public CameraBackend {
public:
    Zed2Adapter(zed2::Zed2BackendConfig cfg, std::string error)
        : cfg_(cfg), error_(std::move(error)), impl_(std::make_unique<zed2::Zed2Backend>(std::move(cfg))) {}
    Result<void> open() override {
        if (!error_.empty()) return Error{error_};
        return impl_->open();
    }
    msgs::CameraInfo camera_info() const override { return impl_->camera_info(); }
    size_t frame_bytes() const override { return impl_->frame_bytes(); }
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
        return fmt::format("zed2 serial {} {}", impl_->serial().empty() ? cfg_.serial : impl_->serial(),
                           cfg_.camera_id);
    }

private:
    zed2::Zed2BackendConfig cfg_;
    std::string error_;
    std::unique_ptr<zed2::Zed2Backend> impl_;
};

}  // namespace

bool zed2_available() { return true; }

std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config& c) {
    zed2::Zed2BackendConfig z;
    z.serial = c.serial;
    std::string error;
    auto res = zed2::parse_resolution(c.resolution);
    if (res)
        z.resolution = res.value();
    else
        error = res.error().message;
    z.fps = c.fps;
    z.depth_scale = c.depth_scale;
    z.calibration_file = c.calibration_file;
    z.camera_index = c.camera_index;
    z.camera_id = fmt::format("cam{}", c.camera_index);
    z.world_from_camera = c.world_from_camera;
    return std::make_unique<Zed2Adapter>(std::move(z), std::move(error));
}

#else

bool zed2_available() { return false; }
std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config&) { return nullptr; }

#endif

}  // namespace holo::camera_driver
