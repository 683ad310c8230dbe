#include "nodes/temporal_depth_filter/pull_push_filter.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "nodes/temporal_depth_filter/tests/moving_figure.hpp"
#include "nodes/temporal_depth_filter/tests/pull_push_previous.hpp"

namespace holo::tdf {
namespace {

cv::Mat textured_color(int w, int h, int seed = 1) {
    cv::Mat c(h, w, CV_8UC3);
    cv::RNG rng(seed);
    rng.fill(c, cv::RNG::UNIFORM, 0, 256);
    return c;
}

cv::Mat zero_flow(int w, int h) { return cv::Mat::zeros(h, w, CV_32FC2); }

// A figure filling the frame: depth d0 + per_px * u (m), with a one-pixel hole at (8, 8).
cv::Mat sloped_depth_with_hole(int w, int h, float d0, float per_px) {
    cv::Mat depth(h, w, CV_32F);
    for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) depth.at<float>(v, u) = d0 + per_px * float(u);
    depth.at<float>(8, 8) = 0.0f;
    return depth;
}

TEST(FindPrecursor, FollowsFlowToNearestPixel) {
    cv::Mat flow = zero_flow(10, 8);
    flow.at<cv::Vec2f>(4, 5) = {2.0f, -1.0f};
    flow.at<cv::Vec2f>(2, 2) = {0.6f, 0.4f};
    cv::Mat prev_mask(8, 10, CV_8U, cv::Scalar(255));
    int pu = -1, pv = -1;
    ASSERT_TRUE(find_precursor(5, 4, flow, prev_mask, &pu, &pv));
    EXPECT_EQ(pu, 7);
    EXPECT_EQ(pv, 3);
    ASSERT_TRUE(find_precursor(2, 2, flow, prev_mask, &pu, &pv));
    EXPECT_EQ(pu, 3);  // 2.6 rounds to 3
    EXPECT_EQ(pv, 2);  // 2.4 rounds to 2
}

TEST(FindPrecursor, NoneOutsideImageOutsidePreviousMaskOrNonFiniteFlow) {
    cv::Mat flow = zero_flow(10, 8);
    cv::Mat prev_mask(8, 10, CV_8U, cv::Scalar(255));
    int pu, pv;
    flow.at<cv::Vec2f>(0, 0) = {-1.0f, 0.0f};
    EXPECT_FALSE(find_precursor(0, 0, flow, prev_mask, &pu, &pv));
    flow.at<cv::Vec2f>(7, 9) = {0.0f, 0.6f};
    EXPECT_FALSE(find_precursor(9, 7, flow, prev_mask, &pu, &pv));
    flow.at<cv::Vec2f>(3, 3) = {std::numeric_limits<float>::quiet_NaN(), 0.0f};
    EXPECT_FALSE(find_precursor(3, 3, flow, prev_mask, &pu, &pv));
    prev_mask.at<uint8_t>(5, 5) = 0;
    EXPECT_FALSE(find_precursor(5, 5, flow, prev_mask, &pu, &pv));
    EXPECT_TRUE(find_precursor(5, 4, flow, prev_mask, &pu, &pv));
}

TEST(ColorDistance, IsEquationOne) {
    const uint8_t a[3] = {10, 20, 30};
    const uint8_t b[3] = {13, 24, 30};
    EXPECT_FLOAT_EQ(color_distance(a, b), 5.0f);
    const uint8_t black[3] = {0, 0, 0};
    const uint8_t white[3] = {255, 255, 255};
    EXPECT_NEAR(color_distance(black, white), kMaxColorDistance, 1e-3);
    EXPECT_FLOAT_EQ(color_distance(a, a), 0.0f);
}

TEST(DiscretePdf, CdfOfUniformSamples) {
    DiscretePdf pdf(100, 100.0f);
    EXPECT_EQ(pdf.cdf(50.0f), 0.0f);  // empty
    for (int i = 0; i < 1000; ++i) pdf.add(float(i % 100) + 0.5f);
    pdf.finalize();
    EXPECT_EQ(pdf.count(), 1000u);
    EXPECT_NEAR(pdf.cdf(50.0f), 0.5f, 0.011f);
    EXPECT_NEAR(pdf.cdf(25.0f), 0.25f, 0.011f);
    EXPECT_FLOAT_EQ(pdf.cdf(1000.0f), 1.0f);
    EXPECT_FLOAT_EQ(pdf.cdf(0.0f), 0.0f);
    // Monotone.
    float last = 0.0f;
    for (float x = 0.0f; x < 110.0f; x += 0.37f) {
        const float c = pdf.cdf(x);
        EXPECT_GE(c, last);
        last = c;
    }
}

TEST(DiscretePdf, SamplesBeyondTheDomainLandInTheLastBin) {
    DiscretePdf pdf(10, 1.0f);
    pdf.add(0.05f);
    pdf.add(7.0f);
    pdf.add(std::numeric_limits<float>::quiet_NaN());  // ignored
    pdf.add(-1.0f);                                   // ignored
    pdf.finalize();
    EXPECT_EQ(pdf.count(), 2u);
    EXPECT_NEAR(pdf.cdf(0.1f), 0.5f, 1e-6);
    EXPECT_NEAR(pdf.cdf(0.95f), 0.75f, 1e-6);  // halfway through the last bin
}

TEST(PullLayer, AveragesTheMinimumConfidencePairsAndSkipsEmptyOnes) {
    PairLayer fine{cv::Mat(2, 4, CV_32F), cv::Mat(2, 4, CV_32F)};
    // Block 0: confidences 0.1, 0.1, 0.5 and one empty pair.
    fine.depth.at<float>(0, 0) = 1.0f;  fine.confidence.at<float>(0, 0) = 0.1f;
    fine.depth.at<float>(0, 1) = 2.0f;  fine.confidence.at<float>(0, 1) = 0.1f;
    fine.depth.at<float>(1, 0) = 9.0f;  fine.confidence.at<float>(1, 0) = 0.5f;
    fine.depth.at<float>(1, 1) = 0.0f;  fine.confidence.at<float>(1, 1) = 0.0f;
    // Block 1: all empty.
    for (int v = 0; v < 2; ++v)
        for (int u = 2; u < 4; ++u) fine.depth.at<float>(v, u) = 0.0f, fine.confidence.at<float>(v, u) = 0.0f;
    PairLayer coarse;
    pull_layer(fine, coarse, 0.0f);
    ASSERT_EQ(coarse.depth.cols, 2);
    ASSERT_EQ(coarse.depth.rows, 1);
    EXPECT_FLOAT_EQ(coarse.depth.at<float>(0, 0), 1.5f);
    EXPECT_FLOAT_EQ(coarse.confidence.at<float>(0, 0), 0.1f);
    EXPECT_EQ(coarse.depth.at<float>(0, 1), 0.0f);
    // A wide tolerance averages all three valid pairs.
    pull_layer(fine, coarse, 1.0f);
    EXPECT_FLOAT_EQ(coarse.depth.at<float>(0, 0), 4.0f);
}

TEST(PullLayer, OddSizesTakeEachEdgePixelOnce) {
    PairLayer fine{cv::Mat(3, 3, CV_32F, cv::Scalar(0.0f)), cv::Mat(3, 3, CV_32F, cv::Scalar(0.2f))};
    fine.depth.at<float>(2, 2) = 3.0f;
    fine.depth.at<float>(0, 2) = 1.0f;
    fine.depth.at<float>(1, 2) = 2.0f;
    PairLayer coarse;
    pull_layer(fine, coarse, 0.0f);
    ASSERT_EQ(coarse.depth.size(), cv::Size(2, 2));
    EXPECT_FLOAT_EQ(coarse.depth.at<float>(1, 1), 3.0f);
    EXPECT_FLOAT_EQ(coarse.depth.at<float>(0, 1), 1.5f);
}

TEST(PushLayer, FillsHolesFromTheParentOnlyInsideTheMask) {
    PairLayer coarse{cv::Mat(1, 2, CV_32F), cv::Mat(1, 2, CV_32F, cv::Scalar(0.3f))};
    coarse.depth.at<float>(0, 0) = 2.0f;
    coarse.depth.at<float>(0, 1) = 5.0f;
    PairLayer fine{cv::Mat(2, 4, CV_32F, cv::Scalar(0.0f)), cv::Mat(2, 4, CV_32F, cv::Scalar(1.0f))};
    fine.depth.at<float>(0, 0) = 1.0f;
    fine.confidence.at<float>(0, 0) = 0.5f;
    cv::Mat mask(2, 4, CV_8U, cv::Scalar(255));
    mask.at<uint8_t>(1, 3) = 0;
    PairLayer f1{fine.depth.clone(), fine.confidence.clone()};
    push_layer(coarse, f1, PushMode::kFill, mask);
    EXPECT_FLOAT_EQ(f1.depth.at<float>(0, 0), 1.0f);  // kept
    EXPECT_FLOAT_EQ(f1.depth.at<float>(1, 1), 2.0f);  // filled
    EXPECT_FLOAT_EQ(f1.confidence.at<float>(1, 1), 0.3f);
    EXPECT_FLOAT_EQ(f1.depth.at<float>(0, 3), 5.0f);
    EXPECT_FLOAT_EQ(f1.depth.at<float>(1, 3), 0.0f);  // outside the mask: nothing invented
    PairLayer f2{fine.depth.clone(), fine.confidence.clone()};
    push_layer(coarse, f2, PushMode::kBlend, mask);
    EXPECT_FLOAT_EQ(f2.depth.at<float>(0, 0), 0.5f * 1.0f + 0.5f * 2.0f);
}

TEST(SanitizeDepth, ReplacesNanInfAndOutOfRange) {
    cv::Mat d(1, 6, CV_32F);
    d.at<float>(0) = std::numeric_limits<float>::quiet_NaN();
    d.at<float>(1) = std::numeric_limits<float>::infinity();
    d.at<float>(2) = 0.1f;   // nearer than min
    d.at<float>(3) = 25.0f;  // farther than max
    d.at<float>(4) = 0.0f;   // already invalid, not counted
    d.at<float>(5) = 1.5f;
    EXPECT_EQ(sanitize_depth(d, 0.2f, 20.0f), 4);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(d.at<float>(i), 0.0f) << i;
    EXPECT_EQ(d.at<float>(5), 1.5f);
}

// A foreground square at 1.5 m with a hole in the middle and a background outside the mask.
struct HoleScene {
    cv::Mat color, depth, mask;
    HoleScene(int w = 64, int h = 48) {
        color = textured_color(w, h);
        depth = cv::Mat(h, w, CV_32F, cv::Scalar(3.0f));  // the wall
        mask = cv::Mat::zeros(h, w, CV_8U);
        cv::Rect fg(w / 4, h / 4, w / 2, h / 2);
        depth(fg).setTo(1.5f);
        mask(fg).setTo(255);
        depth(cv::Rect(w / 2 - w / 16, h / 2 - h / 12, w / 8, h / 6)).setTo(0.0f);  // the hole inside the mask
    }
};

TEST(PullPushFilter, FillsAHoleInsideTheMaskAndInventsNothingOutside) {
    HoleScene s;
    PullPushFilter f(PullPushParams{.levels = 6});
    cv::Mat out, conf;
    f.process(s.color, s.depth, s.mask, cv::Mat(), out, conf);
    for (int v = 0; v < out.rows; ++v) {
        for (int u = 0; u < out.cols; ++u) {
            const float d = out.at<float>(v, u);
            if (s.mask.at<uint8_t>(v, u) == 0) {
                EXPECT_EQ(d, 0.0f) << u << "," << v;
            } else {
                // Every foreground pixel has the figure's depth, never the wall's.
                EXPECT_NEAR(d, 1.5f, 1e-5) << u << "," << v;
            }
        }
    }
}

TEST(PullPushFilter, MaskWithoutAnyValidDepthStaysEmpty) {
    HoleScene s;
    s.depth.setTo(0.0f, s.mask);
    PullPushFilter f;
    cv::Mat out, conf;
    f.process(s.color, s.depth, s.mask, cv::Mat(), out, conf);
    EXPECT_EQ(cv::countNonZero(out), 0);
}

TEST(PullPushFilter, NanZeroAndOutOfRangeDepthAreFilledNotPassedOn) {
    HoleScene s;
    s.depth.at<float>(14, 18) = std::numeric_limits<float>::quiet_NaN();
    s.depth.at<float>(15, 40) = 0.05f;
    s.depth.at<float>(30, 20) = 99.0f;
    s.depth.at<float>(31, 21) = std::numeric_limits<float>::infinity();  // -inf is "too close" (R14)
    PullPushFilter f;
    cv::Mat out, conf;
    f.process(s.color, s.depth, s.mask, cv::Mat(), out, conf);
    for (auto [u, v] : {std::pair{18, 14}, {40, 15}, {20, 30}, {21, 31}}) {
        EXPECT_NEAR(out.at<float>(v, u), 1.5f, 1e-5) << u << "," << v;
    }
    EXPECT_EQ(cv::countNonZero(out != out), 0);  // no NaN anywhere
    cv::Mat conf_ok = (conf >= 0.0f) & (conf <= 1.0f);
    EXPECT_EQ(cv::countNonZero(conf_ok), conf.rows * conf.cols);
}

// Alternating depth 1.50 / 1.54 on a still figure with zero flow: frames 1..C only gather, then
// every pixel is corrected with the held distributions exactly as line 17 says.
TEST(PullPushFilter, DistributionsAreGatheredOverCFramesThenHeldAndUsed) {
    const int w = 32, h = 24;
    cv::Mat color = textured_color(w, h);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat flow = zero_flow(w, h);
    cv::RNG rng(7);
    PullPushParams p;
    p.warmup_frames = 3;
    p.levels = 1;  // no push mixing: every output pixel is exactly its layer-1 pair
    p.recursive = false;
    PullPushFilter f(p);
    cv::Mat out, conf, prev_raw;
    uint64_t alpha_count_at_hold = 0, depth_count_at_hold = 0;
    for (int i = 0; i < 8; ++i) {
        cv::Mat depth(h, w, CV_32F);
        rng.fill(depth, cv::RNG::UNIFORM, 1.45, 1.55);
        f.process(color, depth, mask, i == 0 ? cv::Mat() : flow, out, conf);
        if (i <= 3) {
            EXPECT_EQ(f.warmup_frames_done(), i);
            // Warm-up: depth passes unchanged.
            EXPECT_EQ(cv::norm(out, depth, cv::NORM_INF), 0.0) << i;
        }
        if (i == 3) {
            EXPECT_TRUE(f.distributions_held());
            alpha_count_at_hold = f.pdf_alpha().count();
            depth_count_at_hold = f.pdf_depth_diff().count();
            EXPECT_EQ(alpha_count_at_hold, uint64_t(3 * w * h));
            EXPECT_EQ(depth_count_at_hold, uint64_t(3 * w * h));
        }
        if (i > 3) {
            EXPECT_EQ(f.pdf_alpha().count(), alpha_count_at_hold) << "held after C frames";
            for (int v = 0; v < h; v += 5) {
                for (int u = 0; u < w; u += 5) {
                    const float d = depth.at<float>(v, u), dp = prev_raw.at<float>(v, u);
                    const float pd = f.pdf_depth_diff().cdf(std::fabs(d - dp));
                    EXPECT_NEAR(out.at<float>(v, u), (1 - pd) * d + pd * dp, 1e-5);
                    // Same colour, alpha 0: P_alpha is the share of alpha <= 0.
                    EXPECT_NEAR(conf.at<float>(v, u), f.pdf_alpha().cdf(0.0f), 1e-6);
                }
            }
            EXPECT_GT(cv::norm(out, depth, cv::NORM_INF), 0.0);
        }
        prev_raw = depth;
    }
}

// A missing depth with a valid precursor takes the precursor's depth (|d| -> infinity, P = 1).
TEST(PullPushFilter, HoleWithPrecursorTakesPrecursorDepthAfterWarmup) {
    const int w = 16, h = 16;
    cv::Mat color = textured_color(w, h);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat flow = zero_flow(w, h);
    PullPushParams p;
    p.warmup_frames = 1;
    p.levels = 1;
    p.hole_from_precursor = true;
    PullPushFilter f(p);
    cv::Mat out, conf;
    cv::Mat depth(h, w, CV_32F, cv::Scalar(2.0f));
    f.process(color, depth, mask, cv::Mat(), out, conf);
    depth.at<float>(0, 0) = 2.02f;
    f.process(color, depth, mask, flow, out, conf);  // gathers
    cv::Mat holey = depth.clone();
    holey.at<float>(5, 5) = 0.0f;
    f.process(color, holey, mask, flow, out, conf);
    EXPECT_FLOAT_EQ(out.at<float>(5, 5), 2.0f);
    // Without the option the hole stays empty in layer 1 (with one layer there is no push).
    p.hole_from_precursor = false;
    PullPushFilter g(p);
    g.process(color, depth, mask, cv::Mat(), out, conf);
    g.process(color, depth, mask, flow, out, conf);
    g.process(color, holey, mask, flow, out, conf);
    EXPECT_EQ(out.at<float>(5, 5), 0.0f);
}

TEST(PullPushFilter, FlowSelectsThePrecursorPixel) {
    // Frame 0 has depth 1.0 on its left half and 2.0 on its right half; frame 1 has 1.5 everywhere
    // and a flow pointing every pixel at the right half: with |d| far beyond anything seen in the
    // warm-up, P_|d| = 1 and the output is the precursor's depth, 2.0.
    const int w = 16, h = 8;
    cv::Mat color(h, w, CV_8UC3, cv::Scalar(100, 100, 100));
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    PullPushParams p;
    p.warmup_frames = 1;
    p.levels = 1;
    p.recursive = false;
    PullPushFilter f(p);
    cv::Mat out, conf;
    cv::Mat d0(h, w, CV_32F, cv::Scalar(1.0f));
    f.process(color, d0, mask, cv::Mat(), out, conf);
    f.process(color, d0, mask, zero_flow(w, h), out, conf);  // warm-up: |d| = 0 only
    cv::Mat d1(h, w, CV_32F, cv::Scalar(1.0f));
    d1(cv::Rect(w / 2, 0, w / 2, h)).setTo(2.0f);
    f.process(color, d1, mask, zero_flow(w, h), out, conf);  // corrected toward d0 = 1.0
    cv::Mat flow(h, w, CV_32FC2);
    for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) flow.at<cv::Vec2f>(v, u) = {float(w - 1 - u), 0.0f};
    cv::Mat d2(h, w, CV_32F, cv::Scalar(1.5f));
    f.process(color, d2, mask, flow, out, conf);
    EXPECT_NEAR(out.at<float>(3, 0), 2.0f, 1e-5);
}

