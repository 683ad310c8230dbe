// Whole graph from launch/synthetic.yaml against the ground truth of `holo scene gt` (H4's path
// tracer): an exhibit's five gamma_s frames and then twelve frames played in lockstep, the last one
// scored over the dynamic foreground reflection region (paper Table 1). Ours must stay below a
// stated MSE and below 0.9 x IBL in the same run. Cases (one run of each method per case):
//  - living_room, frames 19..30, frame 30 (t = 1.0 s): the frame reflection_ideal_test.cpp scores
//    on ideal cameras, so the two tests differ only by the front end; the visitor in red stands
//    behind view 0's eye holding the blue book 0.6 m in front of side 0, the ball 0.6 m in front of
//    side 1, both inside the facing camera's view.
//  - kitchen, frames 64..75, frame 75: a second exhibit (the bag and the apple).
// Small views (96 px) and a 64-spp reference keep a case to about 30 s; the thresholds were set
// from the measured values with a margin (docs/perf/reflection.md section 4 records them, with
// the frames where ours does not win and why).
// More cases by hand: HOLO_REFLECTION_GRAPH_CASES="gallery:64:75,living_room:64:75" (exhibit name
// in configs/exhibits, first frame, scored frame) adds them, with the default bounds.
// A failing case keeps its work folder (compare.png: ours | ibl | gt | region per view, the graph
// logs); HOLO_REFLECTION_KEEP=1 keeps it always.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/eval/graph_runner.hpp"
#include "shared/core/atomic_file.hpp"
#include "shared/eval/ground_truth.hpp"
#include "shared/eval/metrics.hpp"

namespace fs = std::filesystem;
using namespace holo;

