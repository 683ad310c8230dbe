// Eye tracking on a synthetic visitor with a known trajectory (error in cm over time, re-detection
// after an occlusion) and KCF robustness on a real video (vtest.avi from opencv-doc).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/videoio.hpp>

#include "nodes/eye_tracker/eye_estimator.hpp"
#include "tests/eye_tracker/synthetic_sequence.hpp"

namespace holo::eye {
namespace {

const std::string kSamples = eye::testing::opencv_samples_dir();

// Side-0 camera: looks outwards along world +x from (0.3, 0, 0.05); camera y down = world -z.
void set_side0_pose(msgs::CameraInfo& info) {
    const double t[16] = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0.3, 0, 0.05, 1};
    std::copy(t, t + 16, info.world_from_camera);
}

double dist_cm(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return 100 * std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                           (a[2] - b[2]) * (a[2] - b[2]));
}

struct SequenceRun {
    std::vector<double> error_cm;   ///< per frame; NaN when no estimate
    std::vector<bool> detected;     ///< the cascade produced this frame's box
};

SequenceRun run_sequence(const testing::SyntheticVisitor& v, int frames, int occ_from, int occ_to) {
    auto est = EyeEstimator::create({});
    EXPECT_TRUE(est.ok());
    msgs::CameraInfo info = v.camera();
    set_side0_pose(info);
    SequenceRun r;
    for (int i = 0; i < frames; ++i) {
        auto f = v.render(i, occ_from, occ_to);
        auto e = est->update(f.bgr, f.depth, info, static_cast<int64_t>(i * 1e9 / 30));
        const auto truth = camera_to_world(info, f.eye_camera);
        r.error_cm.push_back(e && !e->held ? dist_cm(e->position_world, truth) : std::nan(""));
        r.detected.push_back(est->last_observation().found && est->last_observation().from_detection);
    }
    return r;
}

double percentile(std::vector<double> v, double p) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(p * (v.size() - 1))];
}

TEST(EyeTracking, SyntheticTrajectoryErrorInCm) {
    auto v = testing::SyntheticVisitor::load(kSamples);
    ASSERT_TRUE(v) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    const int n = 150;  // 5 s at 30 fps
    SequenceRun r = run_sequence(*v, n, -1, -1);
    ASSERT_FALSE(std::isnan(r.error_cm[0])) << "the first frame's face must be detected";
    int with_estimate = 0;
    for (double e : r.error_cm) with_estimate += !std::isnan(e);
    std::printf("t_s  error_cm\n");
    for (int i = 0; i < n; i += 15) std::printf("%.1f  %.2f\n", i / 30.0, r.error_cm[i]);
    const double med = percentile(r.error_cm, 0.5), p95 = percentile(r.error_cm, 0.95);
    std::printf("frames %d, with estimate %d, median %.2f cm, p95 %.2f cm, max %.2f cm\n", n,
                with_estimate, med, p95, percentile(r.error_cm, 1.0));
    EXPECT_GE(with_estimate, n - 2);
    EXPECT_LT(med, 2.5);
    EXPECT_LT(p95, 5.0);
}

TEST(EyeTracking, RedetectsAfterOcclusion) {
    auto v = testing::SyntheticVisitor::load(kSamples);
    ASSERT_TRUE(v) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    const int occ_from = 45, occ_to = 60, n = 120;
    SequenceRun r = run_sequence(*v, n, occ_from, occ_to);
    // While the board covers the face no estimate may land on the board (0.5 m, ~60 cm off).
    for (int i = occ_from; i < occ_to; ++i)
        if (!std::isnan(r.error_cm[i])) EXPECT_LT(r.error_cm[i], 10.0) << "frame " << i;
    int back = -1;
    for (int i = occ_to; i < n && back < 0; ++i)
        if (r.detected[i] && !std::isnan(r.error_cm[i]) && r.error_cm[i] < 5.0) back = i;
    std::printf("occluded frames %d-%d, re-detected at frame %d (%d frames after)\n", occ_from, occ_to - 1,
                back, back - occ_to);
    ASSERT_GE(back, 0) << "the face was never re-detected";
    EXPECT_LE(back - occ_to, 5);
    EXPECT_LT(percentile(std::vector<double>(r.error_cm.begin() + back + 10, r.error_cm.end()), 0.95), 5.0);
}

// An empty scene for `empty_frames` frames, then the visitor of SyntheticTrajectoryErrorInCm walks
// in (its trajectory from t = 0). Returns the first frame with a detected, correct estimate (-1:
// none) and the tracker's full-frame searches during the empty part.
struct ArrivalRun {
    int found_at = -1;
    uint64_t empty_searches = 0;
    uint64_t empty_skipped = 0;
};

