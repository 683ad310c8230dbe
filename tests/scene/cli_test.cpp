// The holo-scene verb end to end (small sizes): gt writes its files and a repeat comes from the
// cache unchanged, panorama writes a readable EXR, render writes the frame cache layout the
// camera driver plays, check reports located errors with exit code 2.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "shared/synth/image_io.hpp"
#include "shared/synth/synthetic_camera.hpp"
#include "tests/scene/test_scenes.hpp"

namespace holo {
namespace {

namespace fs = std::filesystem;

struct CliRun {
    int code;
    std::string output;
};

CliRun holo_scene(const std::string& args, const fs::path& cache) {
    fs::path log = cache / "log.txt";
    std::string cmd = "HOLO_CACHE_DIR=" + cache.string() + " " + std::string(HOLO_BINARY_DIR) + "/bin/holo-scene " +
                      args + " > " + log.string() + " 2>&1";
    int status = std::system(cmd.c_str());
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

class HoloSceneCli : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("holo_scene_cli_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(HoloSceneCli, GtWritesViewsAndRepeatsFromTheCache) {
    const std::string args = "gt kitchen --frame 120 --spp 4 --size 48 --views 0,3 --threads 2 -o ";
    CliRun a = holo_scene(args + (dir_ / "a").string(), dir_);
    ASSERT_EQ(a.code, 0) << a.output;
    for (const char* f : {"view0.exr", "view0_static.exr", "view0_coverage.png", "view0_region.png", "view3.exr",
                          "gt.yaml"})
        EXPECT_TRUE(fs::exists(dir_ / "a" / f)) << f;
    EXPECT_FALSE(fs::exists(dir_ / "a" / "view1.exr")) << "only the views asked for";
    auto img = synth::read_exr(dir_ / "a" / "view0.exr");
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(img->cols, 48);
    auto cov = synth::read_png(dir_ / "a" / "view0_coverage.png", true);
    ASSERT_TRUE(cov.ok());
    EXPECT_GT(cv::countNonZero(*cov), 100) << "the kettle covers the middle of the view";

    CliRun b = holo_scene(args + (dir_ / "b").string(), dir_);
    ASSERT_EQ(b.code, 0) << b.output;
    EXPECT_NE(b.output.find("gt: cached"), std::string::npos) << b.output;
    auto again = synth::read_exr(dir_ / "b" / "view0.exr");
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(cv::norm(*img, *again, cv::NORM_INF), 0.0);
}

TEST_F(HoloSceneCli, PanoramaIsAnEquirectangularExr) {
    CliRun r = holo_scene("panorama gallery --width 64 --height 32 --ss 1 -o " + (dir_ / "theta.exr").string(), dir_);
    ASSERT_EQ(r.code, 0) << r.output;
    auto img = synth::read_exr(dir_ / "theta.exr");
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(img->cols, 64);
    EXPECT_EQ(img->rows, 32);
    EXPECT_EQ(img->channels(), 3);
    // The gallery's skylight (radiance 3) is straight up: the top row is the brightest.
    EXPECT_GT(img->at<cv::Vec3f>(0, 10)[2], 2.5f);
}

TEST_F(HoloSceneCli, RenderWritesTheFrameCacheLayout) {
    CliRun r = holo_scene("render living_room --start 10 --frames 1 --threads 2 -o " + (dir_ / "frames").string(), dir_);
    ASSERT_EQ(r.code, 0) << r.output;
    for (int c = 0; c < 4; ++c) {
        cv::Mat rgb, depth;
        auto f = synth::read_cached_frame(dir_ / "frames", c, 10, rgb, depth);
        ASSERT_TRUE(f.ok()) << f.error().message;
        EXPECT_EQ(rgb.cols, 640);
        auto bg = synth::read_cached_frame(dir_ / "frames", c, synth::kBackgroundIndex, rgb, depth);
        EXPECT_TRUE(bg.ok());
        EXPECT_TRUE(fs::exists(dir_ / "frames" / ("cam" + std::to_string(c)) / "gt_depth_00010.exr"));
    }
}

TEST_F(HoloSceneCli, CheckReportsLocatedErrors) {
    CliRun good = holo_scene("check living_room kitchen gallery", dir_);
    EXPECT_EQ(good.code, 0) << good.output;
    std::ofstream(dir_ / "bad.yaml") << "name: bad\nvirtual_object:\n  name: x\n  parts: []\n";
    CliRun bad = holo_scene("check " + (dir_ / "bad.yaml").string(), dir_);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.output.find("bad.yaml:4:"), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find("virtual_object.parts"), std::string::npos) << bad.output;
    EXPECT_EQ(holo_scene("frobnicate", dir_).code, 2);
}


TEST_F(HoloSceneCli, GtOfALightingStepChangesTheViewsButNotTheRegion) {
    // No actors: the dynamic foreground region must stay empty although the lamp the mirror ball
    // reflects is dimmed from 0.2 s (the render without actors is made at the same time's lighting).
    std::ofstream(dir_ / "lamp.yaml") << "name: lamp_gt\n" << scene::testing::kMirrorBallYaml << R"(background:
  - name: room
    mesh: {type: box, size: [5, 5, 3], inward: true}
    pose: {position: [0, 0, 0.5]}
    texture: {type: constant, color_a: [0.1, 0.1, 0.1]}
  - name: lamp
    mesh: {type: sphere, radius: 0.5, segments: 24}
    pose: {position: [-1.4, 0, 0.4]}
    texture: {type: constant, color_a: [2.0, 2.0, 2.0]}
lighting_steps:
  - {at_s: 0.2, scale: 0.1, objects: [lamp]}
)";
    const std::string base = "gt " + (dir_ / "lamp.yaml").string() + " --spp 4 --size 32 --views 0 --threads 2 ";
    CliRun early = holo_scene(base + "--frame 1 -o " + (dir_ / "f1").string(), dir_);
    ASSERT_EQ(early.code, 0) << early.output;
    CliRun late = holo_scene(base + "--frame 2 -o " + (dir_ / "f2").string(), dir_);
    ASSERT_EQ(late.code, 0) << late.output;
    auto a = synth::read_exr(dir_ / "f1" / "view0.exr"), b = synth::read_exr(dir_ / "f2" / "view0.exr");
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_GT(cv::norm(*a, *b, cv::NORM_INF), 0.5) << "the lamp behind the eye of view 0 is reflected, then dimmed";
    auto region = synth::read_png(dir_ / "f2" / "view0_region.png", true);
    ASSERT_TRUE(region.ok());
    EXPECT_EQ(cv::countNonZero(*region), 0) << "the lighting change is not a dynamic foreground";
}


TEST_F(HoloSceneCli, ActorsPrintsWhichCameraSeesWhichActor) {
    CliRun r = holo_scene("actors living_room --samples 2 --threads 2", dir_);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("| living_room | visitor / book | "), std::string::npos) << r.output;
    // The book is in camera 0's view at both samples and in no other camera's.
    const size_t row = r.output.find("| living_room | visitor / book | ");
    const std::string line = r.output.substr(row, r.output.find('\n', row) - row);
    EXPECT_NE(line.find("| 0 | 2/2, "), std::string::npos) << line;
    EXPECT_NE(line.find("| - | - | - |"), std::string::npos) << line;
    EXPECT_EQ(holo_scene("actors living_room --scale 2", dir_).code, 2) << "scale must be in (0, 1]";
}

}  // namespace
}  // namespace holo
