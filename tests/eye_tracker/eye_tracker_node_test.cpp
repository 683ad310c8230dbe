// The eye_tracker node as a process: the test owns the rings (as the launcher would), publishes a
// synthetic visitor's RgbdFrames from camera 1 and reads the node's EyePositions back, checking
// view index, frame id, seq and the position against the known trajectory.

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "msgs/camera.hpp"
#include "msgs/render.hpp"
#include "nodes/eye_tracker/eye_estimator.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "tests/eye_tracker/synthetic_sequence.hpp"

namespace holo {
namespace {

const std::string kSamples = eye::testing::opencv_samples_dir();

using namespace std::chrono_literals;

TEST(EyeTrackerNode, PublishesWorldEyePositionsForItsView) {
    auto visitor = eye::testing::SyntheticVisitor::load(kSamples);
    ASSERT_TRUE(visitor) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    testing::ShmPrefix prefix("eyenode");  // removes the rings however the test leaves
    msgs::CameraInfo info = visitor->camera();
    // Side-1 camera: looks along world +y from (0, 0.3, 0.05); camera x = world +x, y down = -z.
    const double pose[16] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0.3, 0.05, 1};
    std::copy(pose, pose + 16, info.world_from_camera);
    const size_t frame_bytes = msgs::rgbd_frame_size(info.width, info.height);
    ASSERT_TRUE(prefix.create_ring({"cam1/rgbd", ring::type_id<msgs::RgbdFrame>(), frame_bytes, 4}).ok());
    ASSERT_TRUE(prefix.create_ring({"eye1/position", ring::type_id<msgs::EyePosition>(), 4096, 4}).ok());
    auto writer = ring::Writer::open(prefix.str(), "cam1/rgbd", ring::type_id<msgs::RgbdFrame>());
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    auto reader = ring::TypedReader<msgs::EyePosition>::open(prefix.str(), "eye1/position", ring::Mode::kLive);
    ASSERT_TRUE(reader.ok()) << reader.error().message;

    // Lockstep: the writer waits for the node to take each frame, so every frame is processed
    // however loaded the machine is, and the test does not depend on timing.
    auto node = testing::RunningNode::start(prefix, "holo_eye_tracker", "eye_tracker1",
                                            {"--remap", "rgbd:=cam1/rgbd", "--remap", "eye:=eye1/position",
                                             "--log-level", "warn", "--lockstep"});
    ASSERT_TRUE(node.ok()) << node.error().message;
    testing::wait_until([&] { return writer->lockstep_readers() != 0; }, 5s);
    ASSERT_EQ(writer->lockstep_readers(), 1u) << "the node did not attach to cam1/rgbd; log:\n" << node->log();

    std::map<uint64_t, std::array<double, 3>> truth;
    std::map<uint64_t, msgs::EyePosition> got;
    const int frames = 60;
    for (int i = 0; i < frames; ++i) {
        auto f = visitor->render(i);
        auto slot = writer->acquire(std::chrono::seconds(5));
        ASSERT_GE(slot.size(), frame_bytes);
        msgs::RgbdFrame head{};
        msgs::rgbd_frame_size(info.width, info.height, &head);
        head.header.seq = static_cast<uint64_t>(i);
        head.header.stamp_ns = static_cast<int64_t>(i * 1e9 / 30);
        msgs::set_frame_id(head.header, "cam1");
        head.info = info;
        head.camera_index = 1;
        std::memcpy(slot.data(), &head, sizeof head);
        cv::Mat rgb(int(info.height), int(info.width), CV_8UC3, msgs::plane_row<uint8_t>(slot.data(), head.color, 0),
                    head.color.step);
        cv::cvtColor(f.bgr, rgb, cv::COLOR_BGR2RGB);
        cv::Mat depth(int(info.height), int(info.width), CV_32F, msgs::plane_row<float>(slot.data(), head.depth, 0),
                      head.depth.step);
        f.depth.copyTo(depth);
        writer->commit(frame_bytes);
        truth[uint64_t(i)] = eye::camera_to_world(info, f.eye_camera);
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
        // Wait for this frame's answer before the next frame.
        while (std::chrono::steady_clock::now() < until && !got.count(uint64_t(i))) {
            auto s = reader->wait(std::chrono::milliseconds(10));
            if (s) got[s->msg().header.seq] = s->msg();
        }
    }
    EXPECT_EQ(node->process().stop(SIGTERM, 10s), testing::ExitStatus::exited(0)) << node->log();

    // Every frame shows the face; the estimator may need the first frame to find it.
    ASSERT_GE(got.size(), size_t(frames - 1)) << "the node published too few eye positions";
    double worst_cm = 0;
    for (const auto& [seq, e] : got) {
        ASSERT_TRUE(truth.count(seq)) << "seq " << seq << " was never published";
        EXPECT_EQ(e.view_index, 1u);
        EXPECT_STREQ(e.header.frame_id, "world");
        EXPECT_EQ(e.header.stamp_ns, static_cast<int64_t>(double(seq) * 1e9 / 30));
        const auto& t = truth[seq];
        const double d = 100 * std::sqrt(std::pow(e.position_world[0] - t[0], 2) + std::pow(e.position_world[1] - t[1], 2) +
                                         std::pow(e.position_world[2] - t[2], 2));
        worst_cm = std::max(worst_cm, d);
    }
    std::printf("node published %zu of %d frames, worst error %.2f cm\n", got.size(), frames, worst_cm);
    EXPECT_LT(worst_cm, 6.0);
}

}  // namespace
}  // namespace holo