TEST(PushLayer, KeepWithinLeavesUnmatchedPairsNearTheirParentUnblended) {
    PairLayer coarse{cv::Mat(1, 1, CV_32F, cv::Scalar(3.0f)), cv::Mat(1, 1, CV_32F, cv::Scalar(0.2f))};
    PairLayer fine{cv::Mat(2, 2, CV_32F, cv::Scalar(2.96f)), cv::Mat(2, 2, CV_32F, cv::Scalar(1.0f))};
    fine.depth.at<float>(0, 1) = 1.5f;        // confidence 1 but 1.5 m off its parent: a flying pixel
    fine.depth.at<float>(1, 0) = 2.9f;
    fine.confidence.at<float>(1, 0) = 0.5f;   // has a precursor: blended as before
    fine.depth.at<float>(1, 1) = 0.0f;        // a hole
    PairLayer old{fine.depth.clone(), fine.confidence.clone()};
    push_layer(coarse, fine, PushMode::kBlend, cv::Mat(), 0.05f);
    EXPECT_FLOAT_EQ(fine.depth.at<float>(0, 0), 2.96f);  // kept: confidence 1 would take 3.0
    EXPECT_FLOAT_EQ(fine.depth.at<float>(0, 1), 3.0f);   // outlier: takes the parent
    EXPECT_FLOAT_EQ(fine.depth.at<float>(1, 0), 0.5f * 2.9f + 0.5f * 3.0f);
    EXPECT_FLOAT_EQ(fine.depth.at<float>(1, 1), 3.0f);   // a hole is filled either way
    push_layer(coarse, old, PushMode::kBlend, cv::Mat(), 0.0f);  // off: the old reading
    EXPECT_FLOAT_EQ(old.depth.at<float>(0, 0), 3.0f);
}

