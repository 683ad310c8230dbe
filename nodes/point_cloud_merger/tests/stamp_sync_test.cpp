// The live (sync: stamp) capture-set policy with synthetic stamps and arrival times: a complete
// set is merged at once, a late camera within the deadline is waited for, a dead camera is not
// waited for once it is known dead, and a streaming camera does not renew the deadline.

#include <gtest/gtest.h>

#include "nodes/point_cloud_merger/stamp_sync.hpp"

namespace holo::merger {
namespace {

constexpr int64_t kMs = 1'000'000;

StampSyncOptions options() {
    StampSyncOptions o;
    o.deadline_ns = 40 * kMs;
    o.tolerance_ns = 20 * kMs;
    o.dead_after_ns = 1000 * kMs;
    return o;
}

using Offer = StampSync::Offer;

TEST(StampSync, CompleteSetIsMergedAsSoonAsTheLastCameraArrives) {
    StampSync s(options(), 0);
    // Cameras 0-3 captured at 100-106 ms, arriving 30 ms later.
    EXPECT_EQ(s.offer(2, 100 * kMs, 130 * kMs), Offer::kOpened);
    EXPECT_FALSE(s.poll(131 * kMs).merge);
    EXPECT_EQ(s.offer(0, 103 * kMs, 133 * kMs), Offer::kJoined);
    EXPECT_EQ(s.offer(3, 104 * kMs, 134 * kMs), Offer::kJoined);
    EXPECT_FALSE(s.poll(135 * kMs).merge) << "camera 1 is live and has not delivered";
    EXPECT_EQ(s.first_missing(135 * kMs), 1);
    EXPECT_EQ(s.offer(1, 106 * kMs, 136 * kMs), Offer::kJoined);
    const auto d = s.poll(136 * kMs);
    ASSERT_TRUE(d.merge);
    EXPECT_TRUE(d.complete);
    for (int c = 0; c < 4; ++c) {
        EXPECT_TRUE(d.chosen[size_t(c)]) << c;
        EXPECT_FALSE(d.missing[size_t(c)]) << c;
        EXPECT_EQ(s.missing_count(c), 0u);
    }
    EXPECT_FALSE(s.open());
    EXPECT_EQ(s.complete_sets(), 1u);
    EXPECT_EQ(s.partial_sets(), 0u);
    EXPECT_FALSE(s.poll(137 * kMs).merge) << "a merged set is never merged again";
}

TEST(StampSync, LateCameraWithinTheDeadlineIsWaitedForNoPartialSetFirst) {
    StampSync s(options(), 0);
    s.offer(0, 100 * kMs, 110 * kMs);
    s.offer(1, 101 * kMs, 111 * kMs);
    s.offer(2, 102 * kMs, 112 * kMs);
    // Camera 3 is 35 ms late (deadline 40 ms from the first arrival at 110 ms): nothing is
    // published before it arrives, and then the complete set is.
    for (int64_t t = 112; t < 145; t += 3) EXPECT_FALSE(s.poll(t * kMs).merge) << t;
    s.offer(3, 103 * kMs, 145 * kMs);
    const auto d = s.poll(145 * kMs);
    ASSERT_TRUE(d.merge);
    EXPECT_TRUE(d.complete);
    EXPECT_EQ(s.partial_sets(), 0u);
    EXPECT_EQ(s.missing_count(3), 0u);
}

TEST(StampSync, DeadlineFromTheFirstFrameMergesWhatIsThereAndCountsTheMissing) {
    StampSync s(options(), 0);
    s.offer(0, 100 * kMs, 110 * kMs);
    s.offer(2, 101 * kMs, 120 * kMs);
    EXPECT_FALSE(s.poll(149 * kMs).merge);
    EXPECT_EQ(s.deadline_at_ns(), 150 * kMs);
    const auto d = s.poll(150 * kMs);
    ASSERT_TRUE(d.merge);
    EXPECT_FALSE(d.complete);
    EXPECT_TRUE(d.chosen[0]);
    EXPECT_TRUE(d.chosen[2]);
    EXPECT_FALSE(d.chosen[1]);
    EXPECT_TRUE(d.missing[1]);
    EXPECT_TRUE(d.missing[3]);
    EXPECT_EQ(s.missing_count(1), 1u);
    EXPECT_EQ(s.missing_count(3), 1u);
    EXPECT_EQ(s.missing_count(0), 0u);
    EXPECT_EQ(s.partial_sets(), 1u);
    // Camera 1's frame of that capture arrives after the merge: it opens the next set instead.
    EXPECT_EQ(s.offer(1, 102 * kMs, 155 * kMs), Offer::kOpened);
}

TEST(StampSync, StreamingCameraDoesNotRenewTheDeadline) {
    StampSync s(options(), 0);
    // Camera 0 streams every 10 ms; camera 1-3 deliver nothing (still live: seen at start 0).
    int64_t merged_at = -1;
    for (int64_t t = 100; t <= 300 && merged_at < 0; t += 10) {
        s.offer(0, (t - 5) * kMs, t * kMs);
        if (s.poll(t * kMs).merge) merged_at = t;
    }
    EXPECT_EQ(merged_at, 140) << "the deadline counts from the set's first frame (100 ms), not the newest";
    EXPECT_EQ(s.missing_count(1), 1u);
}

TEST(StampSync, DeadCameraIsNotWaitedForButCountedMissing) {
    StampSync s(options(), 0);
    // Camera 3 never delivers. Until it is known dead (1 s after start) each set waits out the
    // deadline; afterwards a set of the three others is merged as soon as it is there.
    s.offer(0, 100 * kMs, 110 * kMs);
    s.offer(1, 101 * kMs, 111 * kMs);
    s.offer(2, 102 * kMs, 112 * kMs);
    EXPECT_FALSE(s.poll(112 * kMs).merge);
    EXPECT_TRUE(s.poll(150 * kMs).merge);
    EXPECT_TRUE(s.live(3, 999 * kMs));
    EXPECT_FALSE(s.live(3, 1001 * kMs));
    s.offer(0, 1100 * kMs, 1110 * kMs);
    s.offer(1, 1101 * kMs, 1111 * kMs);
    EXPECT_FALSE(s.poll(1111 * kMs).merge) << "camera 2 is live";
    s.offer(2, 1102 * kMs, 1112 * kMs);
    const auto d = s.poll(1112 * kMs);
    ASSERT_TRUE(d.merge) << "camera 3 is dead: not waited for";
    EXPECT_FALSE(d.complete);
    EXPECT_TRUE(d.missing[3]);
    EXPECT_EQ(s.missing_count(3), 2u);
    EXPECT_EQ(s.first_missing(1112 * kMs), -1);
    // When it comes back it is live again and waited for.
    s.offer(3, 1200 * kMs, 1210 * kMs);
    EXPECT_TRUE(s.live(3, 1210 * kMs));
    s.offer(0, 1201 * kMs, 1211 * kMs);
    EXPECT_FALSE(s.poll(1212 * kMs).merge);
}

TEST(StampSync, NewerFrameRefreshesItsCameraAndStaleFramesAreRefused) {
    StampSync s(options(), 0);
    s.offer(0, 100 * kMs, 110 * kMs);
    EXPECT_EQ(s.offer(1, 70 * kMs, 112 * kMs), Offer::kStale) << "captured 30 ms before the set";
    EXPECT_EQ(s.offer(2, 85 * kMs, 113 * kMs), Offer::kJoined) << "within the tolerance before";
    EXPECT_EQ(s.offer(0, 133 * kMs, 140 * kMs), Offer::kJoined) << "camera 0's newer frame";
    EXPECT_EQ(s.stale_count(), 1u);
    s.offer(1, 134 * kMs, 141 * kMs);
    s.offer(3, 135 * kMs, 142 * kMs);
    const auto d = s.poll(142 * kMs);
    EXPECT_TRUE(d.merge && d.complete);
}

TEST(StampSync, CamerasNotExpectedAreIgnored) {
    StampSyncOptions o = options();
    o.expected = {true, false, true, false};
    StampSync s(o, 0);
    EXPECT_EQ(s.offer(1, 100 * kMs, 110 * kMs), Offer::kIgnored);
    EXPECT_FALSE(s.open());
    s.offer(0, 100 * kMs, 110 * kMs);
    s.offer(2, 100 * kMs, 111 * kMs);
    const auto d = s.poll(111 * kMs);
    ASSERT_TRUE(d.merge);
    EXPECT_TRUE(d.complete);
    EXPECT_FALSE(d.missing[1]);
    EXPECT_EQ(s.missing_count(3), 0u);
}

}  // namespace
}  // namespace holo::merger
