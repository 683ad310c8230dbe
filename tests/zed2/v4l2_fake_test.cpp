// V4l2Source against a stand-in for the uvcvideo driver: the same ioctl / mmap / poll calls the
// kernel would answer, implemented in memory. Exercises the mmap streaming cycle (REQBUFS,
// QUERYBUF, QBUF, STREAMON, DQBUF, requeue), the mode negotiation errors, busy / permission
// errors, short frames, an unplug mid-stream, and the whole backend reconnecting over it.

#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/zed2/stereo.hpp"
#include "shared/zed2/v4l2_source.hpp"
#include "shared/zed2/zed2_backend.hpp"

namespace holo::zed2 {
namespace {

constexpr int kFd = 42;
constexpr long kCookie = 1 << 20;  // QUERYBUF offsets: index * kCookie

struct FakeDriver {
    int open_errno = 0;
    int s_fmt_errno = 0;
    bool capture = true;                  // false: a metadata-only node
    std::vector<std::pair<int, int>> modes = {{1344, 376}, {2560, 720}};
    bool unplugged = false;
    bool short_next = false;
    cv::Mat frame;                        // YUYV content every buffer gets
    // State.
    int width = 0, height = 0, fps = 0;
    bool streaming = false;
    std::vector<std::vector<uint8_t>> buffers;
    std::vector<bool> queued;
    uint32_t sequence = 0;
    int opens = 0, dqbufs = 0;
    size_t image_bytes() const { return size_t(width) * 2 * size_t(height); }
};
FakeDriver* g = nullptr;

int f_open(const char*, int) {
    if (g->open_errno) {
        errno = g->open_errno;
        return -1;
    }
    if (g->unplugged) {
        errno = ENOENT;
        return -1;
    }
    ++g->opens;
    return kFd;
}
int f_close(int) {
    g->streaming = false;
    g->buffers.clear();
    g->queued.clear();
    return 0;
}
int fail(int e) {
    errno = e;
    return -1;
}
int f_ioctl(int, unsigned long req, void* arg) {
    switch (req) {
        case VIDIOC_QUERYCAP: {
            auto* c = static_cast<v4l2_capability*>(arg);
            std::memset(c, 0, sizeof *c);
            std::strcpy(reinterpret_cast<char*>(c->card), "ZED 2");
            c->device_caps = g->capture ? (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING) : V4L2_CAP_META_CAPTURE;
            c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
            return 0;
        }
        case VIDIOC_S_FMT: {
            if (g->s_fmt_errno) return fail(g->s_fmt_errno);
            auto* f = static_cast<v4l2_format*>(arg);
            auto best = g->modes.back();
            for (auto m : g->modes)
                if (int(f->fmt.pix.width) == m.first && int(f->fmt.pix.height) == m.second) best = m;
            g->width = best.first;
            g->height = best.second;
            f->fmt.pix.width = uint32_t(best.first);
            f->fmt.pix.height = uint32_t(best.second);
            f->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
            f->fmt.pix.bytesperline = uint32_t(best.first * 2);
            f->fmt.pix.sizeimage = uint32_t(g->image_bytes());
            return 0;
        }
        case VIDIOC_S_PARM: {
            auto* p = static_cast<v4l2_streamparm*>(arg);
            g->fps = int(p->parm.capture.timeperframe.denominator);
            return 0;
        }
        case VIDIOC_REQBUFS: {
            auto* r = static_cast<v4l2_requestbuffers*>(arg);
            if (r->memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
            r->count = std::min<uint32_t>(r->count, 4);
            g->buffers.assign(r->count, std::vector<uint8_t>(g->image_bytes()));
            g->queued.assign(r->count, false);
            return 0;
        }
        case VIDIOC_QUERYBUF: {
            auto* b = static_cast<v4l2_buffer*>(arg);
            if (b->index >= g->buffers.size()) return fail(EINVAL);
            b->length = uint32_t(g->image_bytes());
            b->m.offset = uint32_t(b->index * kCookie);
            return 0;
        }
        case VIDIOC_QBUF: {
            auto* b = static_cast<v4l2_buffer*>(arg);
            if (g->unplugged) return fail(ENODEV);
            if (b->index >= g->buffers.size() || g->queued[b->index]) return fail(EINVAL);
            g->queued[b->index] = true;
            return 0;
        }
        case VIDIOC_STREAMON: g->streaming = true; return 0;
        case VIDIOC_STREAMOFF: g->streaming = false; return 0;
        case VIDIOC_DQBUF: {
            if (g->unplugged) return fail(ENODEV);
            auto* b = static_cast<v4l2_buffer*>(arg);
            for (size_t i = 0; i < g->queued.size(); ++i) {
                if (!g->queued[i]) continue;
                g->queued[i] = false;
                std::memcpy(g->buffers[i].data(), g->frame.data, std::min(g->image_bytes(), g->frame.total() * 2));
                b->index = uint32_t(i);
                b->bytesused = uint32_t(g->short_next ? g->image_bytes() / 2 : g->image_bytes());
                g->short_next = false;
                b->sequence = g->sequence++;
                b->timestamp.tv_sec = 100 + b->sequence;
                b->timestamp.tv_usec = 0;
                b->flags = 0;
                ++g->dqbufs;
                return 0;
            }
            return fail(EAGAIN);
        }
        default: return fail(ENOTTY);
    }
}
void* f_mmap(void*, size_t len, int, int, int, long off) {
    const size_t i = size_t(off / kCookie);
    if (i >= g->buffers.size() || len > g->buffers[i].size()) {
        errno = EINVAL;
        return MAP_FAILED;
    }
    return g->buffers[i].data();
}
int f_munmap(void*, size_t) { return 0; }
int f_poll(int, short, short* revents, int) {
    if (g->unplugged) {
        *revents = POLLERR;
        return 1;
    }
    for (bool q : g->queued)
        if (q && g->streaming) {
            *revents = POLLIN;
            return 1;
        }
    *revents = 0;
    return 0;
}
const V4l2Syscalls kFake{f_open, f_close, f_ioctl, f_mmap, f_munmap, f_poll};

class V4l2Fake : public ::testing::Test {
protected:
    void SetUp() override {
        g = &drv_;
        cv::Mat bgr(376, 1344, CV_8UC3);
        cv::RNG(3).fill(bgr, cv::RNG::UNIFORM, 0, 255);
        bgr_to_yuyv(bgr, drv_.frame);
    }
    void TearDown() override { g = nullptr; }
    FakeDriver drv_;
};

TEST_F(V4l2Fake, StreamsThroughMoreFramesThanBuffers) {
    V4l2Source src("/dev/video0", 4, kFake);
    ASSERT_TRUE(src.start({1344, 376, 30}).ok());
    EXPECT_EQ(src.mode().fps, 30);
    EXPECT_EQ(drv_.buffers.size(), 4u);
    for (uint64_t i = 0; i < 12; ++i) {  // only works if every buffer is given back
        auto r = src.grab(std::chrono::milliseconds(5));
        ASSERT_EQ(r.status, GrabStatus::kOk) << r.error;
        EXPECT_EQ(r.frame.sequence, i);
        EXPECT_EQ(r.frame.width, 1344);
        EXPECT_EQ(r.frame.step, 2688);
        EXPECT_EQ(r.frame.stamp_ns, int64_t(100 + i) * 1000000000);
        ASSERT_EQ(r.frame.data.size(), drv_.image_bytes());
        EXPECT_EQ(std::memcmp(r.frame.data.data(), drv_.frame.data, 4096), 0);
    }
    src.stop();
    EXPECT_FALSE(drv_.streaming);
}

TEST_F(V4l2Fake, NegotiationAndOpenErrorsAreClear) {
    V4l2Source src("/dev/video0", 4, kFake);
    auto m = src.start({3840, 1080, 30});  // FHD not offered: the fake proposes 2560x720
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.error().message.find("driver offers 2560x720 YUYV"), std::string::npos) << m.error().message;
    drv_.s_fmt_errno = EBUSY;
    auto b = src.start({1344, 376, 30});
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("busy"), std::string::npos);
    drv_.s_fmt_errno = 0;
    drv_.open_errno = EACCES;
    auto p = src.start({1344, 376, 30});
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.error().message.find("'video' group"), std::string::npos);
    drv_.open_errno = 0;
    drv_.capture = false;
    auto meta = src.start({1344, 376, 30});
    ASSERT_FALSE(meta.ok());
    EXPECT_NE(meta.error().message.find("metadata"), std::string::npos);
}

