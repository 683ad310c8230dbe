// dds_bridge across processes, on the loopback interface only (configs/dds/loopback.xml):
//  - an independent reader, the Python `cyclonedds` package (tests/dds/read_image.py, its own
//    libddsc and ROS 2's type definitions), receives rt/cam0/rgbd/{color,depth,camera_info} from
//    the bridge and decodes width, height, encoding and data: the bytes equal the ring frame's;
//  - two bridges (sender on one shm prefix, receiver on another, each its own DDS participant)
//    carry RgbdFrame, PointCloud and EyePosition frames in lockstep: every frame arrives, in order,
//    byte for byte;
//  - configuration errors stop the node with exit 78 and a message; the README's parameter table
//    lists exactly the keys the node reads.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/node_docs.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/temp_dir.hpp"
#include "shared/testing/test_frames.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<uint8_t>;
using testing::bin;
using testing::key_values;
using testing::read_bytes;
using testing::source;

std::string loopback_xml() { return source("configs/dds/loopback.xml"); }
/// A domain of this test process: other dds tests use other ranges (bench 170.., split 120..).
uint32_t domain(uint32_t base) { return base + static_cast<uint32_t>(getpid()) % 50; }

constexpr int64_t kStamp0 = testing::FrameClock{}.stamp0_ns, kPeriod = testing::FrameClock{}.period_ns;

/// The frames this test sends: the cameras' depth with holes, and a cloud that grows per frame.
Bytes rgbd_frame(uint32_t i, uint32_t w, uint32_t h) { return testing::rgbd_frame(i, w, h, {}, true); }
Bytes cloud_frame(uint32_t i) { return testing::cloud_frame(i, 100 + 37 * i); }

Bytes eye_frame(uint32_t i) {
    msgs::EyePosition e{};
    e.header.seq = i;
    e.header.stamp_ns = kStamp0 + int64_t{i} * kPeriod;
    msgs::set_frame_id(e.header, "world");
    e.position_world[0] = 0.1f * float(i);
    e.position_world[2] = 1.6f;
    e.confidence = 0.9f;
    e.view_index = i % 4;
    e.tracking = 1;
    Bytes b(sizeof e);
    std::memcpy(b.data(), &e, sizeof e);
    return b;
}

void publish(ring::Writer& w, const Bytes& b) {
    auto r = holo::testing::publish_bytes(w, b.data(), b.size(), 10s);
    ASSERT_TRUE(r) << r.error().message;
}