// R10: a precursor whose depth differs by more than max_depth_jump_m is another surface (or the
// figure moved in depth): the pixel keeps its measured depth with confidence 1, where the paper's
// line 17 alone would pin it to the precursor's depth (P_|d| = 1).
TEST(PullPushFilter, DepthJumpBeyondTheLimitMeansNoPrecursor) {
    const int w = 16, h = 8;
    cv::Mat color = textured_color(w, h);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat flow = zero_flow(w, h);
    auto run = [&](float max_jump, cv::Mat& out, cv::Mat& conf) {
        PullPushParams p;
        p.warmup_frames = 1;
        p.levels = 1;
        p.max_depth_jump_m = max_jump;
        PullPushFilter f(p);
        cv::Mat d0(h, w, CV_32F, cv::Scalar(1.0f));
        f.process(color, d0, mask, cv::Mat(), out, conf);
        f.process(color, d0, mask, flow, out, conf);  // warm-up: |d| = 0 only
        cv::Mat d2(h, w, CV_32F, cv::Scalar(1.05f));
        d2(cv::Rect(w / 2, 0, w / 2, h)).setTo(1.5f);
        f.process(color, d2, mask, flow, out, conf);
    };
    cv::Mat out, conf;
    run(0.1f, out, conf);
    EXPECT_NEAR(out.at<float>(3, 2), 1.0f, 1e-5);   // |d| 0.05 <= 0.1: line 17, P_|d| = 1
    EXPECT_LT(conf.at<float>(3, 2), 1.0f);
    EXPECT_NEAR(out.at<float>(3, 12), 1.5f, 1e-5);  // |d| 0.5 > 0.1: no precursor, raw depth
    EXPECT_FLOAT_EQ(conf.at<float>(3, 12), 1.0f);
    run(0.0f, out, conf);                            // off: the paper's line 17
    EXPECT_NEAR(out.at<float>(3, 12), 1.0f, 1e-5);
}

