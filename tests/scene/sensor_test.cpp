// The ZED2-like sensor model: each effect's statistics match its parameters, effects switch off,
// and frames are reproducible for a seed.

#include <gtest/gtest.h>

#include <cmath>

#include "shared/synth/image_io.hpp"
#include "shared/synth/sensor_model.hpp"
#include "tests/scene/test_scenes.hpp"

namespace holo::synth {
namespace {

scene::SensorModel all_off() {
    scene::SensorModel m;
    m.depth_noise = m.edge_holes = m.textureless_holes = m.flying_pixels = m.flicker = m.color_noise = false;
    return m;
}

msgs::CameraInfo cam(uint32_t w, uint32_t h) {
    return scene::testing::test_camera({0, 0, 0}, {1, 0, 0}, w, h, 110.0f, 70.0f);
}

TEST(SensorModel, AllOffIsIdealWithinRange) {
    cv::Mat rad(40, 60, CV_32FC3, cv::Scalar(0.5, 0.25, 0.125)), depth(40, 60, CV_32FC1, cv::Scalar(2.0));
    depth.at<float>(3, 3) = 0.1f;   // nearer than min_depth_m
    depth.at<float>(4, 4) = 25.0f;  // farther than max_depth_m
    cv::Mat rgb, d;
    apply_sensor_model(all_off(), cam(60, 40), 0, 0, rad, depth, rgb, d);
    EXPECT_EQ(d.at<float>(0, 0), 2.0f);
    EXPECT_EQ(d.at<float>(3, 3), 0.0f);
    EXPECT_EQ(d.at<float>(4, 4), 0.0f);
    EXPECT_EQ(rgb.at<cv::Vec3b>(0, 0)[0], static_cast<uint8_t>(std::lround(255 * linear_to_srgb(0.5f))));
}

TEST(SensorModel, DepthNoiseGrowsWithZSquared) {
    scene::SensorModel m = all_off();
    m.depth_noise = true;
    m.disparity_sigma_px = 0.5f;
    m.baseline_m = 0.12f;
    msgs::CameraInfo c = cam(200, 150);
    for (float z : {1.0f, 3.0f}) {
        cv::Mat rad(150, 200, CV_32FC3, cv::Scalar::all(0.5)), depth(150, 200, CV_32FC1, cv::Scalar(z));
        cv::Mat rgb, d;
        apply_sensor_model(m, c, 1, 7, rad, depth, rgb, d);
        cv::Scalar mean, sd;
        cv::meanStdDev(d, mean, sd);
        float expect = z * z * 0.5f / static_cast<float>(c.fx * 0.12);
        EXPECT_NEAR(mean[0], z, 4 * expect / std::sqrt(30000.0));
        EXPECT_NEAR(sd[0], expect, 0.03 * expect) << "z " << z;
        EXPECT_NEAR(depth_sigma_m(m, c.fx, z), expect, 1e-6);
    }
}

TEST(SensorModel, FlickerDropsTheConfiguredFractionAndChangesPerFrame) {
    scene::SensorModel m = all_off();
    m.flicker = true;
    m.flicker_dropout = 0.05f;
    cv::Mat rad(200, 200, CV_32FC3, cv::Scalar::all(0.5)), depth(200, 200, CV_32FC1, cv::Scalar(2.0));
    cv::Mat rgb, d0, d1, d0b;
    SensorStats st;
    apply_sensor_model(m, cam(200, 200), 0, 0, rad, depth, rgb, d0, &st);
    apply_sensor_model(m, cam(200, 200), 0, 1, rad, depth, rgb, d1);
    apply_sensor_model(m, cam(200, 200), 0, 0, rad, depth, rgb, d0b);
    double frac = 1.0 - cv::countNonZero(d0) / 40000.0;
    EXPECT_NEAR(frac, 0.05, 0.005);
    EXPECT_EQ(st.flicker, 40000u - static_cast<unsigned>(cv::countNonZero(d0)));
    EXPECT_GT(cv::countNonZero(d0 != d1), 1000) << "frames differ";
    EXPECT_EQ(cv::countNonZero(d0 != d0b), 0) << "same seed and frame, same output";
}

TEST(SensorModel, ColorNoiseHasTheConfiguredSigma) {
    scene::SensorModel m = all_off();
    m.color_noise = true;
    m.color_sigma = 0.04f;
    cv::Mat rad(200, 200, CV_32FC3, cv::Scalar::all(0.5)), depth(200, 200, CV_32FC1, cv::Scalar(2.0));
    cv::Mat rgb, d;
    apply_sensor_model(m, cam(200, 200), 0, 0, rad, depth, rgb, d);
    cv::Mat lin = from_srgb8(rgb);
    cv::Scalar mean, sd;
    cv::meanStdDev(lin.reshape(1), mean, sd);
    // 8-bit quantisation near 0.5 adds about 0.004 / sqrt(12) in linear units.
    EXPECT_NEAR(sd[0], 0.04, 0.003);
    EXPECT_NEAR(mean[0], 0.5, 0.003);
}

TEST(SensorModel, EdgesGetHolesAndFlyingPixels) {
    // Left half a foreground at 1 m, right half background at 3 m.
    cv::Mat rad(60, 80, CV_32FC3, cv::Scalar::all(0.5)), depth(60, 80, CV_32FC1, cv::Scalar(3.0));
    depth(cv::Rect(0, 0, 40, 60)).setTo(1.0);
    scene::SensorModel m = all_off();
    m.edge_holes = true;
    m.edge_width_px = 3;
    cv::Mat rgb, d;
    apply_sensor_model(m, cam(80, 60), 0, 0, rad, depth, rgb, d);
    for (int v = 0; v < 60; ++v) {
        for (int u = 40; u < 43; ++u) EXPECT_EQ(d.at<float>(v, u), 0.0f) << "far side hole at " << u;
        EXPECT_EQ(d.at<float>(v, 39), 1.0f) << "near side kept";
        EXPECT_EQ(d.at<float>(v, 43), 3.0f);
    }
    m = all_off();
    m.flying_pixels = true;
    m.flying_probability = 1.0f;
    apply_sensor_model(m, cam(80, 60), 0, 0, rad, depth, rgb, d);
    int between = 0;
    for (int v = 0; v < 60; ++v)
        for (int u : {39, 40}) {
            float z = d.at<float>(v, u);
            EXPECT_GE(z, 1.0f);
            EXPECT_LE(z, 3.0f);
            between += z > 1.01f && z < 2.99f;
        }
    EXPECT_GT(between, 100) << "boundary pixels take depths between foreground and background";
    EXPECT_EQ(d.at<float>(10, 20), 1.0f);
}

TEST(SensorModel, TexturelessSurfacesLoseDepthTexturedKeepIt) {
    cv::Mat rad(100, 200, CV_32FC3, cv::Scalar::all(0.5)), depth(100, 200, CV_32FC1, cv::Scalar(2.0));
    cv::RNG rng(1);
    cv::Mat right = rad(cv::Rect(100, 0, 100, 100));
    rng.fill(right, cv::RNG::UNIFORM, cv::Scalar::all(0.2), cv::Scalar::all(0.8));  // textured half
    scene::SensorModel m = all_off();
    m.textureless_holes = true;
    m.textureless_drop = 0.7f;
    cv::Mat rgb, d;
    apply_sensor_model(m, cam(200, 100), 0, 0, rad, depth, rgb, d);
    double flat_kept = cv::countNonZero(d(cv::Rect(0, 0, 90, 100))) / 9000.0;
    double textured_kept = cv::countNonZero(d(cv::Rect(110, 0, 90, 100))) / 9000.0;
    EXPECT_EQ(textured_kept, 1.0);
    EXPECT_LT(flat_kept, 0.6);
    EXPECT_GT(flat_kept, 0.0);
}

}  // namespace
}  // namespace holo::synth
