// The error budget's ground-truth inputs (shared/eval/budget.hpp): the true mask and depth of a
// synthetic camera frame (shared/synth/truth_frames.hpp) and the path tracer's split of a pixel's
// paths by where they end (pathtracer::trace_split), on the living_room exhibit at frame 75 (book
// and ball in front of sides 0 and 1).
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "shared/pathtracer/pathtracer.hpp"
#include "shared/scene/projection.hpp"
#include "shared/scene/ray_scene.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/truth_frames.hpp"

namespace holo {
namespace {

const std::string kExhibit = (std::filesystem::path(HOLO_SOURCE_DIR) / "configs/exhibits/living_room.yaml").string();

TEST(TruthFrames, MaskIsTheActorsAndDepthIsTheirs) {
    auto ex = scene::load_exhibit(kExhibit);
    ASSERT_TRUE(ex) << ex.error().message;
    // Seq 7 with 5 background frames from start frame 73 is exhibit frame 75.
    auto t = synth::TruthFrames::create({kExhibit, 73, 5, 2});
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_EQ((*t)->frame_of(7), 75);
    EXPECT_EQ((*t)->frame_of(4), -1);
    const msgs::CameraInfo info = ex->camera_info(0);
    cv::Mat mask, depth;
    (*t)->render(7, false, info, mask, depth);
    ASSERT_EQ(mask.size(), cv::Size(int(info.width), int(info.height)));
    ASSERT_EQ(mask.type(), CV_8UC1);
    ASSERT_EQ(depth.type(), CV_32FC1);
    const int fg = cv::countNonZero(mask);
    EXPECT_GT(fg, 500) << "camera 0 sees the book's holder at frame 75";
    EXPECT_LT(fg, int(mask.total()) / 2);
    for (int v = 0; v < mask.rows; ++v)
        for (int u = 0; u < mask.cols; ++u)
            if (mask.at<uint8_t>(v, u)) ASSERT_GT(depth.at<float>(v, u), 0.05f) << u << "," << v;
    // gamma_s (a background frame, or a seq before the sequence): no actors, the room's depth.
    cv::Mat bg_mask, bg_depth;
    (*t)->render(2, false, info, bg_mask, bg_depth);
    EXPECT_EQ(cv::countNonZero(bg_mask), 0);
    EXPECT_GT(cv::countNonZero(bg_depth), int(bg_depth.total()) / 2);
    (*t)->render(7, true, info, bg_mask, bg_depth);
    EXPECT_EQ(cv::countNonZero(bg_mask), 0);
}

TEST(TruthFrames, StageListsAreChecked) {
    auto on = synth::truth_names("mask, depth", "depth");
    ASSERT_TRUE(on) << on.error().message;
    EXPECT_TRUE(*on);
    auto off = synth::truth_names("radiance,static,psi_r", "mask");
    ASSERT_TRUE(off) << off.error().message;
    EXPECT_FALSE(*off);
    auto none = synth::truth_names("", "mask");
    ASSERT_TRUE(none);
    EXPECT_FALSE(*none);
    auto bad = synth::truth_names("mask,shading", "mask");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("'shading'"), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("psi_r"), std::string::npos) << bad.error().message;
}

// trace_split is render_view's estimator split in two: over the covered pixels of view 0 the mean
// of (actors + room) / samples matches render_view's radiance within Monte Carlo error, only paths
// of the scene with actors end on an actor, and without actors every path that ends ends on the room.
TEST(TraceSplit, SplitsRenderViewsEstimatorByWhereAPathEnds) {
    auto ex = scene::load_exhibit(kExhibit);
    ASSERT_TRUE(ex) << ex.error().message;
    ex->views.width = ex->views.height = 24;
    auto full = scene::RayScene::build(*ex, {});
    auto still = scene::RayScene::build(*ex, {.background = true, .actors = false, .object = true});
    ASSERT_TRUE(full && still);
    const double t = ex->timeline.frame_time(75);
    (*full)->set_time(t);
    (*still)->set_time(t);
    const msgs::CameraInfo view = ex->view_info(0);
    pathtracer::Options opt;
    opt.spp = 64;
    opt.threads = 2;
    const pathtracer::ViewImage ref = pathtracer::render_view(**full, view, opt);
    const glm::dmat4 wfc = scene::world_from_camera_d(view);
    const glm::mat3 rot(wfc);
    const glm::vec3 eye(wfc[3]);
    double sum_ref = 0.0, sum_split = 0.0, actor_weight = 0.0;
    int covered = 0;
    for (int v = 0; v < ref.radiance.rows; ++v)
        for (int u = 0; u < ref.radiance.cols; ++u) {
            if (!ref.coverage.at<uint8_t>(v, u)) continue;
            ++covered;
            const auto ray = [&](float jx, float jy) {
                return glm::normalize(rot * glm::vec3(scene::pinhole_ray(view, u + jx, v + jy)));
            };
            pathtracer::SplitRadiance s, s_still;
            pathtracer::trace_split(**full, eye, ray, 64, 1000u + uint64_t(v * 64 + u), opt, s);
            pathtracer::trace_split(**still, eye, ray, 16, 5000u + uint64_t(v * 64 + u), opt, s_still);
            ASSERT_EQ(s.samples, 64);
            EXPECT_EQ(s_still.actor_weight, 0.0);
            EXPECT_EQ(s_still.actors, glm::dvec3(0.0));
            const cv::Vec3f r = ref.radiance.at<cv::Vec3f>(v, u);
            sum_ref += double(r[0]) + r[1] + r[2];
            const glm::dvec3 l = (s.actors + s.room) / double(s.samples);
            sum_split += l.x + l.y + l.z;
            actor_weight += s.actor_weight;
        }
    ASSERT_GT(covered, 40);
    EXPECT_GT(actor_weight, 0.0) << "view 0 reflects the book at frame 75";
    EXPECT_NEAR(sum_split / sum_ref, 1.0, 0.05) << sum_split << " vs " << sum_ref;
}

}  // namespace
}  // namespace holo
