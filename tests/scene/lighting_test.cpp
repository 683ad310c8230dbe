// lighting_steps: a named background surface's emission changes at its step for the cameras and
// the ground truth, while gamma_s and the panorama theta stay as captured at t = 0.

#include <gtest/gtest.h>

#include "shared/pathtracer/pathtracer.hpp"
#include "shared/synth/renderer.hpp"
#include "shared/synth/synthetic_camera.hpp"
#include "tests/scene/camera_frames.hpp"
#include "tests/scene/test_scenes.hpp"

namespace holo::synth {
namespace {

/// A dim room, a lamp in front of camera 0 (and reflected by the mirror ball), frames at 10 Hz;
/// `steps` is the lighting_steps list (or "").
std::string lamp_exhibit(const std::string& steps) {
    return std::string("name: lighting_test\n") + scene::testing::kMirrorBallYaml + R"(cameras: {width: 96, height: 54, pitch_deg: 12}
panorama: {width: 64, height: 32}
views: {width: 32, height: 32}
sensor: {seed: 3}
background:
  - name: room
    mesh: {type: box, size: [5, 5, 3], inward: true}
    pose: {position: [0, 0, 0.5]}
    texture: {type: checker, color_a: [0.1, 0.12, 0.15], color_b: [0.3, 0.3, 0.35], scale_m: 0.3}
  - name: lamp
    mesh: {type: sphere, radius: 0.35, segments: 24}
    pose: {position: [1.6, 0, 0.2]}
    texture: {type: constant, color_a: [0.8, 0.7, 0.5]}
)" + steps;
}

class Lighting : public ::testing::Test {
protected:
    void SetUp() override {
        auto plain = scene::parse_exhibit(lamp_exhibit(""), "plain.yaml", ".");
        auto dimmed = scene::parse_exhibit(
            lamp_exhibit("lighting_steps:\n  - {at_s: 0.3, scale: 0.25, objects: [lamp]}\n"), "dimmed.yaml", ".");
        ASSERT_TRUE(plain.ok()) << plain.error().message;
        ASSERT_TRUE(dimmed.ok()) << dimmed.error().message;
        plain_ = std::move(plain.value());
        dimmed_ = std::move(dimmed.value());
    }
    CameraFrame frame(const scene::Exhibit& ex, int k) { return testing::render_frame(ex, 0, k); }
    scene::Exhibit plain_, dimmed_;
};

TEST_F(Lighting, CamerasSeeTheLampDimFromItsStep) {
    CameraFrame before = frame(dimmed_, 2), ref2 = frame(plain_, 2);
    EXPECT_EQ(cv::norm(before.radiance, ref2.radiance, cv::NORM_INF), 0.0) << "t 0.2 s: before the step";
    EXPECT_EQ(cv::norm(before.rgb8, ref2.rgb8, cv::NORM_INF), 0.0);
    CameraFrame after = frame(dimmed_, 3), ref3 = frame(plain_, 3);
    int lamp = 0, other = 0;
    for (int v = 0; v < after.radiance.rows; ++v)
        for (int u = 0; u < after.radiance.cols; ++u) {
            const cv::Vec3f a = after.radiance.at<cv::Vec3f>(v, u), r = ref3.radiance.at<cv::Vec3f>(v, u);
            if (r == a) {
                ++other;
            } else {
                EXPECT_NEAR(a[0], 0.25f * r[0], 1e-6f) << u << "," << v;
                ++lamp;
            }
        }
    EXPECT_GT(lamp, 200) << "the lamp fills part of camera 0's view";
    EXPECT_GT(other, 200) << "the room is unchanged";
    EXPECT_EQ(cv::norm(after.depth, ref3.depth, cv::NORM_INF), 0.0) << "geometry is unchanged";
}

TEST_F(Lighting, GammaSAndThePanoramaStayAsCapturedAtTheStart) {
    CameraFrame a = frame(dimmed_, -1), b = frame(plain_, -1);
    EXPECT_EQ(cv::norm(a.rgb8, b.rgb8, cv::NORM_INF), 0.0);
    auto bg_a = background_scene(dimmed_), bg_b = background_scene(plain_);
    ASSERT_TRUE(bg_a.ok() && bg_b.ok());
    cv::Mat pa = render_panorama(**bg_a, dimmed_.panorama.position, 64, 32, 1, 2);
    cv::Mat pb = render_panorama(**bg_b, plain_.panorama.position, 64, 32, 1, 2);
    EXPECT_EQ(cv::norm(pa, pb, cv::NORM_INF), 0.0);
}

TEST(LightingGroundTruth, TheReflectionScalesWithTheRoom) {
    // Every emitter scaled by 0.5 from 0.3 s: the path-traced view (same seed) is exactly half.
    auto plain = scene::parse_exhibit(lamp_exhibit(""), "plain.yaml", ".");
    auto half = scene::parse_exhibit(
        lamp_exhibit("lighting_steps:\n  - {at_s: 0.3, scale: 0.5, objects: [pyramid_base, room, lamp]}\n"),
        "half.yaml", ".");
    ASSERT_TRUE(plain.ok() && half.ok());
    auto a = scene::RayScene::build(*plain), b = scene::RayScene::build(*half);
    ASSERT_TRUE(a.ok() && b.ok());
    pathtracer::Options o;
    o.spp = 8;
    o.threads = 2;
    const msgs::CameraInfo view = plain->view_info(0);
    (*a)->set_time(0.3);
    (*b)->set_time(0.2);
    pathtracer::ViewImage ref = pathtracer::render_view(**a, view, o);
    pathtracer::ViewImage early = pathtracer::render_view(**b, view, o);
    EXPECT_EQ(cv::norm(ref.radiance, early.radiance, cv::NORM_INF), 0.0) << "before the step";
    (*b)->set_time(0.3);
    pathtracer::ViewImage dim = pathtracer::render_view(**b, view, o);
    ASSERT_GT(cv::countNonZero(ref.coverage), 50);
    cv::Mat diff;
    cv::absdiff(dim.radiance, 0.5 * ref.radiance, diff);
    double worst = 0.0, peak = 0.0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    cv::minMaxLoc(ref.radiance.reshape(1), nullptr, &peak);
    EXPECT_GT(peak, 0.1);
    EXPECT_LT(worst, 1e-5 * peak);
}

}  // namespace
}  // namespace holo::synth
