// foxglove_bridge across processes, on 127.0.0.1 only:
//  - an independent client (tests/foxglove/fox_client.py: the Python `websockets` package and
//    `mcap-ros2-support`'s CDR decoder) connects through foxglove.websocket.v1, subscribes to a
//    view (sensor_msgs/Image 32FC3), a coverage mask, the point cloud (PointCloud2) and a node's
//    timings, and decodes them: the bytes equal the ring frames'; malformed ring frames between
//    the good ones are dropped and counted, never a crash; a client without the subprotocol is
//    refused, a malformed client message answered with an error status, and after an unsubscribe
//    no Message Data follows; the same decode through holo-launch (tests/foxglove/small_graph.yaml);
//  - a client that stops reading loses frames (logged) while another keeps receiving, and the
//    ring writer is never held up;
//  - configuration errors (no topics, a port out of range, a host that is no address, a port in
//    use) stop the node with exit 78; the README's parameter table lists exactly the keys read.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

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
using testing::key_values;
using testing::read_bytes;
using testing::source;

constexpr int64_t kStamp0 = testing::FrameClock{}.stamp0_ns, kPeriod = testing::FrameClock{}.period_ns;
constexpr uint32_t kW = 96, kH = 64, kMaxPoints = 2000;
constexpr uint32_t kBigW = 512, kBigH = 512;  // the exhibit's view size: 3 MB per 32FC3 view

Bytes views_frame(uint32_t i, uint32_t w = kW, uint32_t h = kH) {
    msgs::HdrViews m{};
    const size_t size = msgs::hdr_views_size(w, h, &m);
    m.header.seq = i;
    m.header.stamp_ns = kStamp0 + int64_t{i} * kPeriod;
    msgs::set_frame_id(m.header, "pyramid");
    m.source_seq = i;
    Bytes b(size);
    std::memcpy(b.data(), &m, sizeof m);
    for (int k = 0; k < msgs::kViewCount; ++k)
        for (uint32_t v = 0; v < h; ++v)
            for (uint32_t u = 0; u < w; ++u) {
                float* p = msgs::plane_row<float>(b.data(), m.views[k], v) + 3 * u;
                p[0] = 0.01f * float(u) + float(k), p[1] = 0.02f * float(v), p[2] = 0.001f * float(i);
                msgs::plane_row<uint8_t>(b.data(), m.coverage[k], v)[u] = (u + v + i) % 3 == 0 ? 255 : 0;
            }
    return b;
}

Bytes cloud_frame(uint32_t i) { return testing::cloud_frame(i, 100 + 37 * (i % 20)); }

Bytes timing_frame(uint32_t i) {
    msgs::NodeTiming t{};
    t.header.seq = i;
    t.header.stamp_ns = kStamp0 + int64_t{i} * kPeriod;
    std::strcpy(t.node, "reflection_tracer");
    t.step_count = 2;
    std::strcpy(t.step_name[0], "trace");
    std::strcpy(t.step_name[1], "mask");
    t.step_ms[0] = 10.0 + 0.5 * i;
    t.step_ms[1] = 0.25;
    t.total_ms = t.step_ms[0] + t.step_ms[1];
    Bytes b(sizeof t);
    std::memcpy(b.data(), &t, sizeof t);
    return b;
}

const std::vector<std::string> kDecodeTopics = {"/tracer/views/view0", "/tracer/views/coverage2",
                                                "/tracer/views/view1_rgb8", "/merger/cloud/points",
                                                "/timing/reflection_tracer"};

/// A HdrViews whose view 0 points far outside its slot: the bridge must drop it.
Bytes bad_views_frame(uint32_t i) {
    Bytes b = views_frame(i);
    msgs::HdrViews m;
    std::memcpy(&m, b.data(), sizeof m);
    m.views[0].offset = uint64_t{1} << 40;
    std::memcpy(b.data(), &m, sizeof m);
    return b;
}

void publish(ring::Writer& w, const Bytes& b) {
    auto r = holo::testing::publish_bytes(w, b.data(), b.size(), 10s);
    ASSERT_TRUE(r) << r.error().message;
}

uint32_t frame_index(const std::map<std::string, std::string>& kv) {
    const int64_t ns = std::stoll(kv.at("sec")) * 1'000'000'000 + std::stoll(kv.at("nanosec"));
    return static_cast<uint32_t>((ns - kStamp0) / kPeriod);
}

