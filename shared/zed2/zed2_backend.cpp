#include "shared/zed2/zed2_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

#include <fmt/ranges.h>
#include <opencv2/imgproc.hpp>

#include "shared/core/check.hpp"
#include "shared/zed2/discovery.hpp"
#include "shared/zed2/v4l2_source.hpp"

namespace holo::zed2 {

Zed2Backend::Zed2Backend(Zed2BackendConfig cfg) : cfg_(std::move(cfg)) {}

Zed2Backend::Zed2Backend(Zed2BackendConfig cfg, StereoCalibration calib, SourceFactory factory)
    : cfg_(std::move(cfg)), factory_(std::move(factory)), injected_calibration_(true),
      calib_(std::move(calib)) {}

Zed2Backend::~Zed2Backend() {
    if (source_) source_->stop();
}

const MatcherParams& Zed2Backend::matcher() const {
    HOLO_CHECK(disparity_ != nullptr, "Zed2Backend::matcher before a successful open()");
    return disparity_->params();
}

size_t Zed2Backend::frame_bytes() const { return msgs::rgbd_frame_size(info_.width, info_.height); }

Result<std::unique_ptr<StereoFrameSource>> Zed2Backend::make_source() {
    if (factory_) return factory_();
    auto cams = discover(cfg_.sysfs_root);
    if (!cams) return cams.error();
    auto cam = select_camera(*cams, cfg_.serial.empty() ? serial_ : cfg_.serial);
    if (!cam) return cam.error();
    serial_ = cam->serial;
    return std::unique_ptr<StereoFrameSource>(std::make_unique<V4l2Source>(cam->video_node));
}

Result<void> Zed2Backend::setup_processing(const StereoCalibration& calib) {
    auto rect = StereoRectifier::create(calib, cfg_.depth_scale);
    if (!rect) return rect.error();
    MatcherParams mp = cfg_.matcher;
    if (mp.num_disparities == 0) {
        if (!(cfg_.near_m > 0)) return make_error("near_m = {}: must be > 0", cfg_.near_m);
        const double d = rect->fx() * rect->baseline_m() / cfg_.near_m;
        mp.num_disparities = std::clamp(static_cast<int>(std::ceil(d / 16.0)) * 16, 16, 256);
    }
    auto disp = DisparityEstimator::create(mp);
    if (!disp) return disp.error();
    rectifier_ = std::make_unique<StereoRectifier>(std::move(*rect));
    disparity_ = std::make_unique<DisparityEstimator>(std::move(*disp));
    info_ = rectified_camera_info(*rectifier_, cfg_.min_depth_m, cfg_.max_depth_m);
    std::copy(cfg_.world_from_camera.begin(), cfg_.world_from_camera.end(), info_.world_from_camera);
    std::memset(info_.camera_id, 0, sizeof info_.camera_id);
    std::memcpy(info_.camera_id, cfg_.camera_id.data(),
                std::min(cfg_.camera_id.size(), sizeof info_.camera_id - 1));
    return ok();
}

Result<void> Zed2Backend::open() {
    const auto rates = frame_rates(cfg_.resolution);
    if (std::find(rates.begin(), rates.end(), cfg_.fps) == rates.end())
        return make_error("fps {} is not a ZED mode at {}; allowed: {}", cfg_.fps,
                          resolution_name(cfg_.resolution), fmt::join(rates, ", "));
    auto src = make_source();
    if (!src) return src.error();
    if (!injected_calibration_) {
        std::string path = cfg_.calibration_file;
        if (path.empty()) {
            auto found = find_calibration_file(serial_, cfg_.calibration_dirs);
            if (!found) return found.error();
            path = *found;
        }
        auto calib = load_calibration(path, cfg_.resolution);
        if (!calib) return calib.error();
        calib_ = *calib;
    }
    if (calib_.resolution != cfg_.resolution)
        return make_error("calibration is for {}, configured resolution is {}",
                          resolution_name(calib_.resolution), resolution_name(cfg_.resolution));
    if (auto r = setup_processing(calib_); !r) return r;
    mode_ = CaptureMode{2 * calib_.width, calib_.height, cfg_.fps};
    source_ = std::move(*src);
    if (auto r = source_->start(mode_); !r) {
        source_.reset();
        return r;
    }
    backoff_ = cfg_.backoff_initial;
    return ok();
}

FrameOutcome Zed2Backend::try_reconnect(std::chrono::milliseconds timeout) {
    FrameOutcome out{FrameStatus::kReconnecting, 0, {}};
    auto now = std::chrono::steady_clock::now();
    if (now < next_attempt_) {
        // Wait inside the caller's timeout so a reconnecting driver does not spin.
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(next_attempt_ - now, timeout));
        return out;
    }
    ++stats_.reconnect_attempts;
    auto src = make_source();
    Result<void> started = src ? (*src)->start(mode_) : Result<void>(src.error());
    if (!started) {
        out.message = fmt::format("reconnect attempt {} failed: {}; next try in {} ms",
                                  stats_.reconnect_attempts, started.error().message, backoff_.count());
        next_attempt_ = now + backoff_;
        backoff_ = std::min(backoff_ * 2, cfg_.backoff_max);
        return out;
    }
    source_ = std::move(*src);
    backoff_ = cfg_.backoff_initial;
    restart_pending_ = true;
    out.message = fmt::format("camera {} back after {} attempt(s)", source_->describe(),
                              stats_.reconnect_attempts);
    return out;
}

