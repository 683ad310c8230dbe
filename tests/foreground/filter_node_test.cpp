// temporal_depth_filter as a process, run by hand against rings this test creates: good frames
// come out filtered (nothing outside the mask, no NaN), bad frames (wrong encoding, a plane
// outside the message, planes of different sizes) are dropped and counted without killing the
// node, a frame-size change re-initialises it, and SIGTERM ends it cleanly.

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

#include "msgs/foreground.hpp"
#include "msgs/plane_mat.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/shm_prefix.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;

// One MaskFrame: a textured image, depth 1.5 m in a centred box (the mask) with a hole, 3 m outside.
size_t fill_mask_frame(std::span<std::byte> slot, uint32_t w, uint32_t h, uint64_t seq) {
    msgs::MaskFrame m{};
    const size_t bytes = msgs::mask_frame_size(w, h, &m);
    m.header.seq = seq;
    m.info.width = w;
    m.info.height = h;
    std::memcpy(slot.data(), &m, sizeof(m));
    cv::Mat color = msgs::plane_mat(slot.data(), m.color, CV_8UC3);
    cv::Mat depth = msgs::plane_mat(slot.data(), m.depth, CV_32F);
    cv::Mat mask = msgs::plane_mat(slot.data(), m.mask, CV_8U);
    cv::RNG rng(7);
    rng.fill(color, cv::RNG::UNIFORM, 0, 256);
    depth.setTo(3.0f);
    mask.setTo(0);
    const cv::Rect box(int(w) / 4, int(h) / 4, int(w) / 2, int(h) / 2);
    depth(box).setTo(1.5f);
    mask(box).setTo(255);
    depth(cv::Rect(int(w) / 2 - 2, int(h) / 2 - 2, 4, 4)).setTo(0.0f);
    depth.at<float>(int(h) / 2 + 3, int(w) / 2 + 3) = std::numeric_limits<float>::quiet_NaN();
    return bytes;
}

TEST(FilterNodeProcess, BadFramesAreDroppedGoodOnesFilteredAndSizeChangesReinitialise) {
    testing::ShmPrefix prefix("tdfnode");
    ASSERT_TRUE(prefix.create_ring({"t/mask", ring::type_id<msgs::MaskFrame>(), 64 * 1024, 4}).ok());
    ASSERT_TRUE(prefix.create_ring({"t/fg", ring::type_id<msgs::ForegroundFrame>(), 96 * 1024, 4}).ok());
    auto writer = ring::Writer::open(prefix.str(), "t/mask", ring::type_id<msgs::MaskFrame>());
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    auto out = ring::TypedReader<msgs::ForegroundFrame>::open(prefix.str(), "t/fg", ring::Mode::kLockstep);
    ASSERT_TRUE(out.ok());

    auto node = testing::RunningNode::start(
        prefix, "holo_temporal_depth_filter", "filter",
        {"--remap", "mask:=t/mask", "--remap", "foreground:=t/fg", "--lockstep", "warmup_frames:=2"});
    ASSERT_TRUE(node.ok()) << node.error().message;
    const testing::NodeStatus& status = node->status();

    auto send = [&](uint64_t seq, uint32_t w, uint32_t h, const std::function<void(msgs::MaskFrame&)>& corrupt) {
        std::span<std::byte> slot = writer->acquire();
        ASSERT_FALSE(slot.empty());
        const size_t bytes = fill_mask_frame(slot, w, h, seq);
        auto* m = reinterpret_cast<msgs::MaskFrame*>(slot.data());
        corrupt(*m);
        writer->commit(bytes);
    };
    std::vector<uint64_t> seqs;
    // The output is read in lockstep too, so it is read after each good frame: the filter cannot
    // publish more than the ring holds before this test takes them.
    auto receive = [&]() {
        auto s = out->wait(5s);
        ASSERT_TRUE(s.has_value()) << "no output";
        const msgs::ForegroundFrame& f = s->msg();
        seqs.push_back(f.header.seq);
        ASSERT_TRUE(msgs::plane_fits(f.depth, s->sample().size()) && msgs::plane_fits(f.mask, s->sample().size()));
        const cv::Mat depth(int(f.depth.height), int(f.depth.width), CV_32F,
                            const_cast<void*>(static_cast<const void*>(static_cast<const std::byte*>(s->base()) + f.depth.offset)),
                            f.depth.step);
        const cv::Mat mask(int(f.mask.height), int(f.mask.width), CV_8U,
                           const_cast<void*>(static_cast<const void*>(static_cast<const std::byte*>(s->base()) + f.mask.offset)),
                           f.mask.step);
        EXPECT_EQ(cv::countNonZero(depth != depth), 0) << "NaN in seq " << f.header.seq;
        EXPECT_EQ(cv::countNonZero((mask == 0) & (depth != 0)), 0) << "depth outside the mask, seq " << f.header.seq;
        EXPECT_EQ(cv::countNonZero((mask != 0) & (depth == 0)), 0) << "a hole left in the mask, seq " << f.header.seq;
        EXPECT_NEAR(depth.at<float>(int(f.depth.height) / 2, int(f.depth.width) / 2), 1.5f, 1e-3);
        EXPECT_NE(f.confidence.offset, 0u);
        if (f.header.seq == 9) {
            EXPECT_EQ(f.depth.width, 32u);
            EXPECT_NE(f.flags & msgs::kFlagRestart, 0u) << "re-initialised on the size change";
        }
    };
    auto none = [](msgs::MaskFrame&) {};
    send(1, 64, 48, none);
    receive();
    send(2, 64, 48, [](msgs::MaskFrame& m) { m.depth.encoding = msgs::Encoding::kMono8; });
    send(3, 64, 48, [](msgs::MaskFrame& m) { m.mask.offset += 1u << 20; });  // outside the message
    send(4, 64, 48, [](msgs::MaskFrame& m) { m.mask.width = 32; });          // sizes disagree
    for (uint64_t s = 5; s <= 8; ++s) {
        send(s, 64, 48, none);
        receive();
    }
    send(9, 32, 24, none);  // a new frame size
    receive();
    EXPECT_EQ(seqs, (std::vector<uint64_t>{1, 5, 6, 7, 8, 9}));
    EXPECT_EQ(status->dropped.load(), 3u) << "encoding, plane outside, sizes";
    EXPECT_EQ(status->exceptions.load(), 0u);

    EXPECT_EQ(node->process().stop(SIGTERM, 10s), testing::ExitStatus::exited(0));
    const std::string text = node->log();
    EXPECT_EQ(text.find("re-initialised at seq 5"), std::string::npos) << "a skip of 3 frames is no jump: " << text;
    EXPECT_NE(text.find("re-initialised at seq 9: frame size changed"), std::string::npos) << text;
    EXPECT_NE(text.find("dropped frame seq 2"), std::string::npos) << text;
}

}  // namespace
}  // namespace holo
