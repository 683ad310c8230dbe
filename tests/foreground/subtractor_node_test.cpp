// background_subtractor as a process, run by hand against rings this test creates: background
// frames train it and come out with an empty mask, a box in front of the trained wall comes out
// as the mask, bad frames (wrong encoding, a plane outside the message, planes of different
// sizes) are dropped and counted without killing the node, a size change re-initialises it, and
// SIGTERM ends it cleanly.

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <opencv2/imgproc.hpp>

#include "msgs/foreground.hpp"
#include "msgs/plane_mat.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/smooth_noise.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;

// One RgbdFrame: a textured wall at 3 m; with `box`, a differently textured box at 1.5 m.
size_t fill_rgbd_frame(std::span<std::byte> slot, uint32_t w, uint32_t h, uint64_t seq, uint32_t flags, bool box) {
    msgs::RgbdFrame m{};
    const size_t bytes = msgs::rgbd_frame_size(w, h, &m);
    m.header.seq = seq;
    m.info.width = w;
    m.info.height = h;
    m.flags = flags;
    std::memcpy(slot.data(), &m, sizeof(m));
    cv::Mat color = msgs::plane_mat(slot.data(), m.color, CV_8UC3);
    cv::Mat depth = msgs::plane_mat(slot.data(), m.depth, CV_32F);
    testing::smooth_noise(int(w), int(h), CV_8UC3, 7, 30, 220, 4).copyTo(color);
    depth.setTo(3.0f);
    if (box) {
        const cv::Rect r(int(w) / 4, int(h) / 4, int(w) / 2, int(h) / 2);
        color(r).setTo(cv::Scalar(250, 20, 20));
        depth(r).setTo(1.5f);
    }
    return bytes;
}

TEST(SubtractorNodeProcess, TrainsSegmentsDropsBadFramesAndReinitialises) {
    testing::ShmPrefix prefix("bgsnode");
    ASSERT_TRUE(prefix.create_ring({"t/rgbd", ring::type_id<msgs::RgbdFrame>(), 256 * 1024, 4}).ok());
    ASSERT_TRUE(prefix.create_ring({"t/mask", ring::type_id<msgs::MaskFrame>(), 256 * 1024, 4}).ok());
    auto writer = ring::Writer::open(prefix.str(), "t/rgbd", ring::type_id<msgs::RgbdFrame>());
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    auto out = ring::TypedReader<msgs::MaskFrame>::open(prefix.str(), "t/mask", ring::Mode::kLockstep);
    ASSERT_TRUE(out.ok());

    auto node = testing::RunningNode::start(
        prefix, "holo_background_subtractor", "subtractor",
        {"--remap", "rgbd:=t/rgbd", "--remap", "mask:=t/mask", "--lockstep", "min_blob_px:=20"});
    ASSERT_TRUE(node.ok()) << node.error().message;
    const testing::NodeStatus& status = node->status();

    auto send = [&](uint64_t seq, uint32_t w, uint32_t h, uint32_t flags, bool box,
                    const std::function<void(msgs::RgbdFrame&)>& corrupt) {
        std::span<std::byte> slot = writer->acquire();
        ASSERT_FALSE(slot.empty());
        const size_t bytes = fill_rgbd_frame(slot, w, h, seq, flags, box);
        corrupt(*reinterpret_cast<msgs::RgbdFrame*>(slot.data()));
        writer->commit(bytes);
    };
    std::vector<uint64_t> seqs;
    std::vector<int> fg;
    auto receive = [&]() {
        auto s = out->wait(5s);
        ASSERT_TRUE(s.has_value()) << "no output";
        const msgs::MaskFrame& f = s->msg();
        seqs.push_back(f.header.seq);
        ASSERT_TRUE(msgs::plane_fits(f.mask, s->sample().size()));
        const cv::Mat mask(int(f.mask.height), int(f.mask.width), CV_8U,
                           const_cast<void*>(static_cast<const void*>(static_cast<const std::byte*>(s->base()) + f.mask.offset)),
                           f.mask.step);
        fg.push_back(cv::countNonZero(mask));
        EXPECT_EQ(int(f.foreground_pixels), fg.back());
        if (f.header.seq < 5) EXPECT_NE(f.flags & msgs::kFlagBackground, 0u);
        if (f.header.seq == 0 || f.header.seq == 20) EXPECT_NE(f.flags & msgs::kFlagRestart, 0u) << f.header.seq;
    };
    auto none = [](msgs::RgbdFrame&) {};
    for (uint64_t s = 0; s < 5; ++s) {
        send(s, 64, 48, msgs::kFlagBackground, false, none);
        receive();
    }
    send(5, 64, 48, 0, true, none);
    receive();
    send(6, 64, 48, 0, true, [](msgs::RgbdFrame& m) { m.color.encoding = msgs::Encoding::kRgba8; });
    send(7, 64, 48, 0, true, [](msgs::RgbdFrame& m) { m.depth.offset += 1u << 20; });
    send(8, 64, 48, 0, true, [](msgs::RgbdFrame& m) { m.depth.height = 10; });
    send(9, 64, 48, 0, false, none);
    receive();
    send(20, 32, 24, 0, true, none);  // a new size: the model is gone, MOG2 learns from scratch
    receive();
    EXPECT_EQ(seqs, (std::vector<uint64_t>{0, 1, 2, 3, 4, 5, 9, 20}));
    ASSERT_EQ(fg.size(), 8u);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(fg[size_t(i)], 0) << "background frame " << i;
    EXPECT_NEAR(fg[5], 32 * 24, 32 * 24 / 10) << "the box (32x24 px)";
    EXPECT_EQ(fg[6], 0) << "the empty wall again";
    EXPECT_EQ(status->dropped.load(), 3u) << "encoding, plane outside, sizes";
    EXPECT_EQ(status->exceptions.load(), 0u);

    EXPECT_EQ(node->process().stop(SIGTERM, 10s), testing::ExitStatus::exited(0));
    const std::string text = node->log();
    EXPECT_NE(text.find("training on static background frames from seq 0"), std::string::npos) << text;
    EXPECT_NE(text.find("re-initialised at seq 20: frame size changed"), std::string::npos) << text;
    EXPECT_NE(text.find("dropped frame seq 6"), std::string::npos) << text;
}

}  // namespace
}  // namespace holo
