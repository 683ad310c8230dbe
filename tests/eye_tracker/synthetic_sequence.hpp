#pragma once
// A synthetic visitor for eye-tracking tests: a real face crop (messi5.jpg from opencv-doc)
// composited with a soft elliptical mask over a background image, moving along a known 3-D
// trajectory in front of a pinhole camera, with a depth map (face plane at its depth, background
// at 3 m). The ground-truth eye point is the face's anchor (box centre, 0.4 of its height from
// the top) at the face's depth.

#include <array>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "msgs/camera.hpp"

namespace holo::eye::testing {

/// opencv-doc's example data folder (HOLO_OPENCV_SAMPLES_DIR, set by tests/eye_tracker's CMake),
/// "" where it is not installed.
inline std::string opencv_samples_dir() {
#ifdef HOLO_OPENCV_SAMPLES_DIR
    return HOLO_OPENCV_SAMPLES_DIR;
#else
    return {};
#endif
}

struct SyntheticFrame {
    cv::Mat bgr;
    cv::Mat depth;                        ///< CV_32F metres
    std::array<double, 3> eye_camera;     ///< ground truth, camera frame
    bool face_visible = true;             ///< false while the occluder covers it
};

class SyntheticVisitor {
public:
    /// Loads the face and background from the opencv-doc samples directory; nullopt if absent.
    static std::optional<SyntheticVisitor> load(const std::string& samples_dir);
    /// The camera the frames are rendered for (640x480, f = 500 px, message pixel convention).
    const msgs::CameraInfo& camera() const { return info_; }
    /// Frame `i` of a 30 fps sequence; occluded in [occlude_from, occlude_to).
    SyntheticFrame render(int i, int occlude_from = -1, int occlude_to = -1) const;
    /// The empty scene: the background alone (wall at 3 m), nobody in front of the camera.
    SyntheticFrame empty() const;
    /// The trajectory: eye position in the camera frame at time t (seconds).
    static std::array<double, 3> trajectory(double t);

private:
    cv::Mat face_;        ///< crop around the face, BGR
    cv::Mat mask_;        ///< CV_32F soft ellipse
    cv::Point2d anchor_;  ///< eye anchor inside the crop, pixels
    double crop_width_m_ = 0;  ///< physical width the crop stands for
    cv::Mat background_;
    msgs::CameraInfo info_{};
};

}  // namespace holo::eye::testing
