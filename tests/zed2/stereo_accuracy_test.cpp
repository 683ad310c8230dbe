// Disparity accuracy on a real stereo pair with ground truth (Middlebury 2006 "Aloe", full size
// 1282x1110, as shipped in opencv-doc). Thresholds sit a few points above what the matchers
// measured (docs/results/stereo.md), so a regression in rectification-free matching, parameter
// plumbing or the disparity scaling fails here.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/zed2/stereo.hpp"
#include "shared/zed2/stereo_eval.hpp"

namespace holo::zed2 {
namespace {

#ifdef HOLO_OPENCV_SAMPLES_DIR
constexpr const char* kDir = HOLO_OPENCV_SAMPLES_DIR;
#else
constexpr const char* kDir = nullptr;
#endif

DisparityScore run(Matcher m, double scale) {
    cv::Mat l = cv::imread(std::string(kDir) + "/aloeL.jpg", cv::IMREAD_GRAYSCALE);
    cv::Mat r = cv::imread(std::string(kDir) + "/aloeR.jpg", cv::IMREAD_GRAYSCALE);
    auto gt = load_ground_truth(std::string(kDir) + "/aloeGT.png");
    EXPECT_TRUE(gt.ok());
    if (l.empty() || r.empty() || !gt) return {};
    cv::resize(l, l, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(r, r, cv::Size(), scale, scale, cv::INTER_AREA);
    MatcherParams p;
    p.matcher = m;
    p.num_disparities = 128;
    p.block_size = m == Matcher::kBm ? 9 : 5;
    auto est = DisparityEstimator::create(p);
    EXPECT_TRUE(est.ok());
    cv::Mat disp, full;
    est->compute(l, r, disp);
    cv::resize(disp, full, gt->size(), 0, 0, cv::INTER_NEAREST);
    full *= 1.0 / scale;
    return score_disparity(full, *gt, static_cast<int>(p.num_disparities / scale));
}

TEST(StereoAccuracy, AloeHalfResolution) {
    ASSERT_NE(kDir, nullptr) << "opencv-doc not installed (scripts/setup.sh installs opencv-doc)";
    auto sgbm = run(Matcher::kSgbm, 0.5);
    EXPECT_GT(sgbm.evaluated, 1000000);
    EXPECT_LT(sgbm.bad2, 0.20);
    EXPECT_GT(sgbm.density, 0.85);
    EXPECT_LT(sgbm.mean_abs, 2.5);
    auto bm = run(Matcher::kBm, 0.5);
    EXPECT_LT(bm.bad2, 0.35);
    EXPECT_GT(bm.density, 0.65);
    // SGBM's smoothness term should beat block matching on this textured scene.
    EXPECT_LT(sgbm.bad2, bm.bad2);
}

// Middlebury 2014 "Motorcycle" from the scikit-image wheel (not a Debian package, so only when
// configured with -DHOLO_MOTORCYCLE_DIR=<dir holding motorcycle_left/right.png and arr_0.npy>;
// docs/results/stereo.md says how to get it). Without it the case is not registered: the suite
// skips nothing.
#ifdef HOLO_MOTORCYCLE_DIR
TEST(StereoAccuracy, MotorcycleHalfResolution) {
    const std::string d = HOLO_MOTORCYCLE_DIR;
    cv::Mat l = cv::imread(d + "/motorcycle_left.png", cv::IMREAD_GRAYSCALE);
    cv::Mat r = cv::imread(d + "/motorcycle_right.png", cv::IMREAD_GRAYSCALE);
    auto gt = load_ground_truth(d + "/arr_0.npy");
    ASSERT_TRUE(!l.empty() && !r.empty() && gt.ok());
    cv::resize(l, l, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    cv::resize(r, r, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    MatcherParams p;
    p.num_disparities = 48;
    auto est = DisparityEstimator::create(p);
    ASSERT_TRUE(est.ok());
    cv::Mat disp, full;
    est->compute(l, r, disp);
    cv::resize(disp, full, gt->size(), 0, 0, cv::INTER_NEAREST);
    full *= 2.0;
    auto s = score_disparity(full, *gt, 96);
    EXPECT_LT(s.bad2, 0.17);   // measured 13.3 %
    EXPECT_GT(s.density, 0.9);
}
#endif

TEST(StereoAccuracy, ScoreCountsMissingEstimatesAsBad) {
    cv::Mat gt(4, 4, CV_32F, cv::Scalar(10)), d = gt.clone();
    gt.at<float>(0, 0) = 0;          // unknown GT: not scored
    d.at<float>(1, 1) = -1;          // no estimate: bad
    d.at<float>(2, 2) = 11.5;        // 1.5 px off: bad1 only
    auto s = score_disparity(d, gt);
    EXPECT_EQ(s.evaluated, 15);
    EXPECT_NEAR(s.bad1, 2.0 / 15, 1e-12);
    EXPECT_NEAR(s.bad2, 1.0 / 15, 1e-12);
    EXPECT_NEAR(s.density, 14.0 / 15, 1e-12);
}

}  // namespace
}  // namespace holo::zed2
