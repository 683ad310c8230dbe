// Closed-form checks of the evaluation metrics: each expected value is worked out by hand in the
// comment beside it.
#include "shared/eval/metrics.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace holo::eval {
namespace {

cv::Mat rgb(int w, int h, cv::Vec3f c) { return cv::Mat(h, w, CV_32FC3, cv::Scalar(c[0], c[1], c[2])); }
cv::Mat depth(int w, int h, float d) { return cv::Mat(h, w, CV_32FC1, cv::Scalar(d)); }

TEST(Display, SrgbCurveAndClamp) {
    cv::Mat lin(1, 4, CV_32FC3);
    lin.at<cv::Vec3f>(0, 0) = {0.0f, 1.0f, 2.0f};
    lin.at<cv::Vec3f>(0, 1) = {0.5f, 0.002f, -1.0f};
    lin.at<cv::Vec3f>(0, 2) = {NAN, 0.25f, 0.25f};
    lin.at<cv::Vec3f>(0, 3) = {0.25f, 0.25f, 0.25f};
    cv::Mat d = to_display(lin);
    EXPECT_FLOAT_EQ(d.at<cv::Vec3f>(0, 0)[0], 0.0f);
    EXPECT_NEAR(d.at<cv::Vec3f>(0, 0)[1], 1.0f, 1e-6);
    EXPECT_NEAR(d.at<cv::Vec3f>(0, 0)[2], 1.0f, 1e-6);          // clamped
    EXPECT_NEAR(d.at<cv::Vec3f>(0, 1)[0], 0.735357f, 1e-5);     // 1.055 * 0.5^(1/2.4) - 0.055
    EXPECT_NEAR(d.at<cv::Vec3f>(0, 1)[1], 12.92f * 0.002f, 1e-6);  // linear toe
    EXPECT_FLOAT_EQ(d.at<cv::Vec3f>(0, 1)[2], 0.0f);
    EXPECT_FLOAT_EQ(d.at<cv::Vec3f>(0, 2)[0], 0.0f);            // NaN -> 0, never propagates
    cv::Mat e = to_display(lin, 2.0f);                           // exposure 2: 0.25 -> 0.5
    EXPECT_NEAR(e.at<cv::Vec3f>(0, 3)[0], 0.735357f, 1e-5);
    cv::Mat b = to_8bit(d);
    EXPECT_EQ(b.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 255, 255));
    EXPECT_EQ(b.at<cv::Vec3b>(0, 1)[0], 188);                    // round(0.735357 * 255) = 188
}

TEST(DynamicRegion, ThresholdOnEuclideanDistanceInsideCoverage) {
    cv::Mat gs = rgb(4, 1, {0.5f, 0.5f, 0.5f});
    cv::Mat g = gs.clone();
    g.at<cv::Vec3f>(0, 0) += cv::Vec3f(0.3f, 0.0f, 0.0f);    // distance 0.3 -> in
    g.at<cv::Vec3f>(0, 1) += cv::Vec3f(0.1f, 0.1f, 0.1f);    // sqrt(0.03) = 0.173 -> out
    g.at<cv::Vec3f>(0, 2) += cv::Vec3f(0.12f, 0.12f, 0.12f); // sqrt(0.0432) = 0.208 -> in
    g.at<cv::Vec3f>(0, 3) += cv::Vec3f(0.0f, 0.0f, 0.5f);    // in, but outside coverage below
    cv::Mat all = dynamic_region(g, gs, cv::Mat());
    EXPECT_EQ(all.at<uint8_t>(0, 0), 255);
    EXPECT_EQ(all.at<uint8_t>(0, 1), 0);
    EXPECT_EQ(all.at<uint8_t>(0, 2), 255);
    EXPECT_EQ(all.at<uint8_t>(0, 3), 255);
    cv::Mat cov(1, 4, CV_8UC1, cv::Scalar(255));
    cov.at<uint8_t>(0, 3) = 0;
    cv::Mat in_cov = dynamic_region(g, gs, cov);
    EXPECT_EQ(cv::countNonZero(in_cov), 2);
    EXPECT_EQ(in_cov.at<uint8_t>(0, 3), 0);
}

