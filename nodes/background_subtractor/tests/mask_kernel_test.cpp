#include "nodes/background_subtractor/mask_kernel.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/testing/smooth_noise.hpp"

namespace holo::bgs {
namespace {

constexpr int kW = 160, kH = 120;

cv::Mat texture(int seed, int w = kW, int h = kH) { return testing::smooth_noise(w, h, CV_8UC3, seed, 30, 220, 8); }

// A textured wall at 3 m seen through a noisy sensor; a box can be pasted in front of it.
struct Scene {
    cv::Mat wall = texture(1);
    cv::Mat box_tex = texture(2);
    cv::RNG rng{42};

    void frame(cv::Mat& color, cv::Mat& depth, const cv::Rect* box = nullptr,
               const cv::Mat* box_color = nullptr, float box_depth = 1.5f) {
        color = wall.clone();
        depth = cv::Mat(kH, kW, CV_32F, cv::Scalar(3.0f));
        if (box != nullptr) {
            (box_color ? *box_color : box_tex)(*box).copyTo(color(*box));
            depth(*box).setTo(box_depth);
        }
        cv::Mat n(kH, kW, CV_16SC3);
        rng.fill(n, cv::RNG::NORMAL, 0, 2.0);
        cv::Mat c16;
        color.convertTo(c16, CV_16SC3);
        c16 += n;
        c16.convertTo(color, CV_8UC3);
        cv::Mat dn(kH, kW, CV_32F);
        rng.fill(dn, cv::RNG::NORMAL, 0.0, 0.01);
        depth += dn.mul(depth).mul(depth) / 9.0;  // ~1 cm at 3 m, z^2
    }
};

double iou(const cv::Mat& mask, const cv::Rect& r) {
    cv::Mat gt = cv::Mat::zeros(mask.size(), CV_8U);
    gt(r).setTo(255);
    const double inter = cv::countNonZero(mask & gt);
    const double uni = cv::countNonZero(mask | gt);
    return uni > 0 ? inter / uni : 1.0;
}

ForegroundMasker trained_masker(Scene& s, MaskParams p = {}, int frames = 20) {
    ForegroundMasker m(p);
    for (int i = 0; i < frames; ++i) {
        cv::Mat c, d;
        s.frame(c, d);
        m.train(c, d);
    }
    return m;
}

TEST(ForegroundMasker, FindsABoxInFrontOfTheTrainedWall) {
    Scene s;
    ForegroundMasker m = trained_masker(s);
    EXPECT_EQ(m.background_frames(), 20);
    const cv::Mat& bg = m.background_depth();
    EXPECT_EQ(bg.size(), cv::Size(kW / 2, kH / 2));  // process_scale 0.5
    EXPECT_NEAR(bg.at<float>(bg.rows / 2, bg.cols / 2), 3.0f, 0.02f);
    cv::Rect box(50, 30, 50, 60);
    cv::Mat c, d, mask;
    s.frame(c, d, &box);
    const int n = m.segment(c, d, mask);
    EXPECT_EQ(n, cv::countNonZero(mask));
    EXPECT_GT(iou(mask, box), 0.9);
    // The empty wall again: nothing.
    s.frame(c, d);
    EXPECT_EQ(m.segment(c, d, mask), 0);
}

TEST(ForegroundMasker, FullResolutionGivesTheSameAnswer) {
    Scene s;
    MaskParams p;
    p.process_scale = 1.0f;
    ForegroundMasker m = trained_masker(s, p);
    EXPECT_EQ(m.background_depth().size(), cv::Size(kW, kH));
    cv::Rect box(50, 30, 50, 60);
    cv::Mat c, d, mask;
    s.frame(c, d, &box);
    m.segment(c, d, mask);
    EXPECT_GT(iou(mask, box), 0.93);
}

TEST(ForegroundMasker, DepthFindsACamouflagedBoxColourAloneCannot) {
    Scene s;
    cv::Rect box(50, 30, 50, 60);
    MaskParams colour_only;
    colour_only.use_depth = false;
    ForegroundMasker mc = trained_masker(s, colour_only);
    ForegroundMasker md = trained_masker(s);
    cv::Mat c, d, mask;
    s.frame(c, d, &box, &s.wall, 1.5f);  // same colours as the wall behind it
    mc.segment(c, d, mask);
    EXPECT_LT(iou(mask, box), 0.2);
    md.segment(c, d, mask);
    EXPECT_GT(iou(mask, box), 0.9);
}

TEST(ForegroundMasker, AColourChangeAtBackgroundDepthIsNotForeground) {
    Scene s;
    cv::Rect patch(40, 40, 60, 40);
    cv::Mat c, d, mask;
    // A light falls on the wall: a colour change, but the depth is the wall's.
    s.frame(c, d, &patch, nullptr, 3.0f);
    MaskParams colour_only;
    colour_only.use_depth = false;
    Scene s2;
    ForegroundMasker mc = trained_masker(s2, colour_only);
    mc.segment(c, d, mask);
    EXPECT_GT(iou(mask, patch), 0.8);  // colour alone is fooled
    Scene s3;
    ForegroundMasker md = trained_masker(s3);
    EXPECT_EQ(md.segment(c, d, mask), 0);
}

TEST(ForegroundMasker, InvalidDepthLeavesTheDecisionToColour) {
    Scene s;
    ForegroundMasker m = trained_masker(s);
    cv::Rect box(50, 30, 50, 60);
    cv::Mat c, d, mask;
    s.frame(c, d, &box);
    d(box).setTo(0.0f);  // the sensor saw nothing on the box
    d.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();  // and NaN on the wall
    m.segment(c, d, mask);
    EXPECT_GT(iou(mask, box), 0.9);
    EXPECT_EQ(mask.at<uint8_t>(5, 5), 0);
}

TEST(ForegroundMasker, SmallBlobsAreDroppedAndTheMinimumIsAParameter) {
    Scene s;
    cv::Rect speck(10, 10, 12, 12);  // 144 px
    cv::Mat c, d, mask;
    MaskParams p;
    ForegroundMasker m = trained_masker(s, p);
    s.frame(c, d, &speck, nullptr, 1.0f);
    EXPECT_EQ(m.segment(c, d, mask), 0);
    Scene s2;
    p.min_blob_px = 50;
    ForegroundMasker m2 = trained_masker(s2, p);
    EXPECT_GT(m2.segment(c, d, mask), 100);
}

TEST(ForegroundMasker, LearningRateZeroKeepsAStillFigureForeground) {
    Scene s;
    ForegroundMasker m = trained_masker(s);
    cv::Rect box(50, 30, 50, 60);
    cv::Mat c, d, mask;
    for (int i = 0; i < 60; ++i) {
        s.frame(c, d, &box);
        m.segment(c, d, mask);
    }
    EXPECT_GT(iou(mask, box), 0.9);
}

TEST(ForegroundMasker, LearningOnlyOnBackgroundKeepsTheFigureOutOfTheModel) {
    Scene s;
    MaskParams p;
    p.learning_rate = 0.2;  // fast, so a leak would show within the test
    p.use_depth = false;    // colour alone must keep the figure
    ForegroundMasker m = trained_masker(s, p);
    cv::Rect box(50, 30, 50, 60);
    cv::Mat c, d, mask;
    for (int i = 0; i < 40; ++i) {
        s.frame(c, d, &box);
        m.segment(c, d, mask);
    }
    EXPECT_GT(iou(mask, box), 0.85);
    p.learn_background_only = false;
    Scene s2;
    ForegroundMasker leaky = trained_masker(s2, p);
    for (int i = 0; i < 40; ++i) {
        s2.frame(c, d, &box);
        leaky.segment(c, d, mask);
    }
    EXPECT_LT(iou(mask, box), 0.5);  // plain MOG2 learning absorbs the still figure
}

// Trains one masker per parameter set on the same background frames.
std::vector<ForegroundMasker> trained_pair(Scene& s, const MaskParams& a, const MaskParams& b,
                                           int frames = 20) {
    std::vector<ForegroundMasker> m{ForegroundMasker(a), ForegroundMasker(b)};
    for (int i = 0; i < frames; ++i) {
        cv::Mat c, d;
        s.frame(c, d);
        m[0].train(c, d);
        m[1].train(c, d);
    }
    return m;
}

// A camera whose light gain is `gain`: the sRGB bytes are decoded, scaled and encoded again
// (clipped at 255), as a sensor's exposure step does.
cv::Mat expose(const cv::Mat& srgb, double gain) {
    cv::Mat lut(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) {
        const double c = i / 255.0;
        const double l = gain * (c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
        const double e = l >= 1.0 ? 1.0 : l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
        lut.at<uint8_t>(i) = cv::saturate_cast<uint8_t>(255.0 * e);
    }
    cv::Mat out;
    cv::LUT(srgb, lut, out);
    return out;
}

TEST(ForegroundMasker, ASuddenExposureChangeIsCompensated) {
    // A darker wall (so 1.8x mostly stays below 255) with one bright patch that clips.
    Scene s;
    s.wall = expose(s.wall, 0.4);
    s.wall(cv::Rect(10, 10, 12, 12)).setTo(cv::Scalar(230, 230, 230));
    MaskParams off;
    off.use_depth = false;  // colour alone: depth would hide what the frozen model does
    off.compensate_gain = false;
    MaskParams on = off;
    on.compensate_gain = true;
    auto m = trained_pair(s, off, on);

    const cv::Rect box(50, 30, 50, 60);
    cv::Mat c, d, mask_off, mask_on;
    for (int i = 0; i < 3; ++i) {
        s.frame(c, d);
        c = expose(c, 1.8);  // the camera's gain jumps 1.8x (in linear light); clipped at 255
        ASSERT_EQ(c.at<cv::Vec3b>(15, 15), cv::Vec3b(255, 255, 255));
        s.box_tex(box).copyTo(c(box));  // and someone steps in
        const int n_off = m[0].segment(c, d, mask_off);
        const int n_on = m[1].segment(c, d, mask_on);
        // Without compensation the frozen model calls most of the image foreground.
        EXPECT_GT(n_off, kW * kH / 2) << "frame " << i;
        EXPECT_FALSE(m[0].gain_applied());
        // With it, the mask is the box.
        EXPECT_TRUE(m[1].gain_applied());
        EXPECT_NEAR(m[1].last_gain(), 1.8, 0.05);
        EXPECT_GT(iou(mask_on, box), 0.8) << "frame " << i << " n_on " << n_on;
    }
    // The exposure goes back: no compensation, the box alone again.
    s.frame(c, d, &box);
    m[1].segment(c, d, mask_on);
    EXPECT_FALSE(m[1].gain_applied());
    EXPECT_NEAR(m[1].last_gain(), 1.0, 0.03);
    EXPECT_GT(iou(mask_on, box), 0.9);
}

TEST(ForegroundMasker, ClippedPixelsTheBackgroundWouldClipTooAreNotForeground) {
    // A bright wall region that clips at 1.8x, large enough to survive the blob filter, and no
    // depth (colour alone decides).
    Scene s;
    s.wall = expose(s.wall, 0.4);
    const cv::Rect bright(100, 20, 40, 40);
    s.wall(bright).setTo(cv::Scalar(215, 220, 230));
    MaskParams keep;
    keep.use_depth = false;
    keep.clipped_from_background = false;  // clipped pixels stay 255
    MaskParams fill = keep;
    fill.clipped_from_background = true;
    auto m = trained_pair(s, keep, fill);
    const cv::Rect box(20, 50, 40, 50);
    cv::Mat c, d, mask_keep, mask_fill;
    s.frame(c, d);
    c = expose(c, 1.8);
    ASSERT_GT(cv::countNonZero(c(bright).reshape(1) == 255), bright.area() * 3 * 95 / 100);
    s.box_tex(box).copyTo(c(box));
    m[0].segment(c, d, mask_keep);
    m[1].segment(c, d, mask_fill);
    ASSERT_TRUE(m[0].gain_applied() && m[1].gain_applied());
    // Kept at 255 the clipped region is brighter than the compensated model: foreground.
    EXPECT_GT(cv::countNonZero(mask_keep(bright)), bright.area() / 2);
    // Filled from the background (which clips at this gain too) it is not; the box still is.
    EXPECT_EQ(cv::countNonZero(mask_fill(bright)), 0);
    EXPECT_GT(iou(mask_fill, box), 0.8);
}

TEST(ForegroundMasker, WithinTheGainThresholdTheFrameIsUntouched) {
    Scene s;
    MaskParams off;
    off.compensate_gain = false;
    MaskParams on;
    ASSERT_TRUE(on.compensate_gain);  // the default
    auto m = trained_pair(s, off, on);
    cv::Mat c, d, mask_off, mask_on;
    for (int i = 0; i < 8; ++i) {
        const cv::Rect box(20 + 10 * i, 30, 40, 50);
        s.frame(c, d, i % 4 == 3 ? nullptr : &box);
        if (i >= 4) c = expose(c, 1.05);  // a small change, inside the 0.08 threshold
        const int n_off = m[0].segment(c, d, mask_off);
        const int n_on = m[1].segment(c, d, mask_on);
        EXPECT_FALSE(m[1].gain_applied()) << "frame " << i << " gain " << m[1].last_gain();
        EXPECT_EQ(n_on, n_off);
        EXPECT_EQ(cv::countNonZero(mask_on != mask_off), 0) << "frame " << i;
        if (i % 4 != 3) EXPECT_GT(iou(mask_on, box), 0.8) << "frame " << i;
    }
}

TEST(BackgroundSubtractor, TrainsOnBackgroundFramesAndReinitialises) {
    Scene s;
    BackgroundSubtractor bs(MaskParams{}, 10);
    cv::Mat c, d, mask;
    cv::Rect box(50, 30, 50, 60);
    uint64_t seq = 0;
    for (int i = 0; i < 10; ++i) {
        s.frame(c, d);
        auto o = bs.process(c, d, seq++, 1u << 0, mask);
        EXPECT_TRUE(o.background_frame);
        EXPECT_EQ(o.reinit, i == 0 ? Reinit::kFirst : Reinit::kNone);
        EXPECT_EQ(cv::countNonZero(mask), 0);
    }
    EXPECT_EQ(bs.masker().background_frames(), 10);
    s.frame(c, d, &box);
    auto o = bs.process(c, d, seq++, 0, mask);
    EXPECT_FALSE(o.background_frame);
    EXPECT_GT(iou(mask, box), 0.9);

    // A bag loop (seq back to 0) followed by its background frames: a fresh model.
    s.frame(c, d);
    o = bs.process(c, d, 0, 1u << 0, mask);
    EXPECT_EQ(o.reinit, Reinit::kSeqJump);
    EXPECT_EQ(bs.masker().background_frames(), 1);

    // A camera restart without new background frames keeps the model.
    for (int i = 1; i < 5; ++i) {
        s.frame(c, d);
        bs.process(c, d, uint64_t(i), 1u << 0, mask);
    }
    s.frame(c, d, &box);
    o = bs.process(c, d, 5, 1u << 1, mask);
    EXPECT_EQ(o.reinit, Reinit::kRestart);
    EXPECT_EQ(bs.masker().background_frames(), 5);
    EXPECT_GT(iou(mask, box), 0.9);

    // A size change drops it.
    cv::Mat small_c(60, 80, CV_8UC3, cv::Scalar(100, 100, 100)), small_d(60, 80, CV_32F, cv::Scalar(2.0f));
    o = bs.process(small_c, small_d, 6, 0, mask);
    EXPECT_EQ(o.reinit, Reinit::kSize);
    EXPECT_FALSE(bs.masker().trained());
    EXPECT_EQ(mask.size(), cv::Size(80, 60));
}

}  // namespace
}  // namespace holo::bgs