// R11: measured pixels without a precursor (here: frame 0, all of them) keep their depth through
// the push instead of being flattened to the coarse average; holes are still filled.
TEST(PullPushFilter, UnmatchedMeasuredPixelsKeepTheirDepthInThePush) {
    const int w = 16, h = 16;
    cv::Mat color = textured_color(w, h);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat depth = sloped_depth_with_hole(w, h, 1.0f, 0.01f);  // a gentle slope
    depth.at<float>(3, 3) = 2.5f;  // a flying pixel
    PullPushParams p;
    p.levels = 5;
    p.push_keep_within_m = 0.1f;
    p.warmup_output_fill = false;  // frame 0 shows the blend push (R13 would publish the fill push)
    PullPushFilter f(p);
    cv::Mat out, conf;
    f.process(color, depth, mask, cv::Mat(), out, conf);
    EXPECT_FLOAT_EQ(out.at<float>(5, 0), 1.0f);
    EXPECT_FLOAT_EQ(out.at<float>(5, 15), 1.15f);
    EXPECT_NEAR(out.at<float>(8, 8), 1.08f, 0.05f);  // the hole is filled from the figure
    EXPECT_LT(out.at<float>(3, 3), 1.3f);            // the outlier is not kept
    p.push_keep_within_m = 0.0f;                      // the old reading: the slope is flattened
    PullPushFilter g(p);
    g.process(color, depth, mask, cv::Mat(), out, conf);
    EXPECT_GT(std::fabs(out.at<float>(5, 0) - 1.0f), 0.03f);
}

