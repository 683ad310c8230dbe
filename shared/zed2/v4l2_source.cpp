#include "shared/zed2/v4l2_source.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace holo::zed2 {

namespace {

int sys_open(const char* path, int flags) { return ::open(path, flags); }
int sys_close(int fd) { return ::close(fd); }
int sys_ioctl(int fd, unsigned long req, void* arg) { return ::ioctl(fd, req, arg); }
void* sys_mmap(void* addr, size_t len, int prot, int flags, int fd, long off) {
    return ::mmap(addr, len, prot, flags, fd, off);
}
int sys_munmap(void* addr, size_t len) { return ::munmap(addr, len); }
int sys_poll(int fd, short events, short* revents, int timeout_ms) {
    pollfd p{fd, events, 0};
    int r = ::poll(&p, 1, timeout_ms);
    *revents = p.revents;
    return r;
}

bool gone(int err) { return err == ENODEV || err == ENXIO || err == EIO; }

std::string fourcc(uint32_t f) {
    char s[5] = {char(f & 0xff), char((f >> 8) & 0xff), char((f >> 16) & 0xff), char((f >> 24) & 0xff), 0};
    return s;
}

}  // namespace

const V4l2Syscalls& real_v4l2_syscalls() {
    static const V4l2Syscalls s{sys_open, sys_close, sys_ioctl, sys_mmap, sys_munmap, sys_poll};
    return s;
}

V4l2Source::V4l2Source(std::string device, int buffer_count, const V4l2Syscalls& sys)
    : device_(std::move(device)), buffer_count_(buffer_count), sys_(sys) {}

int V4l2Source::xioctl(unsigned long req, void* arg) const {
    int r;
    do r = sys_.ioctl(fd_, req, arg);
    while (r == -1 && errno == EINTR);
    return r;
}

V4l2Source::~V4l2Source() { stop(); }

Result<void> V4l2Source::start(const CaptureMode& mode) {
    stop();
    fd_ = sys_.open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
        int e = errno;
        if (e == ENOENT) return make_error("{}: no such device (camera unplugged?)", device_);
        if (e == EACCES || e == EPERM)
            return make_error("{}: permission denied; add the user to the 'video' group or install "
                              "a udev rule for vendor 2b03", device_);
        if (e == EBUSY) return make_error("{}: device busy (another process is using the camera)", device_);
        return make_error("{}: open failed: {}", device_, std::strerror(e));
    }
    v4l2_capability cap{};
    if (xioctl(VIDIOC_QUERYCAP, &cap) < 0) {
        int e = errno;
        release();
        return make_error("{}: VIDIOC_QUERYCAP failed: {} (not a V4L2 device?)", device_, std::strerror(e));
    }
    uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
        release();
        return make_error("{} ({}): not a streaming video capture node (a metadata node?)", device_,
                          reinterpret_cast<const char*>(cap.card));
    }
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<uint32_t>(mode.width);
    fmt.fmt.pix.height = static_cast<uint32_t>(mode.height);
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(VIDIOC_S_FMT, &fmt) < 0) {
        int e = errno;
        release();
        if (e == EBUSY) return make_error("{}: device busy (another process is streaming)", device_);
        return make_error("{}: VIDIOC_S_FMT {}x{} YUYV failed: {}", device_, mode.width, mode.height,
                          std::strerror(e));
    }
    if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV ||
        fmt.fmt.pix.width != static_cast<uint32_t>(mode.width) ||
        fmt.fmt.pix.height != static_cast<uint32_t>(mode.height)) {
        std::string got = fmt::format("{}x{} {}", fmt.fmt.pix.width, fmt.fmt.pix.height,
                                      fourcc(fmt.fmt.pix.pixelformat));
        release();
        return make_error("{}: asked for {}x{} YUYV, driver offers {}; ZED modes are 4416x1242@15, "
                          "3840x1080@15/30, 2560x720@15/30/60, 1344x376@15/30/60/100",
                          device_, mode.width, mode.height, got);
    }
    mode_ = mode;
    step_ = static_cast<int>(fmt.fmt.pix.bytesperline);
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(mode.fps);
    if (xioctl(VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0)
        mode_.fps = static_cast<int>(parm.parm.capture.timeperframe.denominator /
                                     parm.parm.capture.timeperframe.numerator);

    v4l2_requestbuffers req{};
    req.count = static_cast<uint32_t>(buffer_count_);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_REQBUFS, &req) < 0 || req.count < 2) {
        int e = errno;
        release();
        if (e == EBUSY) return make_error("{}: device busy (another process is streaming)", device_);
        return make_error("{}: VIDIOC_REQBUFS (mmap) failed: {}", device_, std::strerror(e));
    }
    buffers_.resize(req.count);
    for (uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (xioctl(VIDIOC_QUERYBUF, &b) < 0) {
            int e = errno;
            release();
            return make_error("{}: VIDIOC_QUERYBUF failed: {}", device_, std::strerror(e));
        }
        void* p = sys_.mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
        if (p == MAP_FAILED) {
            int e = errno;
            release();
            return make_error("{}: mmap of buffer {} failed: {}", device_, i, std::strerror(e));
        }
        buffers_[i] = {p, b.length};
        if (xioctl(VIDIOC_QBUF, &b) < 0) {
            int e = errno;
            release();
            return make_error("{}: VIDIOC_QBUF failed: {}", device_, std::strerror(e));
        }
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(VIDIOC_STREAMON, &type) < 0) {
        int e = errno;
        release();
        if (e == EBUSY) return make_error("{}: device busy (another process is streaming)", device_);
        if (e == ENOSPC)
            return make_error("{}: not enough USB bandwidth for {}x{}@{} (share of the USB 3 bus?)",
                              device_, mode.width, mode.height, mode.fps);
        return make_error("{}: VIDIOC_STREAMON failed: {}", device_, std::strerror(e));
    }
    streaming_ = true;
    return ok();
}

