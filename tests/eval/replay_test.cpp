// Recorded-bag replay regression: the session in tests/data/replay/ (four cameras, 20 frames, as
// the synthetic camera_driver publishes them) is replayed twice through the real graph
// (tests/eval/replay_launch.yaml: bag camera drivers -> background_subtractor ->
// temporal_depth_filter -> point_cloud_merger -> reflection_tracer -> compositor, all lockstep).
//   Determinism: every frame's four views are bit-identical between the two replays.
//   Reference:   per-frame mean display colour of each view, object coverage, and the MSE in the
//                dynamic region at the two ground-truth frames are within stated tolerances of
//                tests/data/replay/reference.yaml (written by the previous recording, see
//                scripts/eval/record_replay_session.sh; HOLO_REPLAY_RECORD=1 rewrites it).
// Tolerances and why: mean colour +-0.01 and MSE +-(15% + 2e-4): the tracer's and the filters'
// float results may differ in the last bits between compilers and CPUs (FMA, Embree's SIMD
// width); a change of the algorithm moves them far more. Coverage: exact (rasterised geometry).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include "shared/eval/graph_runner.hpp"
#include "shared/eval/ground_truth.hpp"
#include "shared/eval/io.hpp"
#include "shared/eval/metrics.hpp"

namespace holo::eval {
namespace {
namespace fs = std::filesystem;

const fs::path kRoot = HOLO_SOURCE_DIR;
const fs::path kData = kRoot / "tests/data/replay";
constexpr int kFrames = 20;          // recorded frames 118..137 at seq 1..20 (seq 0 = gamma_s)
constexpr int kFirstFrame = 118;
const int kGtFrames[] = {128, 137};
constexpr double kColourTol = 0.01, kMseRel = 0.15, kMseAbs = 2e-4;

struct FrameMetrics {
    std::array<cv::Vec3d, 4> mean_display{};
    std::array<int, 4> coverage{};
};

GraphResult replay(const std::string& tag) {
    GraphRun run;
    run.holo_launch = fs::path(HOLO_BINARY_DIR) / "bin/holo-launch";
    run.launch_file = kRoot / "tests/eval/replay_launch.yaml";
    run.args = {"bag:=" + (kData / "session.mcap").string(), "exhibit:=" + (kData / "exhibit.yaml").string()};
    run.prefix = fmt::format("evrp{}_{}", ::getpid(), tag);
    run.gate.cameras = {"cam0/rgbd", "cam1/rgbd", "cam2/rgbd", "cam3/rgbd"};
    run.gate.after = {"cam0/fg", "cam1/fg", "cam2/fg", "cam3/fg"};
    for (int s = 1; s <= kFrames; ++s) run.wanted.insert(uint64_t(s));
    run.last_seq = kFrames;
    // A log of this process's own: CTest runs the suite's cases as parallel processes.
    run.log = fs::path(HOLO_BINARY_DIR) / "tests" / fmt::format("replay_{}_{}.log", ::getpid(), tag);
    fs::remove(run.log);
    run.timeout = std::chrono::seconds(240);
    auto g = run_graph(run);
    EXPECT_TRUE(g) << (g ? "" : g.error().message);
    return g ? std::move(g).value() : GraphResult{};
}

FrameMetrics metrics_of(const ViewSet& v) {
    FrameMetrics m;
    for (size_t k = 0; k < 4; ++k) {
        cv::Scalar s = cv::mean(to_display(v.radiance[k]));
        m.mean_display[k] = {s[0], s[1], s[2]};
        m.coverage[k] = v.coverage[k].empty() ? -1 : cv::countNonZero(v.coverage[k]);
    }
    return m;
}

double region_mse(const ViewSet& v, const GtFrame& gt) {
    std::vector<RegionError> parts;
    for (size_t k = 0; k < 4; ++k)
        parts.push_back(mse_in_region(to_display(v.radiance[k]), to_display(gt.radiance[k]), gt.region[k]));
    return pool(parts).mse;
}

class Replay : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        first_ = new GraphResult(replay("a"));
        second_ = new GraphResult(replay("b"));
    }
    static void TearDownTestSuite() {
        delete first_;
        delete second_;
    }
    static GraphResult* first_;
    static GraphResult* second_;
};
GraphResult* Replay::first_ = nullptr;
GraphResult* Replay::second_ = nullptr;