ArrivalRun run_arrival(const testing::SyntheticVisitor& v, const EyeEstimatorParams& p, int empty_frames, int n) {
    auto est = EyeEstimator::create(p);
    EXPECT_TRUE(est.ok());
    msgs::CameraInfo info = v.camera();
    set_side0_pose(info);
    ArrivalRun r;
    for (int i = 0; i < n && r.found_at < 0; ++i) {
        const bool visitor = i >= empty_frames;
        auto f = visitor ? v.render(i - empty_frames) : v.empty();
        auto e = est->update(f.bgr, f.depth, info, static_cast<int64_t>(i * 1e9 / 30));
        if (!visitor) {
            EXPECT_FALSE(e.has_value()) << "frame " << i << ": an eye in the empty scene";
            r.empty_searches = est->head().searches();
            r.empty_skipped = est->head().skipped_searches();
        } else if (e && !e->held && dist_cm(e->position_world, camera_to_world(info, f.eye_camera)) < 5.0) {
            r.found_at = i;
        }
    }
    return r;
}

TEST(EyeTracking, EmptySceneSearchesEveryNthFrameOnly) {
    auto v = testing::SyntheticVisitor::load(kSamples);
    ASSERT_TRUE(v) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    EyeEstimatorParams p;
    ASSERT_EQ(p.head.search_every, 5);
    const int empty = 40;
    ArrivalRun r = run_arrival(*v, p, empty, empty);
    // Frames 0, 5, ..., 35: the first frame, then every 5th; the 32 others skip the cascade.
    EXPECT_EQ(r.empty_searches, 8u);
    EXPECT_EQ(r.empty_skipped, 32u);
    p.head.search_every = 1;
    r = run_arrival(*v, p, empty, empty);
    EXPECT_EQ(r.empty_searches, 40u) << "search_every 1: every frame, as before";
}

TEST(EyeTracking, VisitorArrivingIsFoundAtOnceOnMotion) {
    auto v = testing::SyntheticVisitor::load(kSamples);
    ASSERT_TRUE(v) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    // Frame 22 is not a scheduled search (20, 25, ...): the motion onset triggers it.
    const ArrivalRun r = run_arrival(*v, {}, 22, 40);
    std::printf("empty frames 0-21: %llu searches, %llu skipped; visitor at 22 found at frame %d\n",
                static_cast<unsigned long long>(r.empty_searches), static_cast<unsigned long long>(r.empty_skipped),
                r.found_at);
    EXPECT_EQ(r.found_at, 22);
}

TEST(EyeTracking, VisitorArrivingWithoutMotionCueIsFoundWithinSearchEvery) {
    auto v = testing::SyntheticVisitor::load(kSamples);
    ASSERT_TRUE(v) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    EyeEstimatorParams p;
    p.head.motion_frac = 1.0;  // motion never triggers: the schedule alone bounds the latency
    const ArrivalRun r = run_arrival(*v, p, 22, 40);
    std::printf("no motion cue: visitor at 22 found at frame %d (search_every %d)\n", r.found_at, p.head.search_every);
    ASSERT_GE(r.found_at, 22) << "never found";
    EXPECT_EQ(r.found_at, 25) << "the next scheduled search after frame 20";
    EXPECT_LT(r.found_at - 22, p.head.search_every);
}

TEST(EyeTracking, RealVideoTrackerReportsLossInsteadOfDrifting) {
    ASSERT_FALSE(kSamples.empty()) << "opencv-doc samples not installed (scripts/setup.sh installs opencv-doc)";
    cv::VideoCapture cap(kSamples + "/vtest.avi");
    ASSERT_TRUE(cap.isOpened()) << "vtest.avi cannot be decoded by this OpenCV build";
    cv::Mat frame;
    ASSERT_TRUE(cap.read(frame));
    // KCF on the walker at the right of the first frame (768x576): whenever it claims the
    // target, the box must move like a walker (a few px per frame); a jump would be a drift that
    // the tracker failed to report. vtest's people are small (50-90 px tall), so KCF declares the
    // loss early, which is what the node's re-detection is for.
    cv::Rect box(HOLO_VTEST_BOX);
    auto kcf = cv::TrackerKCF::create();
    kcf->init(frame, box);
    auto head = HeadTracker::create({});
    ASSERT_TRUE(head.ok()) << head.error().message;
    int frames = 0, kcf_ok = 0, heads = 0;
    double max_step = 0;
    cv::Point2d prev(box.x + box.width / 2.0, box.y + box.height / 2.0);
    const cv::Rect image(0, 0, frame.cols, frame.rows);
    while (frames < 150 && cap.read(frame)) {
        ++frames;
        if (kcf->update(frame, box)) {
            ++kcf_ok;
            cv::Point2d c(box.x + box.width / 2.0, box.y + box.height / 2.0);
            max_step = std::max(max_step, cv::norm(c - prev));
            prev = c;
        }
        // The whole head tracker (cascade + KCF + verification) on every 5th real frame (the
        // full-frame cascade dominates the test's time).
        if (frames % 5 != 0) continue;
        auto obs = head->update(frame);
        if (obs.found) {
            ++heads;
            EXPECT_GT((cv::Rect(obs.box) & image).area(), 0);
            EXPECT_GE(obs.box.width, HeadTrackerParams{}.min_face_px * 0.9);
        }
    }
    std::printf("vtest.avi: %d frames; KCF claimed the walker in %d (largest step %.1f px); "
                "head tracker reported a head in %d\n", frames, kcf_ok, max_step, heads);
    EXPECT_EQ(frames, 150);
    EXPECT_LT(max_step, 15.0);
}

}  // namespace
}  // namespace holo::eye