/// The rings of a small exhibit graph's outputs: the tracer's views, the merger's cloud and the
/// tracer's timings.
struct Graph {
    testing::ShmPrefix shm;
    std::optional<ring::Writer> views, cloud, timing;
    explicit Graph(const char* name, uint32_t w = kW, uint32_t h = kH) : shm(name) {
        const ring::TopicSpec specs[] = {
            {"tracer/views", ring::type_id<msgs::HdrViews>(), msgs::hdr_views_size(w, h), 4},
            {"merger/cloud", ring::type_id<msgs::PointCloud>(), msgs::point_cloud_size(kMaxPoints), 4},
            {"timing/reflection_tracer", ring::type_id<msgs::NodeTiming>(), sizeof(msgs::NodeTiming), 8}};
        for (const auto& s : specs) EXPECT_TRUE(shm.create_ring(s).ok()) << s.topic;
        auto v = ring::Writer::open(shm.str(), "tracer/views", specs[0].type);
        auto c = ring::Writer::open(shm.str(), "merger/cloud", specs[1].type);
        auto t = ring::Writer::open(shm.str(), "timing/reflection_tracer", specs[2].type);
        EXPECT_TRUE(v.ok() && c.ok() && t.ok());
        if (v.ok()) views.emplace(std::move(v.value()));
        if (c.ok()) cloud.emplace(std::move(c.value()));
        if (t.ok()) timing.emplace(std::move(t.value()));
    }
};

/// Starts the bridge on a free loopback port (port:=0) and returns the port from its log.
int start_bridge(const Graph& g, std::optional<testing::RunningNode>& node, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"port:=0", "topics:=[tracer/views, merger/cloud, timing/reflection_tracer]"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto n = testing::RunningNode::start(g.shm, "holo_foxglove_bridge", "foxglove_bridge", args);
    EXPECT_TRUE(n.ok()) << n.error().message;
    if (!n.ok()) return -1;
    node.emplace(std::move(n.value()));
    auto r = node->process().wait_for_log("listening on ws://127.0.0.1:", 10s);
    EXPECT_TRUE(r.ok()) << node->log();
    std::smatch m;
    const std::string log = node->log();
    if (!std::regex_search(log, m, std::regex("listening on ws://127\\.0\\.0\\.1:([0-9]+)"))) return -1;
    return std::stoi(m[1]);
}

testing::NodeProcess client(int port, const std::string& mode, std::vector<std::string> topics, int frames,
                            const std::string& out, double timeout_s, const std::string& log,
                            const std::string& linger_until = "") {
    std::vector<std::string> argv = {HOLO_FOXGLOVE_PYTHON, source("tests/foxglove/fox_client.py"),
                                     "--url", "ws://127.0.0.1:" + std::to_string(port), "--mode", mode,
                                     "--frames", std::to_string(frames), "--out", out,
                                     "--timeout", std::to_string(timeout_s)};
    for (const auto& t : topics) argv.insert(argv.end(), {"--topic", t});
    if (!linger_until.empty()) argv.insert(argv.end(), {"--linger-until", linger_until});
    testing::SpawnOptions po;
    po.log = log;
    auto p = testing::NodeProcess::spawn(argv, po);
    EXPECT_TRUE(p.ok()) << p.error().message;
    return std::move(p.value());
}