namespace {

constexpr int kSize = 96, kGtSpp = 64;
// 2 x 2 psi_r samples per view pixel: the ground truth integrates each pixel (jittered samples),
// a single centre sample is aliasing on the thin parts and silhouettes (docs/perf/reflection.md 4.2).
constexpr int kSupersample = 2;
// gamma_s frames each driver sends first, as configs/scenarios/eval.yaml does: the subtractor's
// MOG2 is trained on them and then frozen. Without them it trains on the first live frame, and a
// visitor who is already standing there (as on the exhibits since 2026-12-13) is learnt as
// background: the merger's first cloud had 0 points and neither method reflected the book.
constexpr int kBackgroundFrames = 5;
// ours at most 0.9 x ibl, a 10 % gain at least: looser than the ideal cameras' 15 % because the
// front end's errors enter the foreground of both methods alike.
constexpr double kOursOverIblMax = 0.9;

struct GraphCase {
    std::string exhibit;  // configs/exhibits/<exhibit>.yaml
    int start = 64;       // first live frame
    int eval = 75;        // scored frame (the last one played)
    double ours_max = 0.20;  // absolute bound on ours
};

// History of the measured values (docs/perf/reflection.md section 4):
//  - 2026-12-13, living_room frame 75: ours 0.139, ibl 0.0875 (ours lost, a SKIP): the depth
//    filter published one flat depth for everything inside the mask during its C = 30 warm-up
//    frames, i.e. for every frame this test plays (temporal_depth_filter README R13).
//  - after R13 (bench_reflection_ablation reproduces these runs to 5 digits):
//    living_room frame 30: ours 0.0679, ibl 0.0811 (0.84); kitchen frame 75: ours 0.121, ibl
//    0.153 (0.79); gallery frame 75 (by hand): ours 0.0258, ibl 0.0360 (0.72); living_room frame
//    75: ours 0.0836, ibl 0.0828 (1.01): there even exact masks and depth give 1.04 at 96 px
//    (0.90 at 160 px), the region being the vase's grazing silhouette where the reflection shows
//    the visitor's shirt behind the book, which no base camera sees (section 4).
//  - with 2 x 2 supersampling (kSupersample) and the tracer's miss_fallback (a mirror ray
//    that finds no disc is cast again from the object centre, docs/perf/reflection.md 4.2):
//    living_room frame 30: ours 0.0545, ibl 0.0813 (0.67); kitchen frame 75: ours 0.0978, ibl
//    0.1458 (0.67).
// ours_max: the measured value + about 30 % for compiler and library differences.
std::vector<GraphCase> cases() {
    std::vector<GraphCase> c = {{"living_room", 19, 30, 0.071}, {"kitchen", 64, 75, 0.127}};
    if (const char* extra = std::getenv("HOLO_REFLECTION_GRAPH_CASES")) {
        std::stringstream ss(extra);
        std::string item;
        while (std::getline(ss, item, ',')) {
            GraphCase g;
            char name[128] = {0};
            if (std::sscanf(item.c_str(), "%127[^:]:%d:%d", name, &g.start, &g.eval) == 3) {
                g.exhibit = name;
                g.ours_max = 0.20;
                c.push_back(g);
            }
        }
    }
    return c;
}

void PrintTo(const GraphCase& c, std::ostream* os) { *os << c.exhibit << " frames " << c.start << ".." << c.eval; }

fs::path bin(const char* name) { return fs::path(HOLO_BINARY_DIR) / "bin" / name; }
fs::path exhibit_path(const GraphCase& c) {
    return fs::path(HOLO_SOURCE_DIR) / "configs/exhibits" / (c.exhibit + ".yaml");
}

fs::path work_dir(const GraphCase& c) {
    fs::path d = fs::temp_directory_path() /
                 ("holo_reflection_graph_" + c.exhibit + "_" + std::to_string(c.eval) + "_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
}

Result<eval::ViewSet> run_method(const GraphCase& c, const std::string& method, const fs::path& work) {
    const int frames = c.eval - c.start + 1;
    eval::GraphRun run;
    run.holo_launch = bin("holo-launch");
    run.launch_file = fs::path(HOLO_SOURCE_DIR) / "launch/synthetic.yaml";
    run.args = {"exhibit:=" + exhibit_path(c).string(), "start_frame:=" + std::to_string(c.start),
                "frames:=" + std::to_string(frames), "view_size:=" + std::to_string(kSize),
                "lockstep:=true", "background_frames:=" + std::to_string(kBackgroundFrames), "method:=" + method,
                "supersample:=" + std::to_string(kSupersample)};
    run.prefix = "h6g" + std::to_string(getpid()) + c.exhibit.substr(0, 3) + std::to_string(c.eval) + method;
    const uint64_t seq = uint64_t(kBackgroundFrames + c.eval - c.start);  // Header.seq counts gamma_s too
    run.wanted = {seq};
    run.last_seq = seq;
    run.log = work / ("graph_" + method + ".log");
    run.timeout = std::chrono::seconds(240);
    auto r = eval::run_graph(run);
    if (!r) return r.error();
    auto it = r->views.find(seq);
    if (it == r->views.end()) return make_error("no views for seq {} (log {})", seq, run.log.string());
    return it->second;
}

double region_mse(const eval::ViewSet& v, const eval::GtFrame& gt, size_t& pixels) {
    std::vector<eval::RegionError> parts;
    for (int k = 0; k < 4; ++k)
        parts.push_back(eval::mse_in_region(eval::to_display(v.radiance[size_t(k)]),
                                            eval::to_display(gt.radiance[size_t(k)]), gt.region[size_t(k)]));
    eval::RegionError p = eval::pool(parts);
    pixels = p.pixels;
    return p.mse;
}

class ReflectionGraph : public ::testing::TestWithParam<GraphCase> {};

}  // namespace

TEST_P(ReflectionGraph, WholeGraphAgainstGroundTruthInTheDynamicRegion) {
    const GraphCase& c = GetParam();
    for (const char* exe : {"holo-launch", "holo-scene", "holo_reflection_tracer", "holo_point_cloud_merger",
                            "holo_compositor", "holo_camera_driver", "holo_background_subtractor",
                            "holo_temporal_depth_filter", "holo_eye_tracker"})
        ASSERT_TRUE(fs::exists(bin(exe))) << bin(exe) << " not built";
    ASSERT_TRUE(fs::exists(exhibit_path(c))) << exhibit_path(c);
    fs::path work = work_dir(c);
    ASSERT_TRUE(eval::prefill_camera_cache(bin("holo-scene"), exhibit_path(c), c.start, c.eval - c.start + 1,
                                           work / "cameras.log").ok());
    eval::GtRequest req;
    req.exhibit = exhibit_path(c);
    req.frame = c.eval;
    req.spp = kGtSpp;
    req.size = kSize;
    // One folder per case: `holo scene gt` writes view<k>.exr into it, and the cases run in parallel
    // under `ctest -j` (a shared folder once handed the kitchen case the living room's vase).
    const fs::path gt_dir = files::cache_root() / "gt_h6_test" /
                            (exhibit_path(c).stem().string() + "_frame" + std::to_string(c.eval));
    auto gt = eval::ensure_gt(bin("holo-scene"), req, gt_dir, work / "gt.log");
    ASSERT_TRUE(gt.ok()) << gt.error().message;

    auto ours = run_method(c, "ours", work);
    ASSERT_TRUE(ours.ok()) << ours.error().message;
    auto ibl = run_method(c, "ibl", work);
    ASSERT_TRUE(ibl.ok()) << ibl.error().message;
    EXPECT_EQ(ours->method, 0u);
    EXPECT_EQ(ibl->method, 1u);

    // Side by side per view (ours | ibl | gt | region) for looking at a failure: work/compare.png.
    {
        std::vector<std::vector<cv::Mat>> rows;
        for (int k = 0; k < 4; ++k)
            rows.push_back({ours->radiance[size_t(k)], ibl->radiance[size_t(k)], gt->radiance[size_t(k)],
                            gt->region[size_t(k)]});
        cv::imwrite((work / "compare.png").string(), eval::view_sheet(rows));
    }
    size_t px_ours = 0, px_ibl = 0;
    double mse_ours = region_mse(*ours, *gt, px_ours), mse_ibl = region_mse(*ibl, *gt, px_ibl);
    std::printf("%s frame %d: dynamic region %zu pixels; MSE ours %.5f, ibl %.5f (ours / ibl %.3f)\n",
                c.exhibit.c_str(), c.eval, px_ours, mse_ours, mse_ibl, mse_ours / std::max(mse_ibl, 1e-12));
    ASSERT_GT(px_ours, 20u) << "the dynamic region is empty: the test would prove nothing";
    EXPECT_LT(mse_ours, c.ours_max);
    EXPECT_LT(mse_ours, kOursOverIblMax * mse_ibl) << "ours must beat IBL through the whole graph";
    if (!::testing::Test::HasFailure() && !std::getenv("HOLO_REFLECTION_KEEP")) {
        std::error_code ec;
        fs::remove_all(work, ec);
    } else {
        std::printf("kept %s (compare.png, graph logs)\n", work.c_str());
    }
}

INSTANTIATE_TEST_SUITE_P(Exhibits, ReflectionGraph, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<GraphCase>& i) {
                             return i.param.exhibit + "_frame" + std::to_string(i.param.eval);
                         });