// R12: frame 0 and the warm-up frames (no correction, every confidence 1) are a plain pull-push:
// measured pixels pass unchanged and only the gaps are filled; the blend push would flatten them.
TEST(PullPushFilter, WarmupFramesAreAPlainFillingPullPush) {
    const int w = 16, h = 16;
    cv::Mat color = textured_color(w, h);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat depth = sloped_depth_with_hole(w, h, 0.3f, 0.02f);  // a close slope
    PullPushParams p;
    p.levels = 5;
    p.warmup_frames = 2;
    p.warmup_fill_only = true;
    PullPushFilter f(p);
    cv::Mat out, conf, mask_measured = depth > 0.0f;
    for (int i = 0; i < 3; ++i) {  // frame 0 and two warm-up frames
        f.process(color, depth, mask, i == 0 ? cv::Mat() : zero_flow(w, h), out, conf);
        EXPECT_EQ(cv::norm(out, depth, cv::NORM_INF, mask_measured), 0.0) << i;
        EXPECT_NEAR(out.at<float>(8, 8), 0.46f, 0.03f) << i;
    }
    p.warmup_fill_only = false;
    p.warmup_output_fill = false;  // the old reading: frame 0 comes out flat
    PullPushFilter g(p);
    g.process(color, depth, mask, cv::Mat(), out, conf);
    EXPECT_GT(std::fabs(out.at<float>(5, 0) - 0.3f), 0.1f);
}

