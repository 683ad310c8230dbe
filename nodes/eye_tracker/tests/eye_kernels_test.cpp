// Kernel tests: One-Euro smoothing, lifting a box to camera and world coordinates, cascade errors.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "nodes/eye_tracker/eye_estimator.hpp"

namespace holo::eye {
namespace {

msgs::CameraInfo camera(double fx = 500) {
    msgs::CameraInfo c{};
    c.width = 640;
    c.height = 480;
    c.fx = c.fy = fx;
    c.cx = 320;
    c.cy = 240;
    for (int i = 0; i < 16; ++i) c.world_from_camera[i] = (i % 5 == 0) ? 1 : 0;
    c.min_depth_m = 0.2f;
    c.max_depth_m = 20.f;
    return c;
}

TEST(OneEuro, SmoothsJitterAtRestAndFollowsMotion) {
    OneEuroFilter3 f;
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.01);
    double raw_var = 0, out_var = 0;
    for (int i = 0; i < 300; ++i) {
        std::array<double, 3> x{1 + noise(rng), noise(rng), noise(rng)};
        auto y = f.filter(x, i / 30.0);
        if (i > 30) {
            raw_var += (x[0] - 1) * (x[0] - 1);
            out_var += (y[0] - 1) * (y[0] - 1);
        }
    }
    EXPECT_LT(out_var, 0.2 * raw_var);
    // A head walking past at 0.3 m/s: the speed-dependent cutoff keeps the lag near 2 cm, where a
    // fixed 1 Hz low-pass would lag v * tau = 0.3 * 0.16 = 4.8 cm.
    OneEuroFilter3 g;
    double err = 0;
    for (int i = 0; i < 90; ++i) {
        double t = i / 30.0;
        auto y = g.filter({0.3 * t, 0, 0}, t);
        err = std::abs(y[0] - 0.3 * t);
    }
    EXPECT_LT(err, 0.025);
    // A clock that goes back resets instead of producing NaN.
    auto y = g.filter({5, 5, 5}, 0.0);
    EXPECT_DOUBLE_EQ(y[0], 5);
}

TEST(Lift, BackProjectsBoxWithRobustDepth) {
    auto info = camera();
    cv::Mat depth(480, 640, CV_32F, cv::Scalar(3.0f));
    cv::Rect2d box(300, 200, 80, 80);
    depth(cv::Rect(300, 200, 80, 80)).setTo(1.2f);
    depth.at<float>(240, 340) = 0.f;         // holes and outliers in the face do not move the median
    depth.at<float>(241, 341) = 15.f;
    LiftParams p;
    auto x = lift_eye_camera(box, depth, info, p);
    ASSERT_TRUE(x.has_value());
    EXPECT_NEAR((*x)[2], 1.2, 1e-6);
    EXPECT_NEAR((*x)[0], (340 - 320) / 500.0 * 1.2, 1e-6);
    EXPECT_NEAR((*x)[1], (232 - 240) / 500.0 * 1.2, 1e-6);
    cv::Mat empty_depth(480, 640, CV_32F, cv::Scalar(0.f));
    EXPECT_FALSE(lift_eye_camera(box, empty_depth, info, p).has_value());
    // A box leaving the image is clipped, not read out of bounds.
    EXPECT_FALSE(lift_eye_camera(cv::Rect2d(630, 470, 80, 80), depth, info, p).has_value());
}

TEST(Lift, CameraToWorldUsesColumnMajorPose) {
    auto info = camera();
    // Camera z forward = world +x, camera y down = world -z, camera x = world -y; at (0.3, 0, 0.05).
    double t[16] = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0.3, 0, 0.05, 1};
    std::copy(t, t + 16, info.world_from_camera);
    auto w = camera_to_world(info, {0.1, 0.2, 1.0});
    EXPECT_NEAR(w[0], 1.3, 1e-12);
    EXPECT_NEAR(w[1], -0.1, 1e-12);
    EXPECT_NEAR(w[2], -0.15, 1e-12);
}

TEST(HeadTracker, MissingCascadeIsAClearError) {
    HeadTrackerParams p;
    p.cascade_path = "/nonexistent/face.xml";
    auto t = HeadTracker::create(p);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("opencv-data"), std::string::npos);
    p.cascade_path = HOLO_SOURCE_DIR "/nodes/eye_tracker/CMakeLists.txt";
    EXPECT_FALSE(HeadTracker::create(p).ok());
}

TEST(HeadTracker, NothingFoundInFeaturelessFrames) {
    auto t = HeadTracker::create({});
    ASSERT_TRUE(t) << t.error().message << " (scripts/setup.sh installs opencv-data)";
    cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(t->update(grey).found);
    EXPECT_FALSE(t->update(cv::Mat()).found);
    EXPECT_EQ(t->state(), HeadState::kSearching);
}

}  // namespace
}  // namespace holo::eye
