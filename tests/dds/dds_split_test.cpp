// An exhibit split over two "machines" on one: a capture launch (launch/dds_capture.yaml: the four
// synthetic camera drivers, background subtractors and temporal depth filters, one shm prefix) and
// a render launch (launch/dds_render.yaml: merger, tracer, compositor, another prefix), joined only
// by their dds_bridge nodes (two DDS participants on the loopback interface). Everything runs in
// lockstep, so the render side's views must equal those of the same frames played on one machine
// (launch/synthetic.yaml): bit for bit, every frame both runs delivered, the last one included.
// Small views (64 px) and a few frames keep the three launches to about 25 s on 2 cores.
// HOLO_DDS_SPLIT_TWICE=1 also plays the single-machine run twice and prints their differences (the
// lockstep graph is deterministic on its own: 0); HOLO_DDS_SPLIT_KEEP=DIR copies the launch logs.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "shared/eval/graph_runner.hpp"
#include "shared/eval/logged_run.hpp"
#include "shared/eval/ground_truth.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace holo;
using namespace std::chrono_literals;

namespace {

constexpr int kStart = 19, kFrames = 4, kBackground = 5, kSize = 64;
constexpr uint64_t kLastSeq = kBackground + kFrames - 1;  // Header.seq counts the gamma_s frames too

fs::path bin(const char* name) { return fs::path(HOLO_BINARY_DIR) / "bin" / name; }
fs::path src(const char* rel) { return fs::path(HOLO_SOURCE_DIR) / rel; }
fs::path exhibit() { return src("configs/exhibits/living_room.yaml"); }

// Deadlines far above any wait a loaded CI machine causes: a merger that gives up on a late
// camera, or a bridge that drops a frame, would change the views of that frame.
std::vector<std::string> render_args() {
    return {"exhibit:=" + exhibit().string(), "lockstep:=true", "view_size:=" + std::to_string(kSize),
            "method:=ours", "supersample:=1", "merge_deadline_ms:=60000"};
}
std::vector<std::string> camera_args() {
    return {"start_frame:=" + std::to_string(kStart), "frames:=" + std::to_string(kFrames),
            "background_frames:=" + std::to_string(kBackground)};
}

eval::GraphRun graph_run(const fs::path& launch_file, std::vector<std::string> args, const std::string& prefix,
                         const fs::path& log) {
    eval::GraphRun run;
    run.holo_launch = bin("holo-launch");
    run.launch_file = launch_file;
    run.args = std::move(args);
    run.prefix = prefix;
    for (uint64_t s = 0; s <= kLastSeq; ++s) run.wanted.insert(s);
    run.last_seq = kLastSeq;
    run.log = log;
    run.timeout = std::chrono::seconds(300);
    run.attach_timeout = std::chrono::seconds(120);
    return run;
}

std::string tail(const fs::path& log) { return eval::tail_of(log, 25); }

}  // namespace