// R13 (the default): the uncorrected frames publish the plain filling pull-push, but the state
// the next frame reads is the blend push's, so everything after the warm-up is what it was with
// warmup_output_fill off (R12 measured that a fill-only state is worse after the warm-up).
TEST(PullPushFilter, WarmupPublishesTheFillingPushAndKeepsTheBlendState) {
    const int w = 16, h = 16;
    cv::Mat color = textured_color(w, h);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat depth = sloped_depth_with_hole(w, h, 0.3f, 0.02f);
    PullPushParams p;
    p.levels = 5;
    p.warmup_frames = 2;
    PullPushParams old = p;
    old.warmup_output_fill = false;
    PullPushFilter f(p), g(old);
    cv::Mat out, conf, out_old, conf_old, mask_measured = depth > 0.0f;
    for (int i = 0; i < 6; ++i) {  // frame 0, two warm-up frames, three corrected frames
        cv::Mat flow = i == 0 ? cv::Mat() : zero_flow(w, h);
        cv::Mat d = depth.clone();
        if (i % 2) d += 0.01f;  // measured depth that changes a little
        d.at<float>(8, 8) = 0.0f;
        f.process(color, d, mask, flow, out, conf);
        g.process(color, d, mask, flow, out_old, conf_old);
        if (i < 3) {
            EXPECT_EQ(cv::norm(out, d, cv::NORM_INF, mask_measured), 0.0) << i;
            EXPECT_NEAR(out.at<float>(8, 8), 0.47f, 0.03f) << i;
            EXPECT_GT(cv::norm(out_old, d, cv::NORM_INF, mask_measured), 0.1) << i;  // flat
        } else {
            EXPECT_EQ(cv::norm(out, out_old, cv::NORM_INF), 0.0) << i;
        }
    }
}

TEST(PullPushFilter, ResetsOnSizeChange) {
    PullPushFilter f(PullPushParams{.warmup_frames = 2});
    HoleScene a(64, 48);
    cv::Mat out, conf;
    f.process(a.color, a.depth, a.mask, cv::Mat(), out, conf);
    f.process(a.color, a.depth, a.mask, zero_flow(64, 48), out, conf);
    EXPECT_EQ(f.warmup_frames_done(), 1);
    HoleScene b(32, 24);
    f.process(b.color, b.depth, b.mask, cv::Mat(), out, conf);
    EXPECT_EQ(f.frame_index(), 1);
    EXPECT_EQ(f.warmup_frames_done(), 0);
    EXPECT_EQ(out.size(), cv::Size(32, 24));
}