FrameOutcome Zed2Backend::grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) {
    HOLO_CHECK(rectifier_ != nullptr, "Zed2Backend::grab before a successful open()");
    if (!source_) return try_reconnect(timeout);
    GrabResult g = source_->grab(timeout);
    switch (g.status) {
        case GrabStatus::kOk:
            // No exception crosses this API: an OpenCV error on one frame drops that frame.
            try {
                return process(g.frame, slot);
            } catch (const cv::Exception& e) {
                ++stats_.dropped;
                return {FrameStatus::kDropped, 0, fmt::format("frame {} dropped: {}", g.frame.sequence, e.what())};
            }
        case GrabStatus::kTimeout: ++stats_.timeouts; return {FrameStatus::kNoFrame, 0, {}};
        case GrabStatus::kError: ++stats_.dropped; return {FrameStatus::kDropped, 0, g.error};
        case GrabStatus::kDisconnected: break;
    }
    ++stats_.disconnects;
    source_->stop();
    source_.reset();
    next_attempt_ = std::chrono::steady_clock::now() + backoff_;
    return {FrameStatus::kReconnecting, 0,
            fmt::format("camera lost ({}); reconnecting with backoff from {} ms", g.error, backoff_.count())};
}

FrameOutcome Zed2Backend::process(const RawStereoFrame& raw, std::span<std::byte> slot) {
    if (raw.width != mode_.width || raw.height != mode_.height || raw.data.size() <
        static_cast<size_t>(raw.step) * static_cast<size_t>(raw.height)) {
        ++stats_.dropped;
        return {FrameStatus::kDropped, 0,
                fmt::format("frame {}x{} does not match the mode {}x{}; dropped", raw.width, raw.height,
                            mode_.width, mode_.height)};
    }
    msgs::RgbdFrame head{};
    const size_t bytes = msgs::rgbd_frame_size(info_.width, info_.height, &head);
    HOLO_CHECK(slot.size() >= bytes, "slot of %zu bytes < frame of %zu bytes", slot.size(), bytes);

    cv::Mat yuyv(raw.height, raw.width, CV_8UC2, const_cast<std::byte*>(raw.data.data()),
                 static_cast<size_t>(raw.step));
    yuyv_to_bgr(yuyv, bgr_);
    const int w = raw.width / 2;
    rectifier_->rectify(bgr_(cv::Rect(0, 0, w, raw.height)), bgr_(cv::Rect(w, 0, w, raw.height)),
                        left_rect_, right_rect_);
    cv::cvtColor(left_rect_, left_grey_, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right_rect_, right_grey_, cv::COLOR_BGR2GRAY);
    disparity_->compute(left_grey_, right_grey_, disparity_px_);

    void* base = slot.data();
    cv::Mat color(static_cast<int>(info_.height), static_cast<int>(info_.width), CV_8UC3,
                  msgs::plane_row<uint8_t>(base, head.color, 0), head.color.step);
    cv::Mat depth(static_cast<int>(info_.height), static_cast<int>(info_.width), CV_32F,
                  msgs::plane_row<float>(base, head.depth, 0), head.depth.step);
    cv::cvtColor(left_rect_, color, cv::COLOR_BGR2RGB);
    // Written in place: create() inside keeps the slot's buffer (same size and type).
    disparity_to_depth(disparity_px_, rectifier_->fx(), rectifier_->baseline_m(), cfg_.min_depth_m,
                       cfg_.max_depth_m, depth);
    HOLO_CHECK(depth.data == reinterpret_cast<uchar*>(msgs::plane_row<float>(base, head.depth, 0)),
               "depth plane was reallocated");

    head.header.seq = seq_++;
    head.header.stamp_ns = raw.stamp_ns;
    msgs::set_frame_id(head.header, cfg_.camera_id);
    head.info = info_;
    head.camera_index = cfg_.camera_index;
    head.flags = restart_pending_ ? msgs::kFlagRestart : 0u;
    restart_pending_ = false;
    std::memcpy(base, &head, sizeof head);
    ++stats_.frames;
    return {FrameStatus::kFrame, bytes, {}};
}

}  // namespace holo::zed2