GrabResult V4l2Source::grab(std::chrono::milliseconds timeout) {
    GrabResult r;
    if (fd_ < 0 || !streaming_) {
        r.status = GrabStatus::kError;
        r.error = device_ + ": not streaming";
        return r;
    }
    if (queued_out_ >= 0) {
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = static_cast<uint32_t>(queued_out_);
        queued_out_ = -1;
        if (xioctl(VIDIOC_QBUF, &b) < 0 && gone(errno)) {
            r.status = GrabStatus::kDisconnected;
            r.error = device_ + ": device gone";
            return r;
        }
    }
    short revents = 0;
    int pr = sys_.poll(fd_, POLLIN, &revents, static_cast<int>(timeout.count()));
    if (pr == 0) {
        r.status = GrabStatus::kTimeout;
        return r;
    }
    if (pr < 0 || (revents & (POLLERR | POLLHUP | POLLNVAL))) {
        // uvcvideo reports an unplugged camera as POLLERR and then ENODEV on DQBUF.
        r.status = GrabStatus::kDisconnected;
        r.error = device_ + ": poll error (camera unplugged?)";
        return r;
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(VIDIOC_DQBUF, &b) < 0) {
        int e = errno;
        if (e == EAGAIN) {
            r.status = GrabStatus::kTimeout;
            return r;
        }
        r.status = gone(e) ? GrabStatus::kDisconnected : GrabStatus::kError;
        r.error = fmt::format("{}: VIDIOC_DQBUF failed: {}", device_, std::strerror(e));
        return r;
    }
    queued_out_ = static_cast<int>(b.index);
    const size_t need = static_cast<size_t>(step_) * static_cast<size_t>(mode_.height);
    if ((b.flags & V4L2_BUF_FLAG_ERROR) || b.bytesused < need) {
        r.status = GrabStatus::kError;
        r.error = fmt::format("{}: short or corrupt frame ({} of {} bytes)", device_, b.bytesused, need);
        return r;
    }
    r.status = GrabStatus::kOk;
    r.frame.data = {static_cast<const std::byte*>(buffers_[b.index].start), need};
    r.frame.width = mode_.width;
    r.frame.height = mode_.height;
    r.frame.step = step_;
    r.frame.sequence = b.sequence;
    r.frame.stamp_ns = static_cast<int64_t>(b.timestamp.tv_sec) * 1000000000 +
                       static_cast<int64_t>(b.timestamp.tv_usec) * 1000;
    return r;
}

void V4l2Source::stop() {
    if (fd_ >= 0 && streaming_) {
        v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        xioctl(VIDIOC_STREAMOFF, &type);
    }
    release();
}

void V4l2Source::release() {
    for (auto& b : buffers_)
        if (b.start) sys_.munmap(b.start, b.length);
    buffers_.clear();
    if (fd_ >= 0) sys_.close(fd_);
    fd_ = -1;
    streaming_ = false;
    queued_out_ = -1;
}

}  // namespace holo::zed2
