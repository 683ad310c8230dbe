#include "nodes/background_subtractor/background_subtractor_node.hpp"

#include <gtest/gtest.h>

#include "shared/testing/node_config.hpp"

namespace holo {
namespace {

Result<BackgroundSubtractorNode::Config> parse(const char* yaml) { return testing::parse_node_config<BackgroundSubtractorNode>(yaml); }

// holo eval's error-budget swap: off by default, on for "mask" (with the exhibit it needs), and an
// unknown stage or a missing exhibit is an error naming the key.
TEST(BackgroundSubtractorConfig, TruthMaskIsOffByDefaultAndChecked) {
    auto d = parse("");
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_FALSE(d->truth_mask);
    auto on = parse("truth: \"depth, mask\"\ntruth_exhibit: x.yaml\ntruth_start_frame: 60\ntruth_background_frames: 5\n");
    ASSERT_TRUE(on.ok()) << on.error().message;
    EXPECT_TRUE(on->truth_mask);
    EXPECT_EQ(on->truth.start_frame, 60);
    EXPECT_EQ(on->truth.background_frames, 5);
    auto other = parse("truth: \"depth,cloud\"\n");
    ASSERT_TRUE(other.ok()) << other.error().message;
    EXPECT_FALSE(other->truth_mask);
    auto bad = parse("truth: shading\n");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("launch/test.yaml:1"), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("'shading'"), std::string::npos) << bad.error().message;
    auto no_exhibit = parse("truth: mask\n");
    ASSERT_FALSE(no_exhibit.ok());
    EXPECT_NE(no_exhibit.error().message.find("truth_exhibit"), std::string::npos) << no_exhibit.error().message;
}

TEST(BackgroundSubtractorConfig, DefaultsAndEveryKey) {
    auto d = parse("");
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_EQ(d->mask.learning_rate, 0.0);
    EXPECT_TRUE(d->mask.use_depth);
    auto c = parse("history: 100\nvar_threshold: 25\ndetect_shadows: false\nlearning_rate: 0.01\n"
                   "learn_background_only: false\nuse_depth: false\ndepth_margin_m: 0.1\n"
                   "depth_margin_per_m2: 0.02\nmin_depth_m: 0.3\nmax_depth_m: 8\nopen_px: 5\n"
                   "close_px: 9\nmin_blob_px: 1000\nmax_seq_gap: 10\nprocess_scale: 1.0\n"
                   "compensate_gain: false\ngain_threshold: 0.2\ngain_step_px: 8\nclipped_from_background: false\n");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->mask.history, 100);
    EXPECT_FALSE(c->mask.detect_shadows);
    EXPECT_DOUBLE_EQ(c->mask.learning_rate, 0.01);
    EXPECT_FALSE(c->mask.use_depth);
    EXPECT_EQ(c->mask.close_px, 9);
    EXPECT_EQ(c->mask.min_blob_px, 1000);
    EXPECT_EQ(c->max_seq_gap, 10u);
    EXPECT_FLOAT_EQ(c->mask.process_scale, 1.0f);
    EXPECT_TRUE(d->mask.compensate_gain);
    EXPECT_DOUBLE_EQ(d->mask.gain_threshold, 0.08);
    EXPECT_FALSE(c->mask.compensate_gain);
    EXPECT_DOUBLE_EQ(c->mask.gain_threshold, 0.2);
    EXPECT_EQ(c->mask.gain_step_px, 8);
    EXPECT_TRUE(d->mask.clipped_from_background);
    EXPECT_FALSE(c->mask.clipped_from_background);
}

TEST(BackgroundSubtractorConfig, RejectsOutOfRangeAndUnknownKeys) {
    auto c = parse("learning_rate: 2\n");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("learning_rate"), std::string::npos) << c.error().message;
    c = parse("min_blob: 5\n");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("launch/test.yaml:1"), std::string::npos) << c.error().message;
    c = parse("gain_threshold: 1.5\n");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("gain_threshold"), std::string::npos) << c.error().message;
    c = parse("gain_step_px: 0\n");
    ASSERT_FALSE(c.ok());
    c = parse("min_depth_m: 3\nmax_depth_m: 1\n");
    ASSERT_FALSE(c.ok());
}

}  // namespace
}  // namespace holo