TEST(RegionMse, ConstantOffsetAndMask) {
    cv::Mat a = rgb(10, 10, {0.1f, 0.2f, 0.3f});
    cv::Mat b = rgb(10, 10, {0.2f, 0.4f, 0.5f});   // squared distance 0.01 + 0.04 + 0.04 = 0.09
    RegionError all = mse_in_region(a, b, cv::Mat());
    EXPECT_EQ(all.pixels, 100u);
    EXPECT_NEAR(all.mse, 0.09, 1e-7);
    cv::Mat mask(10, 10, CV_8UC1, cv::Scalar(0));
    mask(cv::Rect(0, 0, 5, 10)).setTo(255);
    b(cv::Rect(5, 0, 5, 10)).setTo(cv::Scalar(9, 9, 9));  // outside the mask: ignored
    RegionError half = mse_in_region(a, b, mask);
    EXPECT_EQ(half.pixels, 50u);
    EXPECT_NEAR(half.mse, 0.09, 1e-7);
    RegionError none = mse_in_region(a, b, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)));
    EXPECT_EQ(none.pixels, 0u);
    EXPECT_TRUE(std::isnan(none.mse));  // no region is "no data", not "no error"
    cv::Mat err = squared_error_image(a, b);
    EXPECT_NEAR(err.at<float>(0, 0), 0.09f, 1e-6);
}

TEST(RegionMse, PoolWeightsByPixels) {
    RegionError p[3];
    p[0] = {0.1, 10, 1.0};
    p[1] = {0.4, 30, 12.0};
    p[2] = {NAN, 0, 0.0};
    RegionError r = pool(p);
    EXPECT_EQ(r.pixels, 40u);
    EXPECT_NEAR(r.mse, 13.0 / 40.0, 1e-12);  // not the mean of the two MSEs (0.25)
}

TEST(TemporalMse, EquationTwoOverAdjacentPairs) {
    TemporalMse t;
    EXPECT_TRUE(std::isnan(t.mse_prime_cm2()));
    t.add(depth(4, 4, 1.00f));
    t.add(depth(4, 4, 1.01f));   // 1 cm -> 1 cm^2
    t.add(depth(4, 4, 1.04f));   // 3 cm -> 9 cm^2
    EXPECT_EQ(t.pairs(), 2u);
    EXPECT_NEAR(t.last_pair_cm2(), 9.0, 1e-3);
    EXPECT_NEAR(t.mse_prime_cm2(), 5.0, 1e-3);  // (1 + 9) / (n - 1) with n = 3
}

TEST(TemporalMse, InvalidAndMaskedPixelsAreExcludedAndGapsCounted) {
    TemporalMse t;
    cv::Mat a = depth(2, 1, 2.0f), b = depth(2, 1, 2.0f);
    b.at<float>(0, 1) = 0.0f;       // invalid in frame 2: pixel 1 leaves the pair
    a.at<float>(0, 0) = 2.02f;      // pixel 0 moves 2 cm -> 4 cm^2
    t.add(a);
    t.add(b);
    EXPECT_NEAR(t.mse_prime_cm2(), 4.0, 1e-3);
    cv::Mat m(1, 2, CV_8UC1, cv::Scalar(0));
    t.add(depth(2, 1, 5.0f), m);    // mask empty: no common pixel, pair skipped
    EXPECT_EQ(t.skipped_pairs(), 1u);
    EXPECT_TRUE(std::isnan(t.last_pair_cm2()));
    t.break_sequence();
    t.add(depth(2, 1, 9.0f));       // pairs with nothing after the break
    EXPECT_EQ(t.pairs(), 1u);
    EXPECT_NEAR(t.mse_prime_cm2(), 4.0, 1e-3);
}

