#include "nodes/eye_tracker/head_tracker.hpp"

#include <sys/stat.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/tracking.hpp>

namespace holo::eye {

Result<HeadTracker> HeadTracker::create(const HeadTrackerParams& p) {
    struct stat st {};
    if (::stat(p.cascade_path.c_str(), &st) != 0)
        return make_error("face cascade {} not found (Debian: apt-get install opencv-data)", p.cascade_path);
    if (!(p.detect_scale > 0 && p.detect_scale <= 1))
        return make_error("detect_scale = {}: must be in (0, 1]", p.detect_scale);
    if (!(p.scale_factor > 1.0)) return make_error("scale_factor = {}: must be > 1", p.scale_factor);
    if (p.search_every < 1) return make_error("search_every = {}: must be >= 1", p.search_every);
    HeadTracker t;
    t.p_ = p;
    t.cascade_ = std::make_unique<cv::CascadeClassifier>();
    bool loaded = false;
    try {
        loaded = t.cascade_->load(p.cascade_path);
    } catch (const cv::Exception&) {
        loaded = false;
    }
    if (!loaded) return make_error("{} is not a readable OpenCV cascade", p.cascade_path);
    return t;
}

HeadTracker::HeadTracker(HeadTracker&&) noexcept = default;
HeadTracker& HeadTracker::operator=(HeadTracker&&) noexcept = default;
HeadTracker::~HeadTracker() = default;

void HeadTracker::reset() {
    tracker_.release();
    state_ = HeadState::kSearching;
    failed_verifies_ = 0;
    frames_since_verify_ = 0;
    confidence_ = 0;
    search_now_ = true;
}

bool HeadTracker::search_due(const cv::Mat& bgr) {
    // A cheap frame difference over a 1/8-scale grey thumbnail: motion starting in a still scene
    // suggests someone arrived and triggers a search at once; otherwise every search_every-th
    // frame, so a visitor is found within search_every frames even without a motion cue.
    const cv::Size ts(std::max(8, bgr.cols / 8), std::max(8, bgr.rows / 8));
    cv::Mat small;
    cv::resize(bgr, small, ts, 0, 0, cv::INTER_AREA);
    std::swap(thumb_, prev_thumb_);
    cv::cvtColor(small, thumb_, cv::COLOR_BGR2GRAY);
    bool onset = false;
    if (!prev_thumb_.empty() && prev_thumb_.size() == thumb_.size()) {
        cv::Mat diff;
        cv::absdiff(thumb_, prev_thumb_, diff);
        const double frac = cv::countNonZero(diff > kMotionLevel) / static_cast<double>(diff.total());
        const bool moving = frac > p_.motion_frac;
        onset = moving && !moving_;
        moving_ = moving;
    }
    const bool due = search_now_ || onset || ++frames_since_search_ >= p_.search_every;
    if (due) {
        search_now_ = false;
        frames_since_search_ = 0;
    }
    return due;
}

std::vector<cv::Rect> HeadTracker::detect(const cv::Mat& bgr, const cv::Rect& roi_in) const {
    const cv::Rect full(0, 0, bgr.cols, bgr.rows);
    const cv::Rect roi = roi_in.area() > 0 ? (roi_in & full) : full;
    if (roi.area() == 0) return {};
    cv::Mat grey, small;
    cv::cvtColor(bgr(roi), grey, cv::COLOR_BGR2GRAY);
    const double s = p_.detect_scale;
    cv::resize(grey, small, cv::Size(), s, s, cv::INTER_AREA);
    cv::equalizeHist(small, small);
    std::vector<cv::Rect> faces;
    const int min_px = std::max(12, static_cast<int>(p_.min_face_px * s));
    const int max_px = std::max(min_px + 1, static_cast<int>(p_.max_face_frac * bgr.rows * s));
    cascade_->detectMultiScale(small, faces, p_.scale_factor, p_.min_neighbors, 0, cv::Size(min_px, min_px),
                               cv::Size(max_px, max_px));
    for (auto& f : faces)
        f = cv::Rect(static_cast<int>(f.x / s) + roi.x, static_cast<int>(f.y / s) + roi.y,
                     static_cast<int>(f.width / s), static_cast<int>(f.height / s));
    std::sort(faces.begin(), faces.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
    return faces;
}

bool HeadTracker::start_track(const cv::Mat& bgr, const cv::Rect2d& box) {
    tracker_ = cv::TrackerKCF::create();
    tracker_->init(bgr, cv::Rect(box));
    box_ = box;
    state_ = HeadState::kTracking;
    frames_since_verify_ = 0;
    failed_verifies_ = 0;
    confidence_ = 1.0;
    return true;
}

HeadObservation HeadTracker::update(const cv::Mat& bgr, const Accept& accept) {
    // KCF and the cascade can throw on degenerate input (a box collapsing at the border): treat
    // it as a lost track for this frame rather than ending the node.
    try {
        return update_impl(bgr, accept);
    } catch (const cv::Exception&) {
        reset();
        return {};
    }
}

HeadObservation HeadTracker::update_impl(const cv::Mat& bgr, const Accept& accept) {
    auto first_accepted = [&](const std::vector<cv::Rect>& faces) -> const cv::Rect* {
        for (const auto& f : faces)
            if (!accept || accept(f)) return &f;
        return nullptr;
    };
    HeadObservation obs;
    if (bgr.empty() || bgr.type() != CV_8UC3) return obs;
    bool lost_now = false;
    if (state_ == HeadState::kTracking) {
        lost_now = true;  // unless the track survives below
        cv::Rect box(box_);
        const bool ok = tracker_->update(bgr, box);
        const cv::Rect full(0, 0, bgr.cols, bgr.rows);
        if (!ok || (box & full).area() < box.area() / 2) {
            reset();  // lost (occluded or left the image): detect below in this same frame
        } else {
            box_ = box;
            confidence_ *= 0.97;
            if (p_.verify_every > 0 && ++frames_since_verify_ >= p_.verify_every) {
                frames_since_verify_ = 0;
                // Look for a face around the track; a hit re-centres the tracker on it.
                cv::Rect around(box.x - box.width / 2, box.y - box.height / 2, box.width * 2, box.height * 2);
                auto faces = detect(bgr, around);
                if (const cv::Rect* f = first_accepted(faces)) {
                    start_track(bgr, *f);
                    obs.from_detection = true;
                } else if (++failed_verifies_ > p_.max_failed_verifies) {
                    reset();
                }
            }
            if (state_ == HeadState::kTracking) {
                obs.found = true;
                obs.box = box_;
                obs.confidence = confidence_;
                return obs;
            }
        }
    }
    // Searching. A track lost in this frame is searched for in this same frame; otherwise the
    // full-frame cascade runs only when search_due() says so.
    if (lost_now) {
        search_now_ = false;
        frames_since_search_ = 0;
        thumb_.release();  // the motion reference restarts with the next searching frame
        moving_ = false;
    } else if (!search_due(bgr)) {
        ++skipped_;
        return obs;
    }
    ++searches_;
    auto faces = detect(bgr);
    const cv::Rect* f = first_accepted(faces);
    if (!f) return obs;
    start_track(bgr, *f);
    obs.found = true;
    obs.box = box_;
    obs.from_detection = true;
    obs.confidence = 1.0;
    return obs;
}

}  // namespace holo::eye
