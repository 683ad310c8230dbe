#pragma once
// The ZED2 / ZED2i RGBD backend: discovery by serial, factory calibration, V4L2 capture,
// rectification and CPU stereo depth, writing msgs::RgbdFrame straight into a ring slot.
//
// How a camera driver uses it (one call per frame, from its spin_once):
//
//     holo::zed2::Zed2BackendConfig cfg;            // serial, resolution, fps, matcher, pose...
//     auto backend = std::make_unique<holo::zed2::Zed2Backend>(cfg);
//     if (auto r = backend->open(); !r) { /* start-up failure: report r.error().message */ }
//     size_t bytes = backend->frame_bytes();        // slot size for ring::Writer
//     ...
//     auto slot = writer.acquire();                 // span<std::byte> of >= frame_bytes()
//     auto out = backend->grab(slot, std::chrono::milliseconds(100));
//     if (out.status == holo::zed2::FrameStatus::kFrame) writer.commit(out.bytes);
//     else if (!out.message.empty()) holo::log::warn_throttled(throttle, "{}", out.message);
//
// Run-time failures never throw or abort: an unplugged camera turns grab() into kReconnecting
// (re-discovery by serial with exponential backoff, so a camera replugged into another port and
// given another /dev/videoN is found again); a corrupt frame is kDropped and counted.

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "msgs/camera.hpp"
#include "shared/core/result.hpp"
#include "shared/zed2/calibration.hpp"
#include "shared/zed2/frame_source.hpp"
#include "shared/zed2/stereo.hpp"

namespace holo::zed2 {

enum class FrameStatus {
    kFrame,          ///< a frame was written; commit `bytes`
    kNoFrame,        ///< nothing within the timeout (camera still streaming)
    kReconnecting,   ///< camera lost; retrying with backoff (message says why, once per loss)
    kDropped,        ///< a frame arrived but was unusable (counted)
};

struct FrameOutcome {
    FrameStatus status = FrameStatus::kNoFrame;
    size_t bytes = 0;        ///< bytes written into the slot when kFrame
    std::string message;     ///< for a throttled log line; empty when there is nothing to say
};

/// A source of RGBD frames for the camera driver. Thread-safety: one thread at a time.
class RgbdBackend {
public:
    virtual ~RgbdBackend() = default;
    /// Finds and starts the device. Errors are final for this configuration (the message says
    /// what to fix): no camera, unknown serial, missing calibration, permission, busy.
    virtual Result<void> open() = 0;
    /// Calibration of the frames grab() writes; valid after open().
    virtual msgs::CameraInfo camera_info() const = 0;
    /// Bytes of one RgbdFrame message (the ring's slot size); valid after open().
    virtual size_t frame_bytes() const = 0;
    /// Waits up to `timeout` for a frame and writes it into `slot` (>= frame_bytes()).
    virtual FrameOutcome grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) = 0;
};

struct Zed2BackendConfig {
    std::string serial;                       ///< "" = the only camera present
    Resolution resolution = Resolution::kHD;  ///< per-eye capture resolution
    int fps = 30;
    double depth_scale = 0.5;                 ///< output (colour and depth) = eye size * scale
    /// matcher.num_disparities 0 (the default here) = derived from near_m: the disparity of a
    /// point at near_m at the processing scale, rounded up to 16 (HD: 64 at 0.5, 128 at 1.0).
    MatcherParams matcher = {Matcher::kSgbm, 0};
    double near_m = 0.5;                      ///< closest depth the matcher searches when automatic
    std::string calibration_file;             ///< "" = SN<serial>.conf from calibration_dirs
    std::vector<std::string> calibration_dirs = default_calibration_dirs();
    std::string sysfs_root = "/sys";
    std::string camera_id = "cam0";
    uint32_t camera_index = 0;
    std::array<double, 16> world_from_camera{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    float min_depth_m = 0.2f;
    float max_depth_m = 20.0f;
    std::chrono::milliseconds backoff_initial{250};
    std::chrono::milliseconds backoff_max{5000};
};

/// Counters for the node's status line.
struct Zed2Stats {
    uint64_t frames = 0;
    uint64_t dropped = 0;
    uint64_t timeouts = 0;
    uint64_t disconnects = 0;
    uint64_t reconnect_attempts = 0;
};

class Zed2Backend final : public RgbdBackend {
public:
    using SourceFactory = std::function<Result<std::unique_ptr<StereoFrameSource>>()>;

    /// Real hardware: libusb discovery, sysfs V4L2 mapping, V4L2 capture.
    explicit Zed2Backend(Zed2BackendConfig cfg);
    /// Injected source and calibration (tests, replays): `factory` is called at open() and on
    /// every reconnect attempt.
    Zed2Backend(Zed2BackendConfig cfg, StereoCalibration calib, SourceFactory factory);
    ~Zed2Backend() override;

    Result<void> open() override;
    msgs::CameraInfo camera_info() const override { return info_; }
    size_t frame_bytes() const override;
    FrameOutcome grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) override;

    const Zed2Stats& stats() const { return stats_; }
    /// Serial of the camera in use (after open()).
    const std::string& serial() const { return serial_; }
    /// The matcher actually used (num_disparities resolved), after open().
    const MatcherParams& matcher() const;

private:
    Result<void> setup_processing(const StereoCalibration& calib);
    Result<std::unique_ptr<StereoFrameSource>> make_source();
    FrameOutcome try_reconnect(std::chrono::milliseconds timeout);
    FrameOutcome process(const RawStereoFrame& raw, std::span<std::byte> slot);

    Zed2BackendConfig cfg_;
    SourceFactory factory_;
    bool injected_calibration_ = false;
    StereoCalibration calib_;
    std::string serial_;
    std::unique_ptr<StereoFrameSource> source_;
    std::unique_ptr<StereoRectifier> rectifier_;
    std::unique_ptr<DisparityEstimator> disparity_;
    msgs::CameraInfo info_{};
    CaptureMode mode_;
    Zed2Stats stats_;
    uint64_t seq_ = 0;
    bool restart_pending_ = false;
    std::chrono::steady_clock::time_point next_attempt_{};
    std::chrono::milliseconds backoff_{0};
    // Scratch images reused across frames (no allocation per frame after the first).
    cv::Mat bgr_, left_rect_, right_rect_, left_grey_, right_grey_, disparity_px_;
};

}  // namespace holo::zed2