// The pull and push over the mask's box and its ancestors against every layer in full
// (whole_layers): the same depth and confidence in every frame of a walking figure, through the
// warm-up (frame 0, the C gathering frames) and the corrected frames after it, with an empty
// frame in the sequence and the figure across the image border, for the default reading and for
// the fill push with the optional rules on.
// The readings of Algorithm 1 the equality tests run: 0 the defaults (5 warm-up frames), 1 fill
// push with holes from the precursor and a depth-jump bound, 2 keep-within with a fill-only
// warm-up over 6 layers, 3 not recursive.
PullPushParams variant_params(int variant) {
    PullPushParams p;
    p.warmup_frames = 5;
    if (variant == 1) {
        p.push_mode = PushMode::kFill;
        p.hole_from_precursor = true;
        p.max_depth_jump_m = 0.05f;
    }
    if (variant == 2) {
        p.push_keep_within_m = 0.01f;
        p.warmup_fill_only = true;
        p.levels = 6;
    }
    if (variant == 3) p.recursive = false;
    return p;
}

TEST(PullPushFilter, MaskBoxGivesTheOutputOfWholeLayers) {
    for (int variant = 0; variant < 3; ++variant) {
        const PullPushParams p = variant_params(variant);
        PullPushParams whole = p;
        whole.whole_layers = true;
        PullPushFilter box_filter(p), whole_filter(whole);
        int compared = 0;
        for (int i = 0; i < 14; ++i) {
            const testing::FigureFrame f = testing::figure_frame(i, variant == 2, 7, uint32_t(variant + 1));
            const cv::Mat flow = i == 0 ? cv::Mat() : f.flow;
            cv::Mat d_box, c_box, d_whole, c_whole;
            box_filter.process(f.color, f.depth, f.mask, flow, d_box, c_box);
            whole_filter.process(f.color, f.depth, f.mask, flow, d_whole, c_whole);
            EXPECT_EQ(cv::norm(d_box, d_whole, cv::NORM_INF), 0.0) << "variant " << variant << " frame " << i;
            EXPECT_EQ(cv::norm(c_box, c_whole, cv::NORM_INF), 0.0) << "variant " << variant << " frame " << i;
            if (i != 7) {
                // Something was filtered: holes filled, so more depth than measured.
                EXPECT_GT(cv::countNonZero(d_box), cv::countNonZero(f.depth)) << "variant " << variant << " frame " << i;
            }
            ++compared;
        }
        EXPECT_TRUE(box_filter.distributions_held());
        EXPECT_EQ(compared, 14);
    }
}


