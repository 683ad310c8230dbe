// The real holo_camera_driver binary over real rings: the synthetic backend publishes the
// background frame then the sequence, with the planes an in-process render gives; the bag backend
// republishes recorded slots byte for byte; bad parameters end the process with kExitConfig.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "nodes/camera_driver/synthetic_backend.hpp"
#include "msgs/render.hpp"
#include "shared/bag/bag.hpp"
#include "shared/ring/ring.hpp"
#include "shared/synth/rgbd_pack.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/temp_dir.hpp"

namespace holo::camera_driver {
namespace {

using namespace std::chrono_literals;

using testing::bin;
using testing::ExitStatus;
using testing::NodeProcess;

const std::string kExhibit = std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/kitchen.yaml";

TEST(CameraDriverNode, SyntheticPublishesBackgroundThenSequence) {
    testing::ShmPrefix prefix("camdrv");
    const size_t bytes = msgs::rgbd_frame_size(640, 360);
    ASSERT_TRUE(prefix.create_ring({"cam2/rgbd", ring::type_id<msgs::RgbdFrame>(), bytes, 4}).ok());
    auto reader =
        ring::Reader::open(prefix.str(), "cam2/rgbd", ring::type_id<msgs::RgbdFrame>(), ring::Mode::kLockstep);
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    auto driver = NodeProcess::spawn({bin("holo_camera_driver"), "--name", "cam2", "--prefix", prefix.str(), "--remap",
                                      "rgbd:=cam2/rgbd", "camera_index:=2", "rate_hz:=100",
                                      "synthetic.exhibit:=" + kExhibit, "synthetic.mode:=live", "synthetic.threads:=2",
                                      "synthetic.start_frame:=90", "synthetic.frames:=2", "synthetic.loop:=false"});
    ASSERT_TRUE(driver.ok()) << driver.error().message;
    auto frames = testing::read_samples(*reader, 3, 60s);
    EXPECT_EQ(driver->stop(SIGTERM, 10s), ExitStatus::exited(0));
    ASSERT_EQ(frames.size(), 3u);

    // The same frames rendered in this process: identical planes (rendering is deterministic).
    SyntheticConfig c;
    c.exhibit = kExhibit;
    c.camera_index = 2;
    c.mode = "live";
    c.threads = 2;
    c.start_frame = 90;
    c.frames = 2;
    c.loop = false;
    SyntheticBackend local(c);
    ASSERT_TRUE(local.open().ok());
    std::vector<std::byte> slot(local.frame_bytes());
    for (size_t i = 0; i < frames.size(); ++i) {
        msgs::RgbdFrame f;
        std::memcpy(&f, frames[i].data(), sizeof f);
        EXPECT_EQ(f.header.seq, i);
        EXPECT_STREQ(f.header.frame_id, "cam2");
        EXPECT_EQ(f.camera_index, 2u);
        EXPECT_EQ((f.flags & msgs::kFlagBackground) != 0, i == 0);
        ASSERT_EQ(local.grab(slot, 1s).status, GrabStatus::kFrame);
        cv::Mat ca, da, cb, db;
        ASSERT_TRUE(synth::unpack_rgbd_frame(frames[i].data(), frames[i].size(), ca, da).ok());
        ASSERT_TRUE(synth::unpack_rgbd_frame(slot.data(), slot.size(), cb, db).ok());
        EXPECT_EQ(cv::norm(ca, cb, cv::NORM_INF), 0.0) << "frame " << i;
        EXPECT_EQ(cv::norm(da, db, cv::NORM_INF), 0.0) << "frame " << i;
    }
}

// A synthetic driver that starts while the pace topic already carries a later seq (it was down
// while the other cameras went on) resumes after that seq, at the other cameras' position.
TEST(CameraDriverNode, SyntheticJoinsThePaceTopicsTimelinePosition) {
    testing::ShmPrefix prefix("camdrvj");
    const size_t bytes = msgs::rgbd_frame_size(640, 360);
    ASSERT_TRUE(prefix.create_ring({"cam2/rgbd", ring::type_id<msgs::RgbdFrame>(), bytes, 4}).ok());
    ASSERT_TRUE(prefix.create_ring({"back/views", ring::type_id<msgs::NodeTiming>(), sizeof(msgs::NodeTiming), 4}).ok());
    {
        auto views = ring::Writer::open(prefix.str(), "back/views", ring::type_id<msgs::NodeTiming>());
        ASSERT_TRUE(views.ok()) << views.error().message;
        msgs::NodeTiming t{};
        t.header.seq = 41;  // seq 0 was the background frame: sequence position 40
        ASSERT_TRUE(views->publish(&t, sizeof t));
    }
    auto reader =
        ring::Reader::open(prefix.str(), "cam2/rgbd", ring::type_id<msgs::RgbdFrame>(), ring::Mode::kLockstep);
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    auto driver = NodeProcess::spawn({bin("holo_camera_driver"), "--name", "cam2", "--prefix", prefix.str(), "--remap",
                                      "rgbd:=cam2/rgbd", "camera_index:=2", "rate_hz:=100",
                                      "synthetic.exhibit:=" + kExhibit, "synthetic.mode:=live", "synthetic.threads:=2",
                                      "synthetic.start_frame:=50", "synthetic.frames:=100", "synthetic.loop:=true",
                                      "pace_topic:=back/views", "pace_timeout_ms:=100"});
    ASSERT_TRUE(driver.ok()) << driver.error().message;
    auto frames = testing::read_samples(*reader, 1, 60s);
    EXPECT_EQ(driver->stop(SIGTERM, 10s), ExitStatus::exited(0));
    ASSERT_EQ(frames.size(), 1u);
    msgs::RgbdFrame f;
    std::memcpy(&f, frames[0].data(), sizeof f);
    EXPECT_EQ(f.header.seq, 42u) << "the frame after the pace topic's seq";
    EXPECT_EQ(f.flags & msgs::kFlagBackground, 0u) << "no background frame when joining";

    // It is timeline frame 50 + 41 of the exhibit, as a driver started there renders it.
    SyntheticConfig c;
    c.exhibit = kExhibit;
    c.camera_index = 2;
    c.mode = "live";
    c.threads = 2;
    c.start_frame = 50 + 41;
    c.frames = 1;
    c.background_frames = 0;
    c.loop = false;
    SyntheticBackend local(c);
    ASSERT_TRUE(local.open().ok());
    std::vector<std::byte> slot(local.frame_bytes());
    ASSERT_EQ(local.grab(slot, 1s).status, GrabStatus::kFrame);
    cv::Mat ca, da, cb, db;
    ASSERT_TRUE(synth::unpack_rgbd_frame(frames[0].data(), frames[0].size(), ca, da).ok());
    ASSERT_TRUE(synth::unpack_rgbd_frame(slot.data(), slot.size(), cb, db).ok());
    EXPECT_EQ(cv::norm(ca, cb, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(da, db, cv::NORM_INF), 0.0);
}

TEST(CameraDriverNode, BagBackendRepublishesRecordedSlots) {
    testing::ShmPrefix prefix("camdrvb");
    testing::TempDir dir("camdrv");
    const std::string path = dir.file("camdrv.mcap");
    const size_t bytes = msgs::rgbd_frame_size(16, 8);
    std::vector<std::vector<std::byte>> recorded;
    {
        auto w = bag::BagWriter::create(path, {});
        ASSERT_TRUE(w.ok());
        auto t = (*w)->add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), bytes);
        ASSERT_TRUE(t.ok());
        msgs::CameraInfo info = scene::make_camera_info("cam0", 16, 8, 90, 60, glm::mat4(1.0f), 0.2f, 20.0f);
        for (int i = 0; i < 5; ++i) {
            std::vector<std::byte> s(bytes);
            cv::Mat rgb(8, 16, CV_8UC3, cv::Scalar(10 * i, 0, 255 - i)), depth(8, 16, CV_32FC1, cv::Scalar(0.5 + i));
            s.resize(synth::pack_rgbd_frame(s, info, rgb, depth, 100 + i, 7000 + i, 0, 0));
            recorded.push_back(s);
            ASSERT_TRUE((*w)->write_slot(*t, 10'000'000ull * (i + 1),
                                         {reinterpret_cast<const uint8_t*>(s.data()), s.size()}).ok());
        }
        ASSERT_TRUE((*w)->close().ok());
    }
    ASSERT_TRUE(prefix.create_ring({"cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), bytes, 4}).ok());
    auto reader =
        ring::Reader::open(prefix.str(), "cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), ring::Mode::kLockstep);
    ASSERT_TRUE(reader.ok());
    auto driver = NodeProcess::spawn({bin("holo_camera_driver"), "--name", "cam0", "--prefix", prefix.str(), "--remap",
                                      "rgbd:=cam0/rgbd", "backend:=bag", "bag.path:=" + path, "bag.loop:=false"});
    ASSERT_TRUE(driver.ok()) << driver.error().message;
    auto frames = testing::read_samples(*reader, 5, 30s);
    EXPECT_EQ(driver->stop(SIGTERM, 10s), ExitStatus::exited(0));
    EXPECT_EQ(frames, recorded);
}

// Demand pacing (pace_topic): the driver holds its next frame while pace_lead of its frames are
// newer than the capture stamp of the pace topic's newest message; a message built from a later
// frame covers the frames before it (a frame lost on the way does not narrow the lead); after
// pace_timeout_ms without progress one more goes out; a new writer of the pace topic releases the
// lead at once.
TEST(CameraDriverNode, PaceTopicHoldsFramesUntilTheBackEndCatchesUp) {
    testing::ShmPrefix prefix("camdrvp");
    testing::TempDir dir("camdrvp");
    const std::string path = dir.file("pace.mcap");
    const size_t bytes = msgs::rgbd_frame_size(16, 8);
    // Frame i has capture stamp 1000 + 10 i ns.
    const auto stamp = [](uint64_t i) { return static_cast<int64_t>(1000 + 10 * i); };
    {
        auto w = bag::BagWriter::create(path, {});
        ASSERT_TRUE(w.ok());
        auto t = (*w)->add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), bytes);
        ASSERT_TRUE(t.ok());
        msgs::CameraInfo info = scene::make_camera_info("cam0", 16, 8, 90, 60, glm::mat4(1.0f), 0.2f, 20.0f);
        for (int i = 0; i < 16; ++i) {
            std::vector<std::byte> s(bytes);
            cv::Mat rgb(8, 16, CV_8UC3, cv::Scalar(i, 0, 0)), depth(8, 16, CV_32FC1, cv::Scalar(1.0));
            s.resize(synth::pack_rgbd_frame(s, info, rgb, depth, uint64_t(i), stamp(i), 0, 0));
            ASSERT_TRUE((*w)->write_slot(*t, 10'000'000ull * (i + 1),
                                         {reinterpret_cast<const uint8_t*>(s.data()), s.size()}).ok());
        }
        ASSERT_TRUE((*w)->close().ok());
    }
    ASSERT_TRUE(prefix.create_ring({"cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), bytes, 4}).ok());
    ASSERT_TRUE(prefix.create_ring({"back/views", ring::type_id<msgs::NodeTiming>(), sizeof(msgs::NodeTiming), 4}).ok());
    auto views = ring::Writer::open(prefix.str(), "back/views", ring::type_id<msgs::NodeTiming>());
    ASSERT_TRUE(views.ok()) << views.error().message;
    auto published = [&] {
        auto st = ring::topic_stats(prefix.str(), "cam0/rgbd");
        return st ? st->published : uint64_t{0};
    };
    // A view set rendered from a capture whose newest frame had this stamp.
    auto view = [&](int64_t capture_stamp) {
        msgs::NodeTiming t{};
        t.header.stamp_ns = capture_stamp;
        ASSERT_TRUE(views->publish(&t, sizeof t));
    };
    const auto driver_args = [&](const std::string& timeout_ms) {
        return std::vector<std::string>{bin("holo_camera_driver"), "--name", "cam0", "--prefix", prefix.str(),
                                        "--remap", "rgbd:=cam0/rgbd", "backend:=bag", "bag.path:=" + path,
                                        "bag.loop:=false", "bag.realtime:=false", "rate_hz:=500",
                                        "pace_topic:=back/views", "pace_lead:=2", "pace_timeout_ms:=" + timeout_ms};
    };
    view(0);  // published before the driver starts: covers none of its frames
    auto driver = NodeProcess::spawn(driver_args("100000"));
    ASSERT_TRUE(driver.ok()) << driver.error().message;
    ASSERT_TRUE(testing::wait_until([&] { return published() >= 2; }, 30s));
    std::this_thread::sleep_for(500ms);
    EXPECT_EQ(published(), 2u) << "two frames in flight, then held (500 Hz unpaced)";
    for (uint64_t i = 0; i < 3; ++i) {  // each view set after the frame it covers went out
        view(stamp(i));
        EXPECT_TRUE(testing::wait_until([&] { return published() >= 3 + i; }, 10s)) << i;
    }
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(published(), 5u) << "one frame per frame a view set covers";
    view(stamp(4));  // frame 3 never reached a view (dropped on the way): frame 4's set covers it
    EXPECT_TRUE(testing::wait_until([&] { return published() >= 7; }, 10s));
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(published(), 7u) << "the lead is whole again after a lost frame";
    EXPECT_EQ(driver->stop(SIGTERM, 10s), ExitStatus::exited(0)) << "a held driver stops promptly";

    // Without progress for pace_timeout_ms a frame goes out anyway (the oldest in flight counts
    // as lost). The new process replays the bag from its first frame: the pace topic's newest
    // stamp (frame 4's) is of a timeline it has left and covers nothing.
    auto timed = NodeProcess::spawn(driver_args("300"));
    ASSERT_TRUE(timed.ok()) << timed.error().message;
    const uint64_t before = published();
    ASSERT_TRUE(testing::wait_until([&] { return published() >= before + 4; }, 30s)) << "2 at once, then 1 per 300 ms";
    const uint64_t at4 = published();
    view(stamp(at4 - before - 2));  // the oldest frame still in flight
    EXPECT_TRUE(testing::wait_until([&] { return published() >= at4 + 1; }, 250ms)) << "a view releases one at once";
    EXPECT_EQ(timed->stop(SIGTERM, 10s), ExitStatus::exited(0));

    // A new writer of the pace topic (a respawned tracer) releases the lead at once, without
    // waiting for pace_timeout_ms: the frames in flight went to the process that died.
    auto held = NodeProcess::spawn(driver_args("100000"));
    ASSERT_TRUE(held.ok()) << held.error().message;
    const uint64_t start = published();
    ASSERT_TRUE(testing::wait_until([&] { return published() >= start + 2; }, 30s));
    std::this_thread::sleep_for(300ms);
    ASSERT_EQ(published(), start + 2) << "held two frames ahead";
    { ring::Writer gone = std::move(views).value(); }  // the tracer dies
    const pid_t respawned = ::fork();
    if (respawned == 0) {
        auto w = ring::Writer::open(prefix.str(), "back/views", ring::type_id<msgs::NodeTiming>());
        ::sleep(w ? 20 : 0);
        ::_exit(w ? 0 : 1);
    }
    ASSERT_GT(respawned, 0);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(testing::wait_until([&] { return published() >= start + 4; }, 3s))
        << "two more frames for the new writer";
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(published(), start + 4) << "then held again";
    ::kill(respawned, SIGKILL);
    ::waitpid(respawned, nullptr, 0);
    EXPECT_EQ(held->stop(SIGTERM, 10s), ExitStatus::exited(0));
}

TEST(CameraDriverNode, BadBackendIsAConfigError) {
    const std::string prefix = testing::unique_name("camdrvx");
    auto driver = [&](std::vector<std::string> params) {
        std::vector<std::string> args = {bin("holo_camera_driver"), "--name", "camx", "--prefix", prefix};
        args.insert(args.end(), params.begin(), params.end());
        return testing::run(args, 10s).status;
    };
    // kExitConfig (78): the launcher does not respawn it.
    EXPECT_EQ(driver({"backend:=webcam"}), ExitStatus::exited(78));
    EXPECT_EQ(driver({"synthetic.exhibit:=x.yaml", "synthetic.moed:=live"}), ExitStatus::exited(78))
        << "a misspelt key is an error";
    EXPECT_EQ(driver({"backend:=bag", "bag.path:=x.mcap", "calibration:=cal.yaml"}), ExitStatus::exited(78))
        << "a bag replays its recorded poses: no calibration key";
}

#ifdef HOLO_HAVE_ZED2
// The zed2 parameters are range-checked at start-up (exit 78 names the key); good ones start the
// node, which then retries opening a camera that is not there instead of exiting.
TEST(CameraDriverNode, Zed2ParametersAreRangeChecked) {
    testing::ShmPrefix prefix("camdrvz");
    auto args = [&](std::vector<std::string> params) {
        std::vector<std::string> a = {bin("holo_camera_driver"), "--name", "camz", "--prefix", prefix.str(),
                                      "backend:=zed2", "zed2.serial:=12345"};
        a.insert(a.end(), params.begin(), params.end());
        return a;
    };
    for (const auto& bad : std::vector<std::vector<std::string>>{{"zed2.matcher:=census"},
                                                                 {"zed2.num_disparities:=20"},
                                                                 {"zed2.num_disparities:=528"},
                                                                 {"zed2.block_size:=4"},
                                                                 {"zed2.matcher:=bm", "zed2.block_size:=3"},
                                                                 {"zed2.near_m:=0"},
                                                                 {"zed2.backoff_initial_ms:=0"},
                                                                 {"zed2.backoff_initial_ms:=500", "zed2.backoff_max_ms:=100"},
                                                                 {"zed2.calibration_dirs:=5"}}) {
        EXPECT_EQ(testing::run(args(bad), 10s).status, ExitStatus::exited(78)) << bad.back();
    }
    ASSERT_TRUE(prefix.create_ring({"camz/rgbd", ring::type_id<msgs::RgbdFrame>(), 4096, 4}).ok());
    auto driver = NodeProcess::spawn(args({"zed2.matcher:=bm", "zed2.num_disparities:=0", "zed2.block_size:=9",
                                           "zed2.near_m:=0.8", "zed2.calibration_dirs:=[/nonexistent]",
                                           "zed2.backoff_initial_ms:=100", "zed2.backoff_max_ms:=1000",
                                           "calibration:=none", "--remap", "rgbd:=camz/rgbd"}));
    ASSERT_TRUE(driver.ok()) << driver.error().message;
    EXPECT_TRUE(driver->wait(1500ms).running()) << "still running (retrying the camera)";
    EXPECT_EQ(driver->stop(SIGTERM, 10s), ExitStatus::exited(0));
}
#endif

}  // namespace
}  // namespace holo::camera_driver