TEST(DepthAccuracy, RmseToleranceBandsAndFillRate) {
    cv::Mat gt = depth(6, 1, 2.0f);
    cv::Mat est = depth(6, 1, 2.0f);
    const float err[6] = {0.005f, 0.015f, 0.03f, 0.1f, 0.0f, 0.0f};
    for (int u = 0; u < 4; ++u) est.at<float>(0, u) = 2.0f + err[u];
    est.at<float>(0, 4) = 0.0f;      // hole: counts against fill rate only
    gt.at<float>(0, 5) = 0.0f;       // no ground truth: ignored entirely
    DepthAccuracy a = depth_accuracy(est, gt, cv::Mat());
    EXPECT_EQ(a.reference_pixels, 5u);
    EXPECT_EQ(a.filled_pixels, 4u);
    EXPECT_NEAR(a.fill_rate(), 0.8, 1e-12);
    EXPECT_NEAR(a.frac_within_1cm(), 0.25, 1e-12);
    EXPECT_NEAR(a.frac_within_2cm(), 0.5, 1e-12);
    EXPECT_NEAR(a.frac_within_5cm(), 0.75, 1e-12);
    double ms = (0.005 * 0.005 + 0.015 * 0.015 + 0.03 * 0.03 + 0.1 * 0.1) / 4.0;
    EXPECT_NEAR(a.rmse_m(), std::sqrt(ms), 1e-6);
    DepthAccuracy sum = a;
    sum += a;
    EXPECT_NEAR(sum.rmse_m(), a.rmse_m(), 1e-9);
    EXPECT_EQ(sum.reference_pixels, 10u);
    cv::Mat mask(1, 6, CV_8UC1, cv::Scalar(0));
    DepthAccuracy none = depth_accuracy(est, gt, mask);
    EXPECT_TRUE(std::isnan(none.fill_rate()));
    EXPECT_TRUE(std::isnan(none.rmse_m()));
}

TEST(Timing, MeanMedianP95Fps) {
    std::vector<double> ms;
    for (int i = 1; i <= 100; ++i) ms.push_back(i);
    ms.push_back(NAN);
    TimingStats s = timing_stats(ms);
    EXPECT_EQ(s.count, 100u);
    EXPECT_DOUBLE_EQ(s.mean_ms, 50.5);
    EXPECT_DOUBLE_EQ(s.median_ms, 50.5);
    EXPECT_NEAR(s.p95_ms, 95.05, 1e-9);   // position 0.95 * 99 = 94.05 -> 95 + 0.05
    EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
    EXPECT_NEAR(s.fps(), 1000.0 / 50.5, 1e-12);
    EXPECT_EQ(timing_stats({}).fps(), 0.0);
}

TEST(Pareto, NonDominatedByTime) {
    std::vector<TradeoffPoint> p = {
        {10, 0.5}, {5, 1.0}, {20, 0.2}, {15, 0.6} /*dominated by 10*/, {5, 2.0} /*by 5,1*/,
        {30, 0.2} /*same error, slower*/, {NAN, 0.01}, {40, 0.1}, {10, 0.5} /*duplicate*/};
    std::vector<size_t> f = pareto_front(p);
    EXPECT_EQ(f, (std::vector<size_t>{1, 0, 2, 7}));
}

TEST(LogLog, ExactOnPowerLawAndNoExtrapolation) {
    std::vector<double> x = {1, 10, 100}, y = {10, 1, 0.1};   // y = 10 / x
    EXPECT_NEAR(*interpolate_loglog(x, y, 3.0), 10.0 / 3.0, 1e-9);
    EXPECT_NEAR(*interpolate_loglog(x, y, 100.0), 0.1, 1e-12);
    EXPECT_FALSE(interpolate_loglog(x, y, 0.5));
    EXPECT_FALSE(interpolate_loglog(x, y, 101.0));
}

