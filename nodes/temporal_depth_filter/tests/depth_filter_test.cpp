#include "nodes/temporal_depth_filter/depth_filter.hpp"

#include <cstring>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/testing/smooth_noise.hpp"

namespace holo::tdf {
namespace {

cv::Mat textured_color(int w, int h, int seed = 1) { return testing::smooth_noise(w, h, CV_8UC3, seed, 0, 256, 4); }

TEST(Median, FillsAHoleWithTheMedianOfValidForegroundNeighbours) {
    cv::Mat d(5, 5, CV_32F, cv::Scalar(1.0f));
    d.at<float>(2, 2) = 0.0f;
    d.at<float>(1, 1) = 9.0f;  // an outlier the median ignores
    cv::Mat mask(5, 5, CV_8U, cv::Scalar(255));
    mask.at<uint8_t>(0, 0) = 0;
    MedianFilter mf(3, 1);
    cv::Mat out;
    mf.process(d, mask, out);
    EXPECT_FLOAT_EQ(out.at<float>(2, 2), 1.0f);
    EXPECT_FLOAT_EQ(out.at<float>(1, 1), 1.0f);
    EXPECT_EQ(out.at<float>(0, 0), 0.0f);
}

TEST(Median, TemporalWindowUsesEarlierFrames) {
    cv::Mat mask(3, 3, CV_8U, cv::Scalar(255));
    MedianFilter mf(1, 3);
    cv::Mat out;
    mf.process(cv::Mat(3, 3, CV_32F, cv::Scalar(1.0f)), mask, out);
    mf.process(cv::Mat(3, 3, CV_32F, cv::Scalar(2.0f)), mask, out);
    mf.process(cv::Mat(3, 3, CV_32F, cv::Scalar(1.2f)), mask, out);
    EXPECT_FLOAT_EQ(out.at<float>(1, 1), 1.2f);
}

TEST(Taa, BlendsTowardHistoryAndClampsToTheNeighbourhood) {
    const int w = 8, h = 8;
    cv::Mat mask(h, w, CV_8U, cv::Scalar(255));
    cv::Mat flow = cv::Mat::zeros(h, w, CV_32FC2);
    TaaFilter taa(0.25f);
    cv::Mat out;
    taa.process(cv::Mat(h, w, CV_32F, cv::Scalar(1.0f)), mask, cv::Mat(), out);
    EXPECT_FLOAT_EQ(out.at<float>(4, 4), 1.0f);
    // Neighbourhood spans 1.0..1.2 around (4, 4): history 1.0 lies inside it.
    cv::Mat d(h, w, CV_32F, cv::Scalar(1.2f));
    d.at<float>(4, 3) = 1.0f;
    taa.process(d, mask, flow, out);
    EXPECT_NEAR(out.at<float>(4, 4), 0.25f * 1.2f + 0.75f * 1.0f, 1e-6);
    // A jump to 2.0 everywhere: history is clamped to 2.0, so the output follows at once.
    taa.process(cv::Mat(h, w, CV_32F, cv::Scalar(2.0f)), mask, flow, out);
    EXPECT_FLOAT_EQ(out.at<float>(4, 4), 2.0f);
}

TEST(RealsenseTemporal, CredibleFollowsThePersistenceModes) {
    EXPECT_FALSE(RealsenseTemporalFilter::credible(0xFF, 0));
    EXPECT_TRUE(RealsenseTemporalFilter::credible(0xFF, 1));
    EXPECT_FALSE(RealsenseTemporalFilter::credible(0x7F, 1));
    EXPECT_TRUE(RealsenseTemporalFilter::credible(0b0101, 3));   // 2 of last 4
    EXPECT_FALSE(RealsenseTemporalFilter::credible(0b1000, 3));
    EXPECT_FALSE(RealsenseTemporalFilter::credible(0b10001, 3)); // one inside the window of 4
    EXPECT_TRUE(RealsenseTemporalFilter::credible(0b10, 5));     // 1 of last 2
    EXPECT_FALSE(RealsenseTemporalFilter::credible(0b100, 5));
    EXPECT_TRUE(RealsenseTemporalFilter::credible(0x80, 7));
    EXPECT_TRUE(RealsenseTemporalFilter::credible(0x00, 8));
}

TEST(RealsenseTemporal, SmoothsWithinDeltaKeepsEdgesAndFillsCredibleHoles) {
    cv::Mat mask(1, 3, CV_8U, cv::Scalar(255));
    mask.at<uint8_t>(0, 2) = 0;
    RealsenseTemporalFilter rs(0.4f, 0.02f, 3);
    cv::Mat out;
    auto frame = [](float a, float b, float c) {
        cv::Mat m(1, 3, CV_32F);
        m.at<float>(0) = a, m.at<float>(1) = b, m.at<float>(2) = c;
        return m;
    };
    rs.process(frame(1.00f, 1.00f, 3.0f), mask, out);
    rs.process(frame(1.01f, 1.50f, 3.0f), mask, out);
    EXPECT_NEAR(out.at<float>(0), 0.4f * 1.01f + 0.6f * 1.00f, 1e-6);  // |diff| < delta
    EXPECT_FLOAT_EQ(out.at<float>(1), 1.50f);                           // an edge: no smoothing
    EXPECT_EQ(out.at<float>(2), 0.0f);                                  // outside the mask
    const float kept = out.at<float>(0);
    rs.process(frame(0.0f, 1.5f, 3.0f), mask, out);  // valid 2 of the last 4: filled
    EXPECT_FLOAT_EQ(out.at<float>(0), kept);
    rs.process(frame(0.0f, 1.5f, 3.0f), mask, out);
    rs.process(frame(0.0f, 1.5f, 3.0f), mask, out);
    rs.process(frame(0.0f, 1.5f, 3.0f), mask, out);  // now 0 of the last 4
    EXPECT_EQ(out.at<float>(0), 0.0f);
}

TEST(Flow, DisFindsThePredecessorOfAShiftedImage) {
    const int w = 160, h = 120;
    cv::Mat a = textured_color(w + 8, h);
    cv::Mat f0 = a(cv::Rect(4, 0, w, h)).clone();
    cv::Mat f1 = a(cv::Rect(1, 0, w, h)).clone();  // f1(u) = f0(u - 3): content moved 3 px right
    for (float scale : {1.0f, 0.5f}) {
        FlowEstimator fe(cv::DISOpticalFlow::PRESET_MEDIUM, scale);
        cv::Mat flow;
        EXPECT_FALSE(fe.compute(f0, flow));
        EXPECT_TRUE(flow.empty());
        ASSERT_TRUE(fe.compute(f1, flow));
        ASSERT_EQ(flow.type(), CV_32FC2);
        ASSERT_EQ(flow.size(), cv::Size(w, h));
        // Pixel (u, v) of frame 1 shows what was at (u - 3, v) in frame 0.
        cv::Scalar mean = cv::mean(flow(cv::Rect(20, 20, w - 40, h - 40)));
        EXPECT_NEAR(mean[0], -3.0, 0.3) << "scale " << scale;
        EXPECT_NEAR(mean[1], 0.0, 0.3) << "scale " << scale;
    }
}

// At a scale whose inverse is a power of two the small flow is scaled before the upsampling:
// bit for bit the flow of upsampling first and scaling after (0.3 takes that second path), over
// several frames, since DIS starts each frame from the small flow of the one before.
TEST(Flow, ScalingBeforeTheUpsamplingGivesTheSameFlow) {
    const int w = 320, h = 180;
    cv::Mat a = textured_color(w + 40, h + 24, 5);
    const cv::Point shifts[] = {{8, 4}, {3, 6}, {0, 9}, {6, 12}, {14, 10}};
    for (float scale : {0.5f, 0.25f, 0.3f}) {
        FlowEstimator fe(cv::DISOpticalFlow::PRESET_ULTRAFAST, scale);
        cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST);
        cv::Mat prev_small_gray, small, flow;
        int compared = 0;
        for (const cv::Point& p : shifts) {
            const cv::Mat f = a(cv::Rect(p.x, p.y, w, h)).clone();
            const bool got = fe.compute(f, flow);
            cv::Mat g, sg, want;
            cv::cvtColor(f, g, cv::COLOR_RGB2GRAY);
            cv::resize(g, sg, cv::Size(), scale, scale, cv::INTER_AREA);
            if (!prev_small_gray.empty()) {
                dis->calc(sg, prev_small_gray, small);
                cv::resize(small, want, f.size(), 0, 0, cv::INTER_LINEAR);
                want *= 1.0 / double(scale);
                ASSERT_TRUE(got);
                ASSERT_EQ(flow.size(), want.size());
                EXPECT_EQ(std::memcmp(flow.data, want.data, want.total() * want.elemSize()), 0)
                    << "scale " << scale << " frame " << compared;
                EXPECT_GT(cv::norm(want, cv::NORM_INF), 1.0);  // a real motion, not a zero field
                ++compared;
            }
            prev_small_gray = sg;
        }
        EXPECT_EQ(compared, 4);
    }
}

struct Stream {
    cv::Mat color, depth, mask;
    explicit Stream(int w = 64, int h = 48) {
        color = textured_color(w, h);
        depth = cv::Mat(h, w, CV_32F, cv::Scalar(1.5f));
        mask = cv::Mat(h, w, CV_8U, cv::Scalar(255));
    }
};

TEST(DepthFilter, ReinitialisesOnSizeChangeRestartAndSequenceJumps) {
    DepthFilterParams p;
    p.max_seq_gap = 5;
    DepthFilter f(p);
    Stream s;
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 10, 0).reinit, Reinit::kFirst);
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 11, 0).reinit, Reinit::kNone);
    EXPECT_EQ(f.pull_push().frame_index(), 2);
    // A small skip (a live reader fell behind) keeps the state.
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 14, 0).reinit, Reinit::kNone);
    EXPECT_EQ(f.pull_push().frame_index(), 3);
    // A big one does not.
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 40, 0).reinit, Reinit::kSeqJump);
    EXPECT_EQ(f.pull_push().frame_index(), 1);
    // A bag loop: seq goes back.
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 2, 0).reinit, Reinit::kSeqJump);
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 3, 0).reinit, Reinit::kNone);
    // Camera restart flag.
    EXPECT_EQ(f.process(s.color, s.depth, s.mask, 4, 1u << 1).reinit, Reinit::kRestart);
    EXPECT_EQ(f.pull_push().frame_index(), 1);
    // Size change.
    Stream small(32, 24);
    auto out = f.process(small.color, small.depth, small.mask, 5, 0);
    EXPECT_EQ(out.reinit, Reinit::kSize);
    EXPECT_EQ(out.depth.size(), cv::Size(32, 24));
    EXPECT_TRUE(out.flow.empty());  // no predecessor across a re-initialisation
    out = f.process(small.color, small.depth, small.mask, 6, 0);
    EXPECT_EQ(out.flow.size(), cv::Size(32, 24));
}