TEST(DdsBridge, PythonCycloneddsReaderDecodesCam0Rgbd) {
    constexpr uint32_t kW = 640, kH = 360;
    testing::ShmPrefix shm("ddspy");
    const ring::TopicSpec spec{"cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), msgs::rgbd_frame_size(kW, kH), 6};
    ASSERT_TRUE(shm.create_ring(spec).ok());
    const uint32_t d = domain(20);
    auto bridge = testing::RunningNode::start(
        shm, "holo_dds_bridge", "dds_bridge",
        {"domain_id:=" + std::to_string(d), "config:=" + loopback_xml(), "send:=[cam0/rgbd]"});
    ASSERT_TRUE(bridge.ok()) << bridge.error().message;

    testing::TempDir work("dds_python_reader");
    testing::SpawnOptions po;
    po.env = {"CYCLONEDDS_URI=file://" + loopback_xml()};
    po.log = work.file("reader.log");
    auto reader = testing::NodeProcess::spawn({HOLO_DDS_PYTHON, source("tests/dds/read_image.py"), "--domain",
                                               std::to_string(d), "--topic", "cam0/rgbd", "--out",
                                               work.file("out"), "--timeout", "40"},
                                              po);
    ASSERT_TRUE(reader.ok()) << reader.error().message;

    auto writer = ring::Writer::open(shm.str(), "cam0/rgbd", spec.type);
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    // Live: a frame every 30 ms until the reader has what it wants (it waits at most 40 s).
    std::vector<Bytes> sent;
    const auto deadline = std::chrono::steady_clock::now() + 50s;
    for (uint32_t i = 0; reader->running() && std::chrono::steady_clock::now() < deadline; ++i) {
        sent.push_back(rgbd_frame(i, kW, kH));
        publish(*writer, sent.back());
        std::this_thread::sleep_for(30ms);
    }
    ASSERT_EQ(reader->wait(5s), testing::ExitStatus::exited(0)) << reader->log() << "\nbridge:\n" << bridge->log();

    auto kv = key_values(testing::read_text(work.file("out/result.txt")));
    EXPECT_EQ(kv["color.width"], "640");
    EXPECT_EQ(kv["color.height"], "360");
    EXPECT_EQ(kv["color.encoding"], "rgb8");
    EXPECT_EQ(kv["color.step"], "1920");
    EXPECT_EQ(kv["color.is_bigendian"], "0");
    EXPECT_EQ(kv["color.frame_id"], "cam0");
    EXPECT_EQ(kv["depth.width"], "640");
    EXPECT_EQ(kv["depth.height"], "360");
    EXPECT_EQ(kv["depth.encoding"], "32FC1");
    EXPECT_EQ(kv["depth.step"], "2560");
    EXPECT_EQ(kv["camera_info.width"], "640");
    EXPECT_EQ(kv["camera_info.distortion_model"], "plumb_bob");
    EXPECT_EQ(kv["camera_info.k0"], "525.5");
    EXPECT_EQ(kv["camera_info.k4"], "524.0");
    EXPECT_EQ(kv["camera_info.d0"], "-0.01");

    // Which frame it decoded, from its stamp; the data must be that frame's planes, byte for byte.
    const int64_t stamp = std::stoll(kv["color.sec"]) * 1'000'000'000 + std::stoll(kv["color.nanosec"]);
    ASSERT_EQ((stamp - kStamp0) % kPeriod, 0) << stamp;
    const size_t i = static_cast<size_t>((stamp - kStamp0) / kPeriod);
    ASSERT_LT(i, sent.size());
    msgs::RgbdFrame f;
    std::memcpy(&f, sent[i].data(), sizeof f);
    const Bytes color = read_bytes(work.file("out/color.bin"));
    const Bytes depth = read_bytes(work.file("out/depth.bin"));
    ASSERT_EQ(color.size(), size_t{f.color.step} * kH);
    ASSERT_EQ(depth.size(), size_t{f.depth.step} * kH);
    EXPECT_EQ(std::memcmp(color.data(), sent[i].data() + f.color.offset, color.size()), 0);
    EXPECT_EQ(std::memcmp(depth.data(), sent[i].data() + f.depth.offset, depth.size()), 0);
}

TEST(DdsBridge, TwoBridgesCarryEveryFrameByteForByteInLockstep) {
    constexpr uint32_t kFrames = 20, kW = 160, kH = 90;
    testing::ShmPrefix a("ddsa"), b("ddsb");
    const std::vector<ring::TopicSpec> specs = {
        {"cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), msgs::rgbd_frame_size(kW, kH), 6},
        {"merger/cloud", ring::type_id<msgs::PointCloud>(), msgs::point_cloud_size(100 + 37 * kFrames), 6},
        {"eye/0", ring::type_id<msgs::EyePosition>(), 4096, 6}};
    for (const auto& s : specs) {
        ASSERT_TRUE(a.create_ring(s).ok());
        ASSERT_TRUE(b.create_ring(s).ok());
    }
    const std::string d = "domain_id:=" + std::to_string(domain(70));
    // eye/0 is no ROS 2 name (a component starting with a digit): it crosses as rt/eye_0.
    const std::string topics = "[cam0/rgbd, merger/cloud, \"eye_0:=eye/0\"]";
    // The receiver first, and the test's lockstep readers on its rings, so nothing is missed.
    auto rx = testing::RunningNode::start(b, "holo_dds_bridge", "dds_bridge",
                                          {"--lockstep", d, "config:=" + loopback_xml(), "receive:=" + topics});
    ASSERT_TRUE(rx.ok()) << rx.error().message;
    std::vector<ring::Reader> readers;
    for (const auto& s : specs) {
        auto r = ring::Reader::open(b.str(), s.topic, s.type, ring::Mode::kLockstep);
        ASSERT_TRUE(r.ok()) << r.error().message;
        readers.push_back(std::move(*r));
    }
    auto tx = testing::RunningNode::start(
        a, "holo_dds_bridge", "dds_bridge",
        {"--lockstep", d, "config:=" + loopback_xml(), "send:=" + topics, "wait_for_readers:=1"});
    ASSERT_TRUE(tx.ok()) << tx.error().message;
    std::vector<ring::Writer> writers;
    for (const auto& s : specs) {
        auto w = ring::Writer::open(a.str(), s.topic, s.type);
        ASSERT_TRUE(w.ok()) << w.error().message;
        writers.push_back(std::move(*w));
    }
    ASSERT_TRUE(testing::wait_until([&] {
        for (const auto& s : specs)
            if (testing::lockstep_readers(a.str(), s.topic) != 1) return false;
        return true;
    })) << "the sending bridge did not attach:\n" << tx->log();

    for (uint32_t i = 0; i < kFrames; ++i) {
        const std::vector<Bytes> frames = {rgbd_frame(i, kW, kH), cloud_frame(i), eye_frame(i)};
        for (size_t t = 0; t < specs.size(); ++t) publish(writers[t], frames[t]);
        for (size_t t = 0; t < specs.size(); ++t) {
            auto s = readers[t].wait(20s);
            ASSERT_TRUE(s) << specs[t].topic << " frame " << i << " did not arrive\nsender:\n"
                           << testing::tail(tx->log()) << "\nreceiver:\n" << testing::tail(rx->log());
            const Bytes got = testing::copy_bytes<uint8_t>(*s);
            ASSERT_EQ(got.size(), frames[t].size()) << specs[t].topic << " frame " << i;
            EXPECT_TRUE(got == frames[t]) << specs[t].topic << " frame " << i << " differs";
        }
    }
    for (auto& r : readers) EXPECT_EQ(r.missed(), 0u) << r.topic();
}

TEST(DdsBridge, ConfigurationErrorsStopTheNode) {
    auto none = testing::run({bin("holo_dds_bridge"), "--name", "x", "config:=" + loopback_xml()}, 20s);
    EXPECT_EQ(none.status, testing::ExitStatus::exited(78)) << none.text;
    EXPECT_NE(none.text.find("send and receive are both empty"), std::string::npos) << none.text;
    auto dash = testing::run({bin("holo_dds_bridge"), "--name", "x", "config:=" + loopback_xml(),
                              "send:=[cam-0/rgbd]"}, 20s);
    EXPECT_EQ(dash.status, testing::ExitStatus::exited(78)) << dash.text;
    EXPECT_NE(dash.text.find("found '-'"), std::string::npos) << dash.text;
    auto file = testing::run({bin("holo_dds_bridge"), "--name", "x", "config:=/nonexistent/cyclone.xml",
                              "send:=[cam0/rgbd]"}, 20s);
    EXPECT_EQ(file.status, testing::ExitStatus::exited(78)) << file.text;
    EXPECT_NE(file.text.find("/nonexistent/cyclone.xml"), std::string::npos) << file.text;
    auto xml = testing::run({bin("holo_dds_bridge"), "--name", "x", "send:=[cam0/rgbd]",
                             "config:=<CycloneDDS><Domain><NoSuchElement/></Domain></CycloneDDS>"}, 20s);
    EXPECT_EQ(xml.status, testing::ExitStatus::exited(78)) << xml.text;
}

/// The keys of the README's parameter table (first column, backquoted).
TEST(DdsBridge, ReadmeParameterTableMatchesWhatTheNodeReads) {
    const auto read = testing::node_param_keys("holo_dds_bridge");
    EXPECT_FALSE(read.empty()) << "holo_dds_bridge did not list its keys";
    EXPECT_EQ(testing::readme_param_keys(testing::source("nodes/dds_bridge/README.md")), read);
}

}  // namespace
}  // namespace holo