/// What fox_client.py decoded (`frames` messages of each channel of kDecodeTopics) equals the
/// ring frames the stamps name.
void check_decoded(const testing::TempDir& work, int kFrames, bool bad_every_4th) {
    for (int k = 0; k < kFrames; ++k) {
        const std::string n = std::to_string(k);
        auto v = key_values(testing::read_text(work.file("out/tracer_views_view0." + n + ".txt")));
        EXPECT_EQ(v["schema"], "sensor_msgs/msg/Image");
        EXPECT_EQ(v["width"], std::to_string(kW));
        EXPECT_EQ(v["height"], std::to_string(kH));
        EXPECT_EQ(v["encoding"], "32FC3");
        EXPECT_EQ(v["is_bigendian"], "0");
        EXPECT_EQ(v["frame_id"], "pyramid");
        const uint32_t vi = frame_index(v);
        if (bad_every_4th) EXPECT_NE(vi % 4, 3u) << "a malformed frame reached the client";
        const Bytes want = views_frame(vi);
        msgs::HdrViews m;
        std::memcpy(&m, want.data(), sizeof m);
        EXPECT_EQ(v["step"], std::to_string(m.views[0].step));
        const Bytes got = read_bytes(work.file("out/tracer_views_view0." + n + ".bin"));
        ASSERT_EQ(got.size(), size_t{m.views[0].step} * kH);
        EXPECT_EQ(std::memcmp(got.data(), want.data() + m.views[0].offset, got.size()), 0) << "view0 of frame " << vi;

        auto cov = key_values(testing::read_text(work.file("out/tracer_views_coverage2." + n + ".txt")));
        EXPECT_EQ(cov["encoding"], "mono8");
        const Bytes cw = views_frame(frame_index(cov));
        std::memcpy(&m, cw.data(), sizeof m);
        const Bytes cg = read_bytes(work.file("out/tracer_views_coverage2." + n + ".bin"));
        ASSERT_EQ(cg.size(), size_t{m.coverage[2].step} * kH);
        EXPECT_EQ(std::memcmp(cg.data(), cw.data() + m.coverage[2].offset, cg.size()), 0);

        // The rgb8 preview of view 1: exposure 1, clamped, gamma 1/2.2 (the bridge's 4096-step table).
        auto pv = key_values(testing::read_text(work.file("out/tracer_views_view1_rgb8." + n + ".txt")));
        EXPECT_EQ(pv["encoding"], "rgb8");
        EXPECT_EQ(pv["step"], std::to_string(kW * 3));
        const Bytes pw = views_frame(frame_index(pv));
        std::memcpy(&m, pw.data(), sizeof m);
        const Bytes pg = read_bytes(work.file("out/tracer_views_view1_rgb8." + n + ".bin"));
        ASSERT_EQ(pg.size(), size_t{kW} * 3 * kH);
        int worst = 0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW * 3; ++x) {
                const float f = msgs::plane_row<float>(pw.data(), m.views[1], y)[x];
                const double want = 255.0 * std::pow(std::clamp(double(f), 0.0, 1.0), 1.0 / 2.2);
                worst = std::max(worst, int(std::lround(std::abs(want - pg[size_t{y} * kW * 3 + x]))));
            }
        EXPECT_LE(worst, 2) << "rgb8 preview off by " << worst;

        auto pc = key_values(testing::read_text(work.file("out/merger_cloud_points." + n + ".txt")));
        EXPECT_EQ(pc["schema"], "sensor_msgs/msg/PointCloud2");
        EXPECT_EQ(pc["frame_id"], "world");
        EXPECT_EQ(pc["point_step"], "28");
        EXPECT_EQ(pc["fields"].rfind("x:0:7:1,y:4:7:1,z:8:7:1,rgb:12:7:1", 0), 0u) << pc["fields"];
        const uint32_t ci = frame_index(pc);
        const Bytes cb = cloud_frame(ci);
        msgs::PointCloud want_pc;
        std::memcpy(&want_pc, cb.data(), sizeof want_pc);
        EXPECT_EQ(pc["width"], std::to_string(want_pc.count));
        const Bytes pts = read_bytes(work.file("out/merger_cloud_points." + n + ".bin"));
        ASSERT_EQ(pts.size(), size_t{28} * want_pc.count);
        for (uint32_t p = 0; p < want_pc.count; ++p) {
            msgs::CloudPoint q;
            std::memcpy(&q, cb.data() + want_pc.points_offset + p * sizeof q, sizeof q);
            float xyz[3];
            std::memcpy(xyz, pts.data() + 28 * p, 12);
            ASSERT_EQ(xyz[0], q.x) << p;
            ASSERT_EQ(xyz[1], q.y) << p;
            ASSERT_EQ(xyz[2], q.z) << p;
            ASSERT_EQ(pts[28 * p + 14], q.r) << p;  // rgb: bytes b, g, r, 0
        }

        auto t = key_values(testing::read_text(work.file("out/timing_reflection_tracer." + n + ".txt")));
        EXPECT_EQ(t["schema"], "holo_msgs/msg/NodeTiming");
        EXPECT_EQ(t["node"], "reflection_tracer");
        EXPECT_EQ(t["steps"], "trace,mask");
        const uint32_t ti = frame_index(t);
        const std::string ms = t["step_ms"];
        ASSERT_NE(ms.find(','), std::string::npos) << ms;
        EXPECT_EQ(std::stod(ms.substr(0, ms.find(','))), 10.0 + 0.5 * ti) << ms;
        EXPECT_EQ(std::stod(ms.substr(ms.find(',') + 1)), 0.25) << ms;
    }
}