TEST_F(V4l2Fake, ShortFrameIsAnErrorAndStreamingGoesOn) {
    V4l2Source src("/dev/video0", 4, kFake);
    ASSERT_TRUE(src.start({1344, 376, 30}).ok());
    drv_.short_next = true;
    auto bad = src.grab(std::chrono::milliseconds(5));
    EXPECT_EQ(bad.status, GrabStatus::kError);
    EXPECT_NE(bad.error.find("short"), std::string::npos);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(src.grab(std::chrono::milliseconds(5)).status, GrabStatus::kOk);
}

StereoCalibration vga_rig() { return ideal_calibration(Resolution::kVGA, 672, 376, 266.5, 0.12); }

Zed2Backend::SourceFactory v4l2_factory() {
    return [] {
        return Result<std::unique_ptr<StereoFrameSource>>(
            std::unique_ptr<StereoFrameSource>(std::make_unique<V4l2Source>("/dev/video0", 4, kFake)));
    };
}

TEST_F(V4l2Fake, BackendOpenReportsBusyAndPermission) {
    Zed2BackendConfig cfg;
    cfg.resolution = Resolution::kVGA;
    for (auto [err, text] : {std::pair{EBUSY, "device busy"}, std::pair{EACCES, "permission denied"},
                             std::pair{ENOENT, "no such device"}}) {
        drv_.open_errno = err;
        Zed2Backend b(cfg, vga_rig(), v4l2_factory());
        auto r = b.open();
        ASSERT_FALSE(r.ok());
        EXPECT_NE(r.error().message.find(text), std::string::npos) << r.error().message;
    }
}