TEST(DdsSplit, RenderSideViewsEqualASingleMachineRun) {
    for (const char* exe : {"holo-launch", "holo-scene", "holo_dds_bridge", "holo_reflection_tracer",
                            "holo_point_cloud_merger", "holo_compositor", "holo_camera_driver",
                            "holo_background_subtractor", "holo_temporal_depth_filter"})
        ASSERT_TRUE(fs::exists(bin(exe))) << bin(exe) << " not built";
    holo::testing::TempDir work("dds_split");
    auto cache = eval::prefill_camera_cache(bin("holo-scene"), exhibit(), kStart, kFrames, work.path() / "cameras.log");
    ASSERT_TRUE(cache.ok()) << cache.error().message;
    const std::string tag = std::to_string(getpid());

    // One machine.
    std::vector<std::string> one = render_args();
    for (auto& a : camera_args()) one.push_back(a);
    auto single = eval::run_graph(graph_run(src("launch/synthetic.yaml"), one, "ddsone" + tag, work.path() / "single.log"));
    ASSERT_TRUE(single.ok()) << single.error().message;

    if (std::getenv("HOLO_DDS_SPLIT_TWICE")) {
        auto again = eval::run_graph(graph_run(src("launch/synthetic.yaml"), one, "ddstwo" + tag, work.path() / "single2.log"));
        ASSERT_TRUE(again.ok()) << again.error().message;
        for (const auto& [seq, v] : again->views)
            if (single->views.count(seq))
                std::printf("single twice: seq %llu: max |difference| = %g\n", (unsigned long long)seq,
                            eval::max_abs_difference(v, single->views.at(seq)));
    }

    // Two launches. The render side first (its bridge creates the DDS readers the capture side's
    // bridge waits for), the capture side once the render bridge writes cam<k>/fg.
    const std::string domain = "domain_id:=" + std::to_string(120 + getpid() % 50);
    const std::string ren_prefix = "ddsren" + tag, cap_prefix = "ddscap" + tag;
    std::vector<std::string> ren_args = render_args();
    ren_args.push_back(domain);
    ren_args.push_back("lockstep_timeout_s:=120");
    auto render = std::async(std::launch::async, [&] {
        return eval::run_graph(graph_run(src("launch/dds_render.yaml"), ren_args, ren_prefix, work.path() / "render.log"));
    });
    const auto until = std::chrono::steady_clock::now() + 180s;
    bool bridge_up = false;
    while (!bridge_up && std::chrono::steady_clock::now() < until &&
           render.wait_for(50ms) != std::future_status::ready) {
        bridge_up = true;
        for (int k = 0; k < 4; ++k) {
            auto st = ring::topic_stats(ren_prefix, "cam" + std::to_string(k) + "/fg");
            bridge_up = bridge_up && st.ok() && st->writer_alive;
        }
    }
    ASSERT_TRUE(bridge_up) << "the render side's bridge did not open cam<k>/fg:\n" << tail(work.path() / "render.log");
    std::vector<std::string> cap = {bin("holo-launch").string(), src("launch/dds_capture.yaml").string()};
    for (auto& a : camera_args()) cap.push_back(a);
    for (auto a : {"exhibit:=" + exhibit().string(), std::string("lockstep:=true"), domain,
                   std::string("wait_for_readers:=1"), std::string("match_timeout_s:=120"),
                   std::string("lockstep_timeout_s:=120")})
        cap.push_back(a);
    for (auto a : {std::string("--prefix"), cap_prefix, std::string("--name"), cap_prefix}) cap.push_back(a);
    process::SpawnOptions so;
    so.argv = cap;
    so.log_to(work.path() / "capture.log", /*append=*/false);
    so.parent_death_signal = SIGTERM;  // a test killed by its timeout leaves no launch behind
    auto capture = process::spawn(so);
    ASSERT_TRUE(capture.ok()) << capture.error().message;
    auto split = render.get();
    capture->terminate(15s, SIGINT);
    ASSERT_TRUE(split.ok()) << split.error().message << "\ncapture side:\n" << tail(work.path() / "capture.log");

    if (const char* keep = std::getenv("HOLO_DDS_SPLIT_KEEP")) {  // the launch logs, for a look
        std::error_code ec;
        fs::create_directories(keep, ec);
        for (const char* f : {"single.log", "render.log", "capture.log"})
            fs::copy_file(work.path() / f, fs::path(keep) / f, fs::copy_options::overwrite_existing, ec);
    }
    // Every frame both delivered is bit-identical; the last one is in both.
    ASSERT_TRUE(single->views.count(kLastSeq)) << "single-machine run: no views for seq " << kLastSeq;
    ASSERT_TRUE(split->views.count(kLastSeq)) << "split run: no views for seq " << kLastSeq;
    int compared = 0;
    for (const auto& [seq, v] : split->views) {
        auto it = single->views.find(seq);
        if (it == single->views.end()) continue;
        ++compared;
        const double diff = eval::max_abs_difference(v, it->second);
        EXPECT_EQ(eval::views_digest(v), eval::views_digest(it->second))
            << "seq " << seq << ": views differ, max |difference| " << diff;
        std::printf("seq %llu: max |split - single| = %g\n", (unsigned long long)seq, diff);
    }
    EXPECT_GE(compared, 1);
    EXPECT_EQ(split->views_missed, 0u);
}