TEST(FoxgloveBridge, PythonClientDecodesViewCloudAndTimings) {
    Graph g("foxdec");
    std::optional<testing::RunningNode> bridge;
    const int port = start_bridge(g, bridge);
    ASSERT_GT(port, 0);
    testing::TempDir work("foxglove_decode");
    constexpr int kFrames = 3;
    // The client stays subscribed after it decoded its frames until the bridge counted a malformed
    // one (a frame is converted only while someone subscribes, and a live reader may skip one).
    const std::string stop = work.file("stop");
    auto c = client(port, "decode", kDecodeTopics, kFrames, work.file("out"), 40, work.file("client.log"), stop);
    // Live, every 30 ms until the client has what it wants; every 4th views frame is malformed.
    const auto deadline = std::chrono::steady_clock::now() + 50s;
    uint32_t i = 0;
    for (; c.running() && std::chrono::steady_clock::now() < deadline; ++i) {
        publish(*g.views, i % 4 == 3 ? bad_views_frame(i) : views_frame(i));
        publish(*g.cloud, cloud_frame(i));
        publish(*g.timing, timing_frame(i));
        if (std::filesystem::exists(work.file("out/done.txt")) && bridge->status()->dropped.load() > 0)
            std::ofstream(stop) << "stop\n";
        std::this_thread::sleep_for(30ms);
    }
    ASSERT_EQ(c.wait(5s), testing::ExitStatus::exited(0)) << c.log() << "\nbridge:\n" << bridge->log();

    check_decoded(work, kFrames, true);
    // The malformed views frames were dropped, counted and logged; the node still runs.
    EXPECT_NE(bridge->log().find("frame of tracer/views"), std::string::npos) << bridge->log();
    EXPECT_GT(bridge->status()->dropped.load(), 0u);
    EXPECT_TRUE(bridge->process().running());
    EXPECT_NE(bridge->log().find("Foxglove client message ignored: not JSON"), std::string::npos) << bridge->log();
}

TEST(FoxgloveBridge, LaunchedGraphServesTheClient) {
    // holo-launch creates the rings and starts the bridge (tests/foxglove/small_graph.yaml); this
    // process is the graph's writer.
    testing::ShmPrefix shm("foxlaunch");
    testing::TempDir work("foxglove_launch");
    testing::SpawnOptions lo;
    lo.log = work.file("launch.log");
    auto launch = testing::NodeProcess::spawn({testing::bin("holo-launch"), source("tests/foxglove/small_graph.yaml"),
                                               "--prefix", shm.str(), "--name", shm.str(), "--duration", "120"},
                                              lo);
    ASSERT_TRUE(launch.ok()) << launch.error().message;
    ASSERT_TRUE(launch->wait_for_log("listening on ws://127.0.0.1:", 30s).ok()) << launch->log();
    std::smatch m;
    const std::string text = launch->log();
    ASSERT_TRUE(std::regex_search(text, m, std::regex("listening on ws://127\\.0\\.0\\.1:([0-9]+)"))) << text;
    const int port = std::stoi(m[1]);
    auto views = ring::Writer::open(shm.str(), "tracer/views", ring::type_id<msgs::HdrViews>());
    auto cloud = ring::Writer::open(shm.str(), "merger/cloud", ring::type_id<msgs::PointCloud>());
    auto timing = ring::Writer::open(shm.str(), "timing/reflection_tracer", ring::type_id<msgs::NodeTiming>());
    ASSERT_TRUE(views.ok() && cloud.ok() && timing.ok()) << launch->log();
    constexpr int kFrames = 2;
    auto c = client(port, "decode", kDecodeTopics, kFrames, work.file("out"), 40, work.file("client.log"));
    const auto deadline = std::chrono::steady_clock::now() + 50s;
    for (uint32_t i = 0; c.running() && std::chrono::steady_clock::now() < deadline; ++i) {
        publish(*views, views_frame(i));
        publish(*cloud, cloud_frame(i));
        publish(*timing, timing_frame(i));
        std::this_thread::sleep_for(30ms);
    }
    ASSERT_EQ(c.wait(5s), testing::ExitStatus::exited(0)) << c.log() << "\nlaunch:\n" << launch->log();
    check_decoded(work, kFrames, false);
    EXPECT_EQ(launch->stop(SIGINT, 20s), testing::ExitStatus::exited(0)) << launch->log();
}

