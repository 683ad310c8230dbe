#pragma once
// StereoFrameSource over V4L2 memory-mapped streaming (VIDIOC_REQBUFS / QBUF / DQBUF).

#include <string>
#include <vector>

#include "shared/zed2/frame_source.hpp"

namespace holo::zed2 {

/// The system calls V4l2Source makes, so a test can stand in for the kernel driver (the real
/// ones by default). Each behaves like the call it is named after, errno included.
struct V4l2Syscalls {
    int (*open)(const char* path, int flags);
    int (*close)(int fd);
    int (*ioctl)(int fd, unsigned long request, void* arg);
    void* (*mmap)(void* addr, size_t length, int prot, int flags, int fd, long offset);
    int (*munmap)(void* addr, size_t length);
    int (*poll)(int fd, short events, short* revents, int timeout_ms);
};
const V4l2Syscalls& real_v4l2_syscalls();

class V4l2Source final : public StereoFrameSource {
public:
    /// `device` is a node such as "/dev/video0"; nothing is opened until start().
    explicit V4l2Source(std::string device, int buffer_count = 4,
                        const V4l2Syscalls& sys = real_v4l2_syscalls());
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
    int xioctl(unsigned long req, void* arg) const;

    std::string device_;
    int buffer_count_;
    const V4l2Syscalls& sys_;
    int fd_ = -1;
    CaptureMode mode_;
    int step_ = 0;
    std::vector<Buffer> buffers_;
    int queued_out_ = -1;   ///< index of the buffer handed out by the last grab, requeued next grab
    bool streaming_ = false;
};

}  // namespace holo::zed2
