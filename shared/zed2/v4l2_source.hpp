#pragma once
// StereoFrameSource over V4L2 memory-mapped streaming (VIDIOC_REQBUFS / QBUF / DQBUF).

#include <string>
#include <vector>

#include "shared/zed2/frame_source.hpp"

namespace holo::zed2 {

class V4l2Source final : public StereoFrameSource {
public:
    /// `device` is a node such as "/dev/video0"; nothing is opened until start().
    explicit V4l2Source(std::string device, int buffer_count = 4);
    ~V4l2Source() override;
    V4l2Source(const V4l2Source&) = delete;
    V4l2Source& operator=(const V4l2Source&) = delete;

    /// Errors name the device and the cause: missing node, permission (video group / udev rule),
    /// busy (another process streams), not a capture device, YUYV at the mode not supported.
    Result<void> start(const CaptureMode& mode) override;
    GrabResult grab(std::chrono::milliseconds timeout) override;
    void stop() override;
    CaptureMode mode() const override { return mode_; }
    std::string describe() const override { return "v4l2 " + device_; }

private:
    struct Buffer {
        void* start = nullptr;
        size_t length = 0;
    };
    void release();

    std::string device_;
    int buffer_count_;
    int fd_ = -1;
    CaptureMode mode_;
    int step_ = 0;
    std::vector<Buffer> buffers_;
    int queued_out_ = -1;   ///< index of the buffer handed out by the last grab, requeued next grab
    bool streaming_ = false;
};

}  // namespace holo::zed2