TEST(FoxgloveBridge, SlowClientLosesFramesOthersDoNot) {
    Graph g("foxslow", kBigW, kBigH);
    std::optional<testing::RunningNode> bridge;
    const int port = start_bridge(g, bridge, {"max_client_buffer_mb:=8"});
    ASSERT_GT(port, 0);
    testing::TempDir work("foxglove_slow");
    // The slow one takes the four 3 MB views and then reads nothing; the other the timings.
    auto slow = client(port, "slow", {"/tracer/views/view0", "/tracer/views/view1", "/tracer/views/view2",
                                      "/tracer/views/view3"}, 0, work.file("slow"), 60, work.file("slow.log"));
    const auto subscribed_by = std::chrono::steady_clock::now() + 30s;
    while (!std::filesystem::exists(work.file("slow/slow_subscribed.txt")) && slow.running() &&
           std::chrono::steady_clock::now() < subscribed_by)
        std::this_thread::sleep_for(20ms);
    ASSERT_TRUE(std::filesystem::exists(work.file("slow/slow_subscribed.txt"))) << slow.log();
    constexpr int kCountS = 6;
    auto fast = client(port, "count", {"/timing/reflection_tracer", "/tracer/views/coverage0"}, 40,
                       work.file("fast"), kCountS, work.file("fast.log"));
    // Frames every 30 ms while the counting client runs (its window plus start-up, at most 40 s).
    std::vector<Bytes> views;
    for (uint32_t k = 0; k < 4; ++k) views.push_back(views_frame(k, kBigW, kBigH));
    const auto deadline = std::chrono::steady_clock::now() + 40s;
    double worst_publish_ms = 0;
    for (uint32_t i = 0; fast.running() && std::chrono::steady_clock::now() < deadline; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        publish(*g.views, views[i % 4]);
        publish(*g.timing, timing_frame(i));
        worst_publish_ms = std::max(worst_publish_ms,
                                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        std::this_thread::sleep_for(30ms);
    }
    ASSERT_EQ(fast.wait(5s), testing::ExitStatus::exited(0)) << fast.log() << "\nbridge:\n" << bridge->log();
    EXPECT_TRUE(slow.running()) << slow.log();
    EXPECT_NE(bridge->log().find("is behind"), std::string::npos) << bridge->log();
    EXPECT_GT(bridge->status()->dropped.load(), 0u);
    EXPECT_TRUE(bridge->process().running());
    std::printf("counting client: %s; worst ring publish %.2f ms; bridge dropped %llu\n",
                testing::read_text(work.file("fast/count.txt")).c_str(), worst_publish_ms,
                static_cast<unsigned long long>(bridge->status()->dropped.load()));
    // The bridge stops promptly with the stalled client still connected.
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(bridge->process().stop(SIGTERM, 10s), testing::ExitStatus::exited(0)) << bridge->log();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
}

TEST(FoxgloveBridge, ConfigurationErrorsStopTheNode) {
    const std::string exe = testing::bin("holo_foxglove_bridge");
    auto none = testing::run({exe, "--name", "x"}, 20s);
    EXPECT_EQ(none.status, testing::ExitStatus::exited(78)) << none.text;
    EXPECT_NE(none.text.find("no topics"), std::string::npos) << none.text;
    auto range = testing::run({exe, "--name", "x", "topics:=[a/b]", "port:=70000"}, 20s);
    EXPECT_EQ(range.status, testing::ExitStatus::exited(78)) << range.text;
    auto host = testing::run({exe, "--name", "x", "topics:=[a/b]", "host:=localhost.invalid"}, 20s);
    EXPECT_EQ(host.status, testing::ExitStatus::exited(78)) << host.text;
    EXPECT_NE(host.text.find("not an IP address"), std::string::npos) << host.text;
    // A port in use: a first bridge holds it.
    Graph g("foxcfg");
    std::optional<testing::RunningNode> first;
    const int port = start_bridge(g, first);
    ASSERT_GT(port, 0);
    auto busy = testing::run({exe, "--name", "y", "--prefix", g.shm.str(), "topics:=[a/b]",
                              "port:=" + std::to_string(port)}, 20s);
    EXPECT_EQ(busy.status, testing::ExitStatus::exited(78)) << busy.text;
    EXPECT_NE(busy.text.find("cannot listen"), std::string::npos) << busy.text;
}

/// The keys of the README's parameter table (first column, backquoted).
TEST(FoxgloveBridge, ReadmeParameterTableMatchesWhatTheNodeReads) {
    const auto read = testing::node_param_keys("holo_foxglove_bridge");
    EXPECT_FALSE(read.empty()) << "holo_foxglove_bridge did not list its keys";
    EXPECT_EQ(testing::readme_param_keys(testing::source("nodes/foxglove_bridge/README.md")), read);
}

}  // namespace
}  // namespace holo