TEST(DepthFilter, EveryMethodKeepsTheMaskAndParsesByName) {
    for (Method m : {Method::kPullPush, Method::kNone, Method::kMedian, Method::kTaa,
                     Method::kRealsenseTemporal}) {
        ASSERT_EQ(parse_method(method_name(m)), m);
        DepthFilterParams p;
        p.method = m;
        DepthFilter f(p);
        Stream s;
        s.mask(cv::Rect(0, 0, 10, 48)).setTo(0);
        s.depth.at<float>(20, 30) = std::numeric_limits<float>::quiet_NaN();
        DepthFilter::Output out;
        for (uint64_t i = 0; i < 3; ++i) out = f.process(s.color, s.depth, s.mask, i, 0);
        EXPECT_EQ(out.sanitized, 1) << method_name(m);
        EXPECT_EQ(cv::countNonZero(out.depth(cv::Rect(0, 0, 10, 48))), 0) << method_name(m);
        EXPECT_EQ(cv::countNonZero(out.depth != out.depth), 0) << method_name(m);
        EXPECT_NEAR(out.depth.at<float>(5, 40), 1.5f, 1e-5) << method_name(m);
        EXPECT_EQ(out.confidence.empty(), m != Method::kPullPush) << method_name(m);
    }
    EXPECT_FALSE(parse_method("bilateral").has_value());
}

}  // namespace
}  // namespace holo::tdf
