#include "nodes/eye_tracker/eye_tracker_node.hpp"

#include <gtest/gtest.h>

#include "shared/testing/node_config.hpp"

namespace holo {
namespace {

Result<EyeTrackerNode::Config> parse(const char* yaml) { return testing::parse_node_config<EyeTrackerNode>(yaml); }

TEST(EyeTrackerConfig, Defaults) {
    auto c = parse("");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->view_index, -1);
    EXPECT_DOUBLE_EQ(c->estimator.smoothing.beta, 4.0);
    EXPECT_EQ(c->estimator.head.verify_every, 10);
    EXPECT_EQ(c->estimator.head.search_every, 5);
    EXPECT_DOUBLE_EQ(c->estimator.head.motion_frac, 0.01);
}

TEST(EyeTrackerConfig, ReadsEveryKey) {
    auto c = parse("view_index: 2\nwait_timeout_s: 0.5\nmax_jump_m: 0.4\nhold_frames: 5\n"
                   "detector: {detect_scale: 0.75, min_face_px: 50, min_neighbors: 5, verify_every: 7,"
                   " max_failed_verifies: 3, scale_factor: 1.1, max_face_frac: 0.5, search_every: 3, motion_frac: 0.2}\n"
                   "lift: {eye_height_frac: 0.38, depth_roi_frac: 0.4, depth_percentile: 0.3,"
                   " min_valid_depths: 10, min_face_width_m: 0.12, max_face_width_m: 0.25, max_distance_m: 3}\n"
                   "smoothing: {min_cutoff_hz: 0.5, beta: 2, d_cutoff_hz: 2}\n");
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->view_index, 2);
    EXPECT_EQ(c->estimator.head.min_face_px, 50);
    EXPECT_EQ(c->estimator.head.verify_every, 7);
    EXPECT_EQ(c->estimator.head.search_every, 3);
    EXPECT_DOUBLE_EQ(c->estimator.head.motion_frac, 0.2);
    EXPECT_DOUBLE_EQ(c->estimator.head.scale_factor, 1.1);
    EXPECT_DOUBLE_EQ(c->estimator.head.max_face_frac, 0.5);
    EXPECT_DOUBLE_EQ(c->estimator.lift.depth_percentile, 0.3);
    EXPECT_DOUBLE_EQ(c->estimator.lift.max_distance_m, 3.0);
    EXPECT_DOUBLE_EQ(c->estimator.smoothing.min_cutoff_hz, 0.5);
    EXPECT_EQ(c->estimator.hold_frames, 5);
}

TEST(EyeTrackerConfig, BadValuesNameTheKey) {
    auto range = parse("view_index: 4\n");
    ASSERT_FALSE(range.ok());
    EXPECT_NE(range.error().message.find("view_index"), std::string::npos) << range.error().message;
    auto every = parse("detector: {search_every: 0}\n");
    ASSERT_FALSE(every.ok());
    EXPECT_NE(every.error().message.find("search_every"), std::string::npos) << every.error().message;
    auto unknown = parse("smoothing: {betta: 1}\n");
    ASSERT_FALSE(unknown.ok());
    EXPECT_NE(unknown.error().message.find("betta"), std::string::npos) << unknown.error().message;
    auto widths = parse("lift: {min_face_width_m: 0.3, max_face_width_m: 0.2}\n");
    ASSERT_FALSE(widths.ok());
    EXPECT_NE(widths.error().message.find("min_face_width_m"), std::string::npos);
    auto cascade = parse("detector: {cascade: /nonexistent/face.xml}\n");
    ASSERT_FALSE(cascade.ok());
    EXPECT_NE(cascade.error().message.find("launch/test.yaml:1"), std::string::npos) << cascade.error().message;
    EXPECT_NE(cascade.error().message.find("cascade"), std::string::npos);
}

}  // namespace
}  // namespace holo
