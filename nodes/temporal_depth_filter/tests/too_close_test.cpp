// msgs' "too close" depth code (msgs/camera.hpp) from end to end: the synthetic sensor model
// writes kDepthTooClose where a surface is nearer than the camera's min_depth_m, and the depth
// filter measures such a pixel at too_close_depth_m inside the foreground mask and nowhere else
// (README R14). The scene: a wall at 2 m, a figure at 1.5 m, and the part of the figure that leans
// into the camera at 0.05 m, all inside the mask; one too-close patch lies outside the mask.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "msgs/camera.hpp"
#include "nodes/temporal_depth_filter/depth_filter.hpp"
#include "shared/synth/sensor_model.hpp"
#include "shared/testing/smooth_noise.hpp"

namespace holo::tdf {
namespace {

constexpr int kW = 96, kH = 64;
const cv::Rect kFigure(16, 8, 56, 48);   // in the mask
const cv::Rect kLean(28, 20, 20, 16);    // inside kFigure, 0.05 m from the camera
const cv::Rect kStray(80, 4, 10, 10);    // outside the mask, 0.05 m (e.g. a hand the mask missed)

msgs::CameraInfo camera() {
    msgs::CameraInfo c{};
    c.width = kW;
    c.height = kH;
    c.fx = c.fy = 60.0;
    c.cx = kW / 2.0;
    c.cy = kH / 2.0;
    c.min_depth_m = 0.2f;
    c.max_depth_m = 20.0f;
    return c;
}

cv::Mat ideal_depth() {
    cv::Mat d(kH, kW, CV_32F, cv::Scalar(2.0f));
    d(kFigure).setTo(1.5f);
    d(kLean).setTo(0.05f);
    d(kStray).setTo(0.05f);
    d(cv::Rect(0, kH - 4, 8, 4)).setTo(25.0f);  // farther than max_depth_m
    d(cv::Rect(kW - 4, kH - 4, 4, 4)).setTo(0.0f);  // nothing hit
    return d;
}

cv::Mat textured_radiance(int seed) { return testing::smooth_noise(kW, kH, CV_32FC3, seed, 0.05, 0.9, 4); }

cv::Mat figure_mask() {
    cv::Mat m = cv::Mat::zeros(kH, kW, CV_8U);
    m(kFigure).setTo(255);
    return m;
}

// Only noise-free effects, so the codes are exact: depth noise and flicker stay on elsewhere in
// the suite (tests/scene/sensor_test.cpp); here the point is the range codes.
scene::SensorModel range_only() {
    scene::SensorModel m;
    m.depth_noise = m.edge_holes = m.textureless_holes = m.flying_pixels = m.flicker = m.color_noise = false;
    return m;
}

TEST(TooClose, SensorModelWritesTheTooCloseCodeNotZero) {
    cv::Mat rgb, d;
    synth::SensorStats st;
    synth::apply_sensor_model(range_only(), camera(), 0, 3, textured_radiance(1), ideal_depth(), rgb, d, &st);
    EXPECT_EQ(d.at<float>(kLean.y + 2, kLean.x + 2), msgs::kDepthTooClose);
    EXPECT_TRUE(msgs::depth_too_close(d.at<float>(kStray.y, kStray.x)));
    EXPECT_EQ(d.at<float>(kH - 1, 0), 0.0f) << "too far is unknown (0), not too close";
    EXPECT_EQ(d.at<float>(kH - 1, kW - 1), 0.0f) << "nothing hit stays 0";
    EXPECT_EQ(d.at<float>(kFigure.y, kFigure.x), 1.5f);
    EXPECT_EQ(st.too_close, uint64_t(kLean.area() + kStray.area()));
    EXPECT_EQ(st.out_of_range, st.too_close + 8 * 4);
    EXPECT_EQ(cv::countNonZero(d < 0.0f), kLean.area() + kStray.area());

    // The disabled model (an ideal sensor) keeps the same codes.
    scene::SensorModel off = range_only();
    off.enabled = false;
    cv::Mat d_off;
    synth::apply_sensor_model(off, camera(), 0, 3, textured_radiance(1), ideal_depth(), rgb, d_off);
    EXPECT_EQ(d_off.at<float>(kLean.y, kLean.x), msgs::kDepthTooClose);
    EXPECT_EQ(d_off.at<float>(kH - 1, 0), 0.0f);

    // Flicker drops a pixel before the range check: a dropped pixel is unknown (0), not too close.
    scene::SensorModel fl = range_only();
    fl.flicker = true;
    fl.flicker_dropout = 0.5f;
    cv::Mat d_fl;
    synth::apply_sensor_model(fl, camera(), 0, 3, textured_radiance(1), ideal_depth(), rgb, d_fl, &st);
    EXPECT_GT(st.flicker, 0u);
    const int lean_zero = cv::countNonZero(d_fl(kLean) == 0.0f);
    const int lean_close = cv::countNonZero(d_fl(kLean) < 0.0f);
    EXPECT_GT(lean_zero, 0);
    EXPECT_GT(lean_close, 0);
    EXPECT_EQ(lean_zero + lean_close, kLean.area());
}

// The sensor's output through the whole DepthFilter (flow + pull-push, every method): the lean
// region comes out at the prior inside the mask, the stray too-close patch outside the mask stays
// 0, and nothing of it is counted as a bad value.
TEST(TooClose, FilterMeasuresTooCloseAtThePriorInsideTheMaskOnly) {
    for (Method method : {Method::kPullPush, Method::kNone, Method::kMedian, Method::kTaa,
                          Method::kRealsenseTemporal}) {
        DepthFilterParams p;
        p.method = method;
        p.pull_push.warmup_frames = 3;
        ASSERT_FLOAT_EQ(p.pull_push.too_close_depth_m, 0.2f) << "default: the ZED2's min_depth_m";
        DepthFilter f(p);
        const cv::Mat mask = figure_mask();
        DepthFilter::Output out;
        for (uint64_t i = 0; i < 6; ++i) {  // frame 0, the warm-up, then corrected frames
            cv::Mat rgb, d;
            synth::apply_sensor_model(range_only(), camera(), 0, i, textured_radiance(1), ideal_depth(), rgb, d);
            out = f.process(rgb, d, mask, i, 0);
            EXPECT_EQ(out.too_close, kLean.area()) << method_name(method) << " frame " << i;
            EXPECT_EQ(out.sanitized, 0) << "0 and too close are codes, not bad values";
        }
        const cv::Mat lean = out.depth(kLean);
        double lo = 0, hi = 0;
        cv::minMaxLoc(lean, &lo, &hi);
        EXPECT_NEAR(lo, 0.2, 1e-5) << method_name(method);
        EXPECT_NEAR(hi, 0.2, 1e-5) << method_name(method);
        EXPECT_EQ(cv::countNonZero(out.depth(kStray)), 0) << method_name(method) << ": outside the mask stays invalid";
        // The figure keeps its own depth (within the pull-push blend of its warm-up state).
        EXPECT_NEAR(out.depth.at<float>(kFigure.y + 1, kFigure.x + 1), 1.5f, 0.01) << method_name(method);
        EXPECT_EQ(cv::countNonZero(out.depth != out.depth), 0) << method_name(method);
    }
}

TEST(TooClose, OffLeavesTooCloseInvalidAndTheHoleIsFilledFromTheFigure) {
    DepthFilterParams p;
    p.pull_push.too_close_depth_m = 0.0f;
    DepthFilter f(p);
    cv::Mat rgb, d;
    synth::apply_sensor_model(range_only(), camera(), 0, 0, textured_radiance(1), ideal_depth(), rgb, d);
    auto out = f.process(rgb, d, figure_mask(), 0, 0);
    EXPECT_EQ(out.too_close, 0);
    // As before the code existed: the lean region is a hole, filled with the figure's 1.5 m.
    EXPECT_NEAR(out.depth.at<float>(kLean.y + kLean.height / 2, kLean.x + kLean.width / 2), 1.5f, 1e-4);
    EXPECT_EQ(cv::countNonZero(out.depth(kStray)), 0);
}

TEST(TooClose, ResolveTouchesOnlyNegativeCodesInsideTheMask) {
    cv::Mat d(1, 5, CV_32F);
    d.at<float>(0) = msgs::kDepthTooClose;
    d.at<float>(1) = -0.5f;  // any negative value is the code
    d.at<float>(2) = std::numeric_limits<float>::quiet_NaN();
    d.at<float>(3) = 0.0f;
    d.at<float>(4) = msgs::kDepthTooClose;
    cv::Mat m(1, 5, CV_8U, cv::Scalar(255));
    m.at<uint8_t>(4) = 0;
    EXPECT_EQ(resolve_too_close(d, m, 0.25f), 2);
    EXPECT_EQ(d.at<float>(0), 0.25f);
    EXPECT_EQ(d.at<float>(1), 0.25f);
    EXPECT_TRUE(std::isnan(d.at<float>(2)));
    EXPECT_EQ(d.at<float>(3), 0.0f);
    EXPECT_EQ(d.at<float>(4), msgs::kDepthTooClose);
    EXPECT_EQ(sanitize_depth(d, 0.2f, 20.0f), 1) << "NaN is a bad value; 0 and too close are codes";
    EXPECT_EQ(d.at<float>(4), 0.0f);
}

}  // namespace
}  // namespace holo::tdf
