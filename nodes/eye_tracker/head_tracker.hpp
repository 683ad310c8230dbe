#pragma once
// Finding and following the visitor's head in one camera's colour image: a Haar cascade finds a
// frontal face, a KCF tracker (OpenCV contrib, the paper's [17]) follows it frame to frame, and
// a periodic re-detection near the track corrects drift and notices when the tracker has latched
// onto something else (after an occlusion). Pure image kernel: no shm, no logging.

#include <functional>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace cv {
class CascadeClassifier;
class Tracker;
}  // namespace cv

namespace holo::eye {

/// Debian's opencv-data ships the cascades here.
inline constexpr const char* kDefaultCascade =
    "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";

struct HeadTrackerParams {
    std::string cascade_path = kDefaultCascade;
    double detect_scale = 0.5;     ///< detection runs on the image scaled by this (speed)
    int min_face_px = 40;          ///< smallest face side at full resolution, pixels
    int min_neighbors = 4;         ///< cascade's grouping threshold (higher = fewer false faces)
    double scale_factor = 1.2;     ///< cascade pyramid step (smaller = finer sizes, slower)
    double max_face_frac = 0.6;    ///< largest face side searched, fraction of the image height
    int verify_every = 10;         ///< frames between re-detections around the track (0 = never)
    int max_failed_verifies = 2;   ///< consecutive re-detections without a face before dropping the track
    /// While no head is tracked the full-frame cascade runs on every `search_every`-th frame only
    /// (1 = every frame), and at once on the frame after a track was lost or reset, and on the
    /// frame where motion starts in a still scene (someone arriving).
    int search_every = 5;
    /// Motion: fraction of a 1/8-scale grey thumbnail whose pixels changed by more than
    /// kMotionLevel grey levels since the previous frame (1 = motion never triggers a search).
    double motion_frac = 0.01;
};

/// Grey-level change of a thumbnail pixel that counts as motion.
inline constexpr int kMotionLevel = 20;

enum class HeadState { kSearching, kTracking };

struct HeadObservation {
    bool found = false;
    cv::Rect2d box;            ///< full-resolution pixels (x, y of the top-left pixel edge)
    bool from_detection = false;  ///< true when this frame's box came from the cascade
    double confidence = 0;     ///< 1 right after a detection, decaying while only tracked
};

/// Thread-safety: one thread.
class HeadTracker {
public:
    /// Error when the cascade file is missing or unreadable (names the path and the package).
    static Result<HeadTracker> create(const HeadTrackerParams& p);
    HeadTracker(HeadTracker&&) noexcept;
    HeadTracker& operator=(HeadTracker&&) noexcept;
    ~HeadTracker();

    /// Decides whether a cascade hit can be a head (e.g. its metric size from depth); empty = all.
    using Accept = std::function<bool(const cv::Rect&)>;
    /// `bgr`: the colour frame (CV_8UC3). Returns this frame's head box, if any.
    HeadObservation update(const cv::Mat& bgr, const Accept& accept = {});
    HeadState state() const { return state_; }
    void reset();

    /// Full-frame searches run (cascade on the whole frame) and searching frames that skipped it.
    uint64_t searches() const { return searches_; }
    uint64_t skipped_searches() const { return skipped_; }

    /// Cascade detection on the whole frame (largest face first); exposed for tests and tools.
    std::vector<cv::Rect> detect(const cv::Mat& bgr, const cv::Rect& roi = {}) const;

private:
    HeadTracker() = default;
    HeadObservation update_impl(const cv::Mat& bgr, const Accept& accept);
    bool start_track(const cv::Mat& bgr, const cv::Rect2d& box);
    /// Searching state: should this frame run the full-frame cascade? Updates the motion state.
    bool search_due(const cv::Mat& bgr);

    HeadTrackerParams p_;
    std::unique_ptr<cv::CascadeClassifier> cascade_;
    cv::Ptr<cv::Tracker> tracker_;
    HeadState state_ = HeadState::kSearching;
    cv::Rect2d box_;
    int frames_since_verify_ = 0;
    int failed_verifies_ = 0;
    double confidence_ = 0;
    bool search_now_ = true;       ///< first frame, or right after a loss / reset
    int frames_since_search_ = 0;
    cv::Mat thumb_, prev_thumb_;
    bool moving_ = false;
    uint64_t searches_ = 0;
    uint64_t skipped_ = 0;
};

}  // namespace holo::eye
