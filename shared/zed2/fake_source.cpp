#include "shared/zed2/fake_source.hpp"

#include <time.h>

#include "shared/zed2/stereo.hpp"

namespace holo::zed2 {

FakeStereoSource::FakeStereoSource(std::vector<std::pair<cv::Mat, cv::Mat>> pairs, FakeScript script)
    : script_(script) {
    for (auto& [l, r] : pairs) {
        cv::Mat sbs;
        cv::hconcat(l, r, sbs);
        cv::Mat yuyv;
        bgr_to_yuyv(sbs, yuyv);
        frames_.push_back(yuyv);
    }
}

Result<void> FakeStereoSource::start(const CaptureMode& mode) {
    ++start_calls_;
    if (start_calls_ <= script_.busy_starts)
        return make_error("fake: device busy (another process is using the camera)");
    if (frames_.empty()) return make_error("fake: no frames to replay");
    if (mode.width != frames_[0].cols || mode.height != frames_[0].rows)
        return make_error("fake: asked for {}x{}, frames are {}x{}", mode.width, mode.height,
                          frames_[0].cols, frames_[0].rows);
    mode_ = mode;
    streaming_ = true;
    return ok();
}

GrabResult FakeStereoSource::grab(std::chrono::milliseconds) {
    GrabResult r;
    if (!streaming_) {
        r.status = GrabStatus::kError;
        r.error = "fake: not streaming";
        return r;
    }
    ++grabs_;
    if (script_.timeout_every > 0 && grabs_ % script_.timeout_every == 0) {
        r.status = GrabStatus::kTimeout;
        return r;
    }
    if (script_.disconnect_after >= 0 && delivered_ >= static_cast<uint64_t>(script_.disconnect_after)) {
        streaming_ = false;
        script_.disconnect_after = -1;  // the next start() "replugs" the camera
        r.status = GrabStatus::kDisconnected;
        r.error = "fake: device unplugged";
        return r;
    }
    const cv::Mat& f = frames_[delivered_ % frames_.size()];
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    r.status = GrabStatus::kOk;
    r.frame.data = {reinterpret_cast<const std::byte*>(f.data), f.step[0] * static_cast<size_t>(f.rows)};
    r.frame.width = f.cols;
    r.frame.height = f.rows;
    r.frame.step = static_cast<int>(f.step[0]);
    r.frame.sequence = delivered_++;
    r.frame.stamp_ns = static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
    return r;
}

}  // namespace holo::zed2