// The output planes are reused from frame to frame once the caller has let go of them (the
// node's pattern: a fresh Output per frame), and never while the caller still holds them.
TEST(PullPushFilter, OutputPlanesAreReusedOnlyWhenTheCallerLetGoOfThem) {
    PullPushFilter f;
    const testing::FigureFrame f0 = testing::figure_frame(0), f1 = testing::figure_frame(1),
                               f2 = testing::figure_frame(2), f3 = testing::figure_frame(3);
    const uchar* first = nullptr;
    {
        cv::Mat d, c;
        f.process(f0.color, f0.depth, f0.mask, cv::Mat(), d, c);
        first = d.data;
    }
    cv::Mat kept, kept_copy;
    {
        cv::Mat d, c;
        f.process(f1.color, f1.depth, f1.mask, f1.flow, d, c);
        EXPECT_EQ(d.data, first);  // the first frame's plane, let go of, is written again
        kept = d;
        kept_copy = d.clone();
    }
    cv::Mat d2, c2;
    f.process(f2.color, f2.depth, f2.mask, f2.flow, d2, c2);
    EXPECT_NE(d2.data, kept.data);  // still held: the next frame gets a plane of its own
    EXPECT_EQ(cv::norm(kept, kept_copy, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(d2, kept_copy, cv::NORM_INF), 0.0);  // the frames do differ
    // The same output as a filter that allocates every plane: a second filter fed the same frames
    // into Mats it keeps.
    PullPushFilter g;
    std::vector<cv::Mat> keep_all;
    cv::Mat d3_ref;
    for (const testing::FigureFrame* fr : {&f0, &f1, &f2, &f3}) {
        cv::Mat d, c;
        g.process(fr->color, fr->depth, fr->mask, fr == &f0 ? cv::Mat() : fr->flow, d, c);
        keep_all.push_back(d);
        d3_ref = d;
    }
    cv::Mat d3, c3;
    f.process(f3.color, f3.depth, f3.mask, f3.flow, d3, c3);
    EXPECT_EQ(cv::norm(d3, d3_ref, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace holo::tdf

namespace holo::tdf {

namespace previous_check {

bool same_bits(const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type()) return false;
    for (int v = 0; v < a.rows; ++v)
        if (std::memcmp(a.ptr(v), b.ptr(v), a.cols * a.elemSize()) != 0) return false;
    return true;
}

// The figure with what a live camera adds around and inside it: a wall behind it (2.5 m) with
// NaN, too-close codes (< 0) and out-of-range values, too-close codes inside the mask, and with
// `wild` a flow that sends many predecessors outside frame i-1's mask and its box.
testing::FigureFrame live_frame(int i, int variant, bool wild) {
    testing::FigureFrame f = testing::figure_frame(i, variant == 2, 7, uint32_t(variant + 1));
    cv::RNG rng(uint32_t(1000 + i));
    for (int v = 0; v < f.depth.rows; ++v)
        for (int u = 0; u < f.depth.cols; ++u) {
            float& d = f.depth.at<float>(v, u);
            const float r = rng.uniform(0.0f, 1.0f);
            if (f.mask.at<uint8_t>(v, u) == 0) {
                d = r < 0.01f   ? std::numeric_limits<float>::quiet_NaN()
                    : r < 0.02f ? -1.0f
                    : r < 0.03f ? 50.0f
                                : 2.5f;
            } else if (r < 0.01f) {
                d = -1.0f;
            }
            if (wild) {
                cv::Vec2f& fl = f.flow.at<cv::Vec2f>(v, u);
                fl += cv::Vec2f(rng.uniform(-30.0f, 30.0f), rng.uniform(-30.0f, 30.0f));
            }
        }
    return f;
}

}  // namespace previous_check

// prepare_depth() is resolve_too_close() then sanitize_depth() on a copy, in one pass.
TEST(PrepareDepth, EqualsResolveThenSanitizeOnACopy) {
    for (float prior : {0.2f, 0.0f}) {
        const testing::FigureFrame f = previous_check::live_frame(3, 0, false);
        cv::Mat want = f.depth.clone(), want_taken;
        const int want_close = resolve_too_close(want, f.mask, prior, &want_taken);
        const int want_sanitized = sanitize_depth(want, 0.2f, 10.0f, want_taken);
        cv::Mat got, taken;
        int got_close = -1, got_sanitized = -1;
        prepare_depth(f.depth, f.mask, prior, 0.2f, 10.0f, got, taken, &got_close, &got_sanitized);
        EXPECT_TRUE(previous_check::same_bits(got, want)) << "prior " << prior;
        EXPECT_TRUE(previous_check::same_bits(taken, want_taken)) << "prior " << prior;
        EXPECT_EQ(got_close, want_close);
        EXPECT_EQ(got_sanitized, want_sanitized);
        EXPECT_GT(want_sanitized, 1000);  // the NaN and out-of-range values of the wall
        if (prior > 0.0f) EXPECT_GT(want_close, 100);
    }
}

// The filter that writes into the caller's planes, keeps frame i-1 over the mask's box only and
// prepares the depth in one pass gives, bit for bit, the output of the filter without those
// savings (tests/pull_push_previous.*) in every frame: warm-up and corrected frames, an empty
// frame, the figure across the border, predecessors sent outside frame i-1's box, three readings
// of Algorithm 1, with process() and with process_into() strided planes.
TEST(PullPushFilter, EqualsThePreviousFilterFrameByFrame) {
    for (int variant = 0; variant < 4; ++variant) {
        const PullPushParams p = variant_params(variant);  // the previous filter takes the same parameters
        PullPushFilter now(p), into(p);
        tdf_previous::PullPushFilter before(p);
        cv::Mat slot(360 + 4, 640 + 8, CV_32FC2, cv::Scalar(7.0f, 7.0f));  // two planes side by side, padded rows
        for (int i = 0; i < 14; ++i) {
            const testing::FigureFrame f = previous_check::live_frame(i, variant, variant >= 2);
            const cv::Mat flow = i == 0 ? cv::Mat() : f.flow;
            cv::Mat d_now, c_now, d_before, c_before;
            now.process(f.color, f.depth, f.mask, flow, d_now, c_now);
            before.process(f.color, f.depth, f.mask, flow, d_before, c_before);
            cv::Mat planes = slot(cv::Rect(2, 2, 640, 360));
            cv::Mat d_into(360, 640, CV_32F, planes.data, planes.step), c_into(360, 640, CV_32F, planes.data + 640 * 4, planes.step);
            into.process_into(f.color, f.depth, f.mask, flow, d_into, c_into);
            EXPECT_TRUE(previous_check::same_bits(d_now, d_before)) << "variant " << variant << " frame " << i;
            EXPECT_TRUE(previous_check::same_bits(c_now, c_before)) << "variant " << variant << " frame " << i;
            EXPECT_TRUE(previous_check::same_bits(d_into, d_before)) << "variant " << variant << " frame " << i;
            EXPECT_TRUE(previous_check::same_bits(c_into, c_before)) << "variant " << variant << " frame " << i;
            EXPECT_EQ(now.last_sanitized(), before.last_sanitized());
            EXPECT_EQ(now.last_too_close(), before.last_too_close());
            if (i != 7) EXPECT_GT(cv::countNonZero(d_now > 0.0f), cv::countNonZero(f.depth > 0.0f & f.mask)) << i;
        }
        EXPECT_TRUE(now.distributions_held());
    }
}

}  // namespace holo::tdf
