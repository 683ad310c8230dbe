#pragma once
// A StereoFrameSource that replays stereo image pairs as side-by-side YUYV, with scripted faults
// (unplug after N frames, busy on the first K starts) to exercise the streaming and retry paths.

#include <vector>

#include <opencv2/core.hpp>

#include "shared/zed2/frame_source.hpp"

namespace holo::zed2 {

struct FakeScript {
    int disconnect_after = -1;   ///< frames delivered before kDisconnected (-1: never)
    int busy_starts = 0;         ///< start() calls that fail with "device busy" first
    int timeout_every = 0;       ///< every n-th grab times out (0: never)
};

class FakeStereoSource final : public StereoFrameSource {
public:
    /// `pairs`: (left, right) BGR images of one eye's size each; replayed in a loop.
    FakeStereoSource(std::vector<std::pair<cv::Mat, cv::Mat>> pairs, FakeScript script = {});

    Result<void> start(const CaptureMode& mode) override;
    GrabResult grab(std::chrono::milliseconds timeout) override;
    void stop() override { streaming_ = false; }
    CaptureMode mode() const override { return mode_; }
    std::string describe() const override { return "fake stereo source"; }

    int start_calls() const { return start_calls_; }
    uint64_t delivered() const { return delivered_; }

private:
    std::vector<cv::Mat> frames_;   ///< pre-converted side-by-side YUYV
    FakeScript script_;
    CaptureMode mode_;
    bool streaming_ = false;
    int start_calls_ = 0;
    int grabs_ = 0;
    uint64_t delivered_ = 0;
};

}  // namespace holo::zed2
