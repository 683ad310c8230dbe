// Eye tracker speed on real and synthetic frames.
//
//   bench_eye_tracker VIDEO [FRAMES]
//       On VIDEO (e.g. opencv-doc's vtest.avi): frames/s of the cascade alone (full frame, the
//       searching state), of KCF alone (tracking state) and of HeadTracker::update (what the node
//       runs). Baseline in the same run: cv::cvtColor BGR->GREY of the same frames.
//       Searching without a head: HeadTracker::update with search_every 1 (the cascade on every
//       frame, as before) against the default (every 5th frame, plus motion onsets), on VIDEO
//       (people walking: motion) and on its first frame repeated (an empty, still scene).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/videoio.hpp>

#include "nodes/eye_tracker/head_tracker.hpp"

using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s VIDEO [FRAMES]\n", argv[0]);
        return 2;
    }
    const int n = argc > 2 ? std::atoi(argv[2]) : 200;
    cv::VideoCapture cap(argv[1]);
    std::vector<cv::Mat> frames;
    cv::Mat f;
    while (static_cast<int>(frames.size()) < n && cap.read(f)) frames.push_back(f.clone());
    if (frames.empty()) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 1;
    }
    auto fps = [&](auto&& body) {
        auto t0 = Clock::now();
        for (const auto& fr : frames) body(fr);
        return frames.size() / std::chrono::duration<double>(Clock::now() - t0).count();
    };
    cv::Mat grey;
    const double base = fps([&](const cv::Mat& fr) { cv::cvtColor(fr, grey, cv::COLOR_BGR2GRAY); });
    auto tracker = holo::eye::HeadTracker::create({});
    if (!tracker) {
        std::fprintf(stderr, "%s\n", tracker.error().message.c_str());
        return 1;
    }
    const double detect = fps([&](const cv::Mat& fr) { (void)tracker->detect(fr); });
    auto kcf = cv::TrackerKCF::create();
    cv::Rect box(frames[0].cols / 2 - 40, frames[0].rows / 2 - 40, 80, 80);
    kcf->init(frames[0], box);
    int kcf_ok = 0;
    const double track = fps([&](const cv::Mat& fr) { kcf_ok += kcf->update(fr, box); });
    int found = 0;
    const double full = fps([&](const cv::Mat& fr) { found += tracker->update(fr).found; });
    // Searching with nobody to find: every frame (search_every 1) against the default schedule.
    const std::vector<cv::Mat> video = frames;
    const std::vector<cv::Mat> still(frames.size(), frames[0]);
    struct Searching {
        double fps;
        uint64_t searches;
    };
    auto searching = [&](const std::vector<cv::Mat>& seq, int every) {
        holo::eye::HeadTrackerParams p;
        p.search_every = every;
        auto t = holo::eye::HeadTracker::create(p);
        frames = seq;
        const double r = fps([&](const cv::Mat& fr) { (void)t->update(fr); });
        frames = video;
        return Searching{r, t->searches()};
    };
    const Searching still_1 = searching(still, 1), still_d = searching(still, holo::eye::HeadTrackerParams{}.search_every);
    const Searching video_1 = searching(video, 1), video_d = searching(video, holo::eye::HeadTrackerParams{}.search_every);
    std::printf("%s: %zu frames %dx%d\n", argv[1], frames.size(), frames[0].cols, frames[0].rows);
    std::printf("| stage | frames/s |\n|---|---|\n");
    std::printf("| baseline cv::cvtColor BGR->GREY | %.0f |\n", base);
    std::printf("| Haar cascade, full frame at detect_scale 0.5 (searching) | %.1f |\n", detect);
    std::printf("| KCF update, 80x80 box (tracking; claimed the box in %d frames) | %.1f |\n", kcf_ok, track);
    std::printf("| HeadTracker::update (what the node runs; head found in %d frames) | %.1f |\n", found, full);
    const int every = holo::eye::HeadTrackerParams{}.search_every;
    std::printf("| searching, still scene (first frame repeated), search_every 1: %llu searches | %.1f |\n",
                static_cast<unsigned long long>(still_1.searches), still_1.fps);
    std::printf("| searching, still scene, search_every %d: %llu searches | %.1f |\n", every,
                static_cast<unsigned long long>(still_d.searches), still_d.fps);
    std::printf("| searching, video (walkers: motion), search_every 1: %llu searches | %.1f |\n",
                static_cast<unsigned long long>(video_1.searches), video_1.fps);
    std::printf("| searching, video, search_every %d: %llu searches | %.1f |\n", every,
                static_cast<unsigned long long>(video_d.searches), video_d.fps);
    return 0;
}
