#include "nodes/temporal_depth_filter/temporal_depth_filter_node.hpp"

#include <gtest/gtest.h>

#include "shared/testing/node_config.hpp"

namespace holo {
namespace {

Result<TemporalDepthFilterNode::Config> parse(const char* yaml) { return testing::parse_node_config<TemporalDepthFilterNode>(yaml); }

TEST(TemporalDepthFilterConfig, DefaultsAreThePaperFilter) {
    auto c = parse("");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->filter.method, tdf::Method::kPullPush);
    EXPECT_EQ(c->filter.pull_push.warmup_frames, 30);
    EXPECT_EQ(c->filter.pull_push.push_mode, tdf::PushMode::kBlend);
    EXPECT_FLOAT_EQ(c->filter.pull_push.max_precursor_weight, 1.0f);
    EXPECT_FLOAT_EQ(c->filter.pull_push.push_keep_within_m, 0.0f);   // README R11: off
    EXPECT_FLOAT_EQ(c->filter.pull_push.max_depth_jump_m, 0.0f);     // README R10: off
    EXPECT_TRUE(c->filter.pull_push.warmup_output_fill);              // README R13: on
    EXPECT_FLOAT_EQ(c->filter.pull_push.too_close_depth_m, 0.2f);    // README R14: min_depth_m
}

TEST(TemporalDepthFilterConfig, TooCloseDepthDefaultsToMinDepthAndMustBeAMeasurableDepth) {
    auto c = parse("min_depth_m: 0.3\n");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_FLOAT_EQ(c->filter.pull_push.too_close_depth_m, 0.3f);
    c = parse("too_close_depth_m: 0\n");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_FLOAT_EQ(c->filter.pull_push.too_close_depth_m, 0.0f);  // off
    c = parse("too_close_depth_m: 0.35\n");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_FLOAT_EQ(c->filter.pull_push.too_close_depth_m, 0.35f);
    c = parse("too_close_depth_m: 0.1\n");  // nearer than min_depth_m: invalid again downstream
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("too_close_depth_m"), std::string::npos) << c.error().message;
    EXPECT_NE(c.error().message.find("found 0.1"), std::string::npos) << c.error().message;
}

TEST(TemporalDepthFilterConfig, ReadsEveryKey) {
    auto c = parse("method: taa\nflow_preset: medium\nlevels: 5\nwarmup_frames: 10\npdf_bins: 64\n"
                   "depth_diff_max_m: 0.3\nconfidence_tolerance: 0.1\nrecursive: false\n"
                   "max_precursor_weight: 0.9\nhole_from_precursor: true\nflow_scale: 1.0\npush_mode: fill\nmin_depth_m: 0.3\nmax_depth_m: 10\n"
                   "median_kernel: 7\nmedian_frames: 3\ntaa_blend: 0.2\nrs_alpha: 0.5\n"
                   "rs_delta_m: 0.05\nrs_persistence: 5\nmax_seq_gap: 60\nmax_depth_jump_m: 0.25\n"
                   "push_keep_within_m: 0.07\nwarmup_fill_only: true\nwarmup_output_fill: false\n"
                   "too_close_depth_m: 0.4\n");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->filter.method, tdf::Method::kTaa);
    EXPECT_EQ(c->filter.flow_preset, cv::DISOpticalFlow::PRESET_MEDIUM);
    EXPECT_EQ(c->filter.pull_push.levels, 5);
    EXPECT_FALSE(c->filter.pull_push.recursive);
    EXPECT_TRUE(c->filter.pull_push.hole_from_precursor);
    EXPECT_FLOAT_EQ(c->filter.flow_scale, 1.0f);
    EXPECT_EQ(c->filter.pull_push.push_mode, tdf::PushMode::kFill);
    EXPECT_EQ(c->filter.median_kernel, 7);
    EXPECT_EQ(c->filter.rs_persistence, 5);
    EXPECT_EQ(c->filter.max_seq_gap, 60u);
    EXPECT_FLOAT_EQ(c->filter.pull_push.max_depth_jump_m, 0.25f);
    EXPECT_FLOAT_EQ(c->filter.pull_push.push_keep_within_m, 0.07f);
    EXPECT_TRUE(c->filter.pull_push.warmup_fill_only);
    EXPECT_FALSE(c->filter.pull_push.warmup_output_fill);
    EXPECT_FLOAT_EQ(c->filter.pull_push.too_close_depth_m, 0.4f);
}

TEST(TemporalDepthFilterConfig, BadValuesNameTheKeyAndWhatWasFound) {
    auto c = parse("method: bilateral\n");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("launch/test.yaml:1"), std::string::npos) << c.error().message;
    EXPECT_NE(c.error().message.find("pull_push, none, median, taa, realsense_temporal"), std::string::npos)
        << c.error().message;
    c = parse("median_kernel: 4\n");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("must be odd"), std::string::npos) << c.error().message;
    c = parse("levels: 40\n");
    ASSERT_FALSE(c.ok());
    c = parse("min_depth_m: 5\nmax_depth_m: 2\n");
    ASSERT_FALSE(c.ok());
    c = parse("warmup: 3\n");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("warmup"), std::string::npos) << c.error().message;
}

}  // namespace
}  // namespace holo