TEST_F(Replay, EveryFrameDeliveredAndBitIdenticalAcrossReplays) {
    ASSERT_EQ(first_->views.size(), size_t(kFrames)) << "first replay delivered " << first_->views.size();
    ASSERT_EQ(second_->views.size(), size_t(kFrames)) << "second replay delivered " << second_->views.size();
    EXPECT_EQ(first_->views_missed, 0u);
    EXPECT_EQ(second_->views_missed, 0u);
    for (int s = 1; s <= kFrames; ++s) {
        const ViewSet& a = first_->views.at(uint64_t(s));
        const ViewSet& b = second_->views.at(uint64_t(s));
        EXPECT_EQ(views_digest(a), views_digest(b))
            << "frame " << kFirstFrame + s - 1 << ": max difference " << max_abs_difference(a, b);
    }
    // scripts/stress_replay.sh compares this digest across many runs.
    if (const char* out = std::getenv("HOLO_REPLAY_DIGEST_FILE")) {
        std::string digests;
        for (int s = 1; s <= kFrames; ++s) digests += fmt::format("{} {}\n", s, views_digest(first_->views.at(uint64_t(s))));
        ASSERT_TRUE(write_text_file(out, digests));
    }
}

TEST_F(Replay, MatchesReferenceMetrics) {
    ASSERT_EQ(first_->views.size(), size_t(kFrames));
    std::map<int, GtFrame> gt;
    for (int f : kGtFrames) {
        auto g = load_gt(kData / fmt::format("gt_f{}", f));
        ASSERT_TRUE(g) << g.error().message;
        gt[f] = std::move(g).value();
    }
    if (std::getenv("HOLO_REPLAY_RECORD")) {
        YAML::Emitter e;
        e << YAML::Comment("Reference metrics of the replay (tests/eval/replay_test.cpp); written by "
                           "scripts/eval/record_replay_session.sh")
          << YAML::BeginMap << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
        for (int s = 1; s <= kFrames; ++s) {
            FrameMetrics m = metrics_of(first_->views.at(uint64_t(s)));
            e << YAML::Flow << YAML::BeginMap << YAML::Key << "frame" << YAML::Value << kFirstFrame + s - 1
              << YAML::Key << "mean" << YAML::Value << YAML::BeginSeq;
            for (const auto& c : m.mean_display) e << YAML::BeginSeq << c[0] << c[1] << c[2] << YAML::EndSeq;
            e << YAML::EndSeq << YAML::Key << "coverage" << YAML::Value << YAML::BeginSeq;
            for (int c : m.coverage) e << c;
            e << YAML::EndSeq << YAML::EndMap;
        }
        e << YAML::EndSeq << YAML::Key << "region_mse" << YAML::Value << YAML::BeginMap;
        for (int f : kGtFrames) e << YAML::Key << f << YAML::Value << region_mse(first_->views.at(uint64_t(f - kFirstFrame + 1)), gt[f]);
        e << YAML::EndMap << YAML::EndMap;
        ASSERT_TRUE(write_text_file(kData / "reference.yaml", std::string(e.c_str()) + "\n"));
        GTEST_SKIP() << "recorded " << (kData / "reference.yaml").string();
    }
    YAML::Node ref = YAML::LoadFile((kData / "reference.yaml").string());
    ASSERT_EQ(ref["frames"].size(), size_t(kFrames));
    for (const auto& fr : ref["frames"]) {
        const int f = fr["frame"].as<int>();
        FrameMetrics m = metrics_of(first_->views.at(uint64_t(f - kFirstFrame + 1)));
        for (size_t k = 0; k < 4; ++k) {
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(m.mean_display[k][c], fr["mean"][k][c].as<double>(), kColourTol)
                    << "frame " << f << " view " << k << " channel " << c;
            EXPECT_EQ(m.coverage[k], fr["coverage"][k].as<int>()) << "frame " << f << " view " << k;
        }
    }
    for (int f : kGtFrames) {
        const double want = ref["region_mse"][f].as<double>();
        const double got = region_mse(first_->views.at(uint64_t(f - kFirstFrame + 1)), gt[f]);
        EXPECT_NEAR(got, want, kMseRel * want + kMseAbs) << "region MSE at frame " << f;
        EXPECT_TRUE(std::isfinite(got)) << "the ground-truth frame must have a dynamic region";
    }
}

}  // namespace
}  // namespace holo::eval