TEST(Mcpt, SpeedupAndMseRatioOnPowerLaw) {
    // MCPT: MSE = 1 / t (error halves when time doubles). Ours: 10 ms at MSE 0.01.
    std::vector<TradeoffPoint> mcpt = {{400, 1.0 / 400}, {1, 1.0}, {25, 1.0 / 25}, {100, 0.01}};
    McptComparison c = compare_to_mcpt(10.0, 0.01, mcpt);
    ASSERT_TRUE(c.mcpt_time_at_our_mse_ms && c.mcpt_mse_at_our_time);
    EXPECT_NEAR(*c.mcpt_time_at_our_mse_ms, 100.0, 1e-6);  // MCPT needs 100 ms for MSE 0.01
    EXPECT_NEAR(*c.speedup(), 10.0, 1e-6);
    EXPECT_NEAR(*c.mcpt_mse_at_our_time, 0.1, 1e-9);       // MCPT's MSE at 10 ms
    EXPECT_NEAR(*c.mse_ratio(), 10.0, 1e-6);
    // Ours better than MCPT's best: no crossing inside the sweep, reported as missing.
    McptComparison out = compare_to_mcpt(0.5, 1e-5, mcpt);
    EXPECT_FALSE(out.mcpt_time_at_our_mse_ms);
    EXPECT_FALSE(out.mcpt_mse_at_our_time);
    EXPECT_FALSE(out.speedup());
}

TEST(Mcpt, NoisyCurveIsMadeMonotone) {
    // A noisy uptick at 50 ms must not create a second crossing.
    std::vector<TradeoffPoint> mcpt = {{10, 0.1}, {50, 0.12}, {100, 0.01}};
    McptComparison c = compare_to_mcpt(5.0, 0.05, mcpt);
    ASSERT_TRUE(c.mcpt_time_at_our_mse_ms);
    // Running minimum: (10, 0.1) (50, 0.1) (100, 0.01) -> crossing between 50 and 100.
    double s = std::log(0.05 / 0.1) / std::log(0.01 / 0.1);
    EXPECT_NEAR(*c.mcpt_time_at_our_mse_ms, std::exp(std::log(50.0) + s * std::log(2.0)), 1e-9);
}

TEST(Series, SummaryAndSettling) {
    std::vector<double> e = {0.1, 0.1, 5.0, 4.0, 0.5, 0.05, 2.0, 0.05, 0.05, 0.05, NAN};
    SeriesSummary s = summarize(e);
    EXPECT_EQ(s.finite, 10u);
    EXPECT_DOUBLE_EQ(s.max, 5.0);
    // From frame 2 (the event), the error stays <= 0.1 for 3 frames starting at frame 7.
    EXPECT_EQ(frames_until_settled(e, 2, 0.1, 3), std::optional<size_t>(5));
    EXPECT_EQ(frames_until_settled(e, 2, 0.1, 1), std::optional<size_t>(3));
    EXPECT_FALSE(frames_until_settled(e, 2, 0.01, 1));
}

TEST(ViewSheet, CellsSideBySideRowsStackedEnlargedInBgr) {
    cv::Mat red(2, 3, CV_32FC3, cv::Scalar(1.0f, 0.0f, 0.0f));  // linear RGB: display red
    cv::Mat mask(2, 3, CV_8UC1, cv::Scalar(128));
    const cv::Mat sheet = view_sheet({{red, mask}, {mask, red}}, 2);
    ASSERT_EQ(sheet.type(), CV_8UC3);
    EXPECT_EQ(sheet.cols, 2 * 6);
    EXPECT_EQ(sheet.rows, 2 * 4);
    EXPECT_EQ(sheet.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));        // red, as BGR
    EXPECT_EQ(sheet.at<cv::Vec3b>(0, 6), cv::Vec3b(128, 128, 128));    // the mask, grey
    EXPECT_EQ(sheet.at<cv::Vec3b>(7, 11), cv::Vec3b(0, 0, 255));       // second row, second cell
}

}  // namespace
}  // namespace holo::eval