TEST_F(V4l2Fake, BackendOverV4l2ReconnectsAfterUnplug) {
    StereoCalibration c = vga_rig();
    Zed2BackendConfig cfg;
    cfg.resolution = Resolution::kVGA;
    cfg.depth_scale = 0.5;
    cfg.matcher.num_disparities = 32;
    cfg.backoff_initial = std::chrono::milliseconds(2);
    cfg.backoff_max = std::chrono::milliseconds(8);
    Zed2Backend b(cfg, c, v4l2_factory());
    ASSERT_TRUE(b.open().ok());
    std::vector<std::byte> slot(b.frame_bytes());
    for (int i = 0; i < 3; ++i) ASSERT_EQ(b.grab(slot, std::chrono::milliseconds(5)).status, FrameStatus::kFrame);
    drv_.unplugged = true;
    auto lost = b.grab(slot, std::chrono::milliseconds(5));
    EXPECT_EQ(lost.status, FrameStatus::kReconnecting);
    EXPECT_NE(lost.message.find("camera lost"), std::string::npos) << lost.message;
    // Still unplugged: attempts fail (open: ENOENT) with backoff, never a crash.
    for (int i = 0; i < 10; ++i) EXPECT_EQ(b.grab(slot, std::chrono::milliseconds(5)).status, FrameStatus::kReconnecting);
    EXPECT_GE(b.stats().reconnect_attempts, 1u);
    drv_.unplugged = false;  // replugged
    int frames = 0;
    bool restart_flag = false;
    for (int i = 0; i < 100 && frames == 0; ++i) {
        auto o = b.grab(slot, std::chrono::milliseconds(5));
        if (o.status != FrameStatus::kFrame) continue;
        ++frames;
        msgs::RgbdFrame f;
        std::memcpy(&f, slot.data(), sizeof f);
        restart_flag = (f.flags & msgs::kFlagRestart) != 0;
        EXPECT_EQ(f.header.seq, 3u);
    }
    EXPECT_EQ(frames, 1);
    EXPECT_TRUE(restart_flag);
    EXPECT_EQ(drv_.opens, 2);  // the first start and the successful reconnect; failed opens do not count
}

}  // namespace
}  // namespace holo::zed2
