#pragma once
// From a head box in one camera's RGBD frame to a smoothed eye position in the MR world frame:
// robust depth of the face, back-projection with the frame's CameraInfo, the camera pose, and a
// One-Euro filter. Pure kernel.

#include <array>
#include <optional>

#include <opencv2/core.hpp>

#include "msgs/camera.hpp"
#include "nodes/eye_tracker/head_tracker.hpp"
#include "nodes/eye_tracker/one_euro.hpp"

namespace holo::eye {

struct LiftParams {
    double eye_height_frac = 0.4;   ///< eye line below the top of a Haar face box, fraction of its height
    double depth_roi_frac = 0.5;    ///< central fraction of the box whose depths are pooled
    double depth_percentile = 0.5;  ///< of the pooled valid depths (0.5 = median)
    int min_valid_depths = 20;
    double min_face_width_m = 0.10;  ///< a cascade hit narrower than this at its depth is no head
    double max_face_width_m = 0.30;  ///< nor one wider (posters, textures far away)
    double max_distance_m = 4.0;     ///< visitors farther from the camera are ignored
};

/// The eye point of a face box in camera coordinates (metres, OpenCV camera frame), or nullopt
/// when too few depths are valid. Box and CameraInfo share the message's pixel convention.
std::optional<std::array<double, 3>> lift_eye_camera(const cv::Rect2d& box, const cv::Mat& depth_m,
                                                     const msgs::CameraInfo& info, const LiftParams& p);

/// x_world = world_from_camera * x_cam (column-major 4x4).
std::array<double, 3> camera_to_world(const msgs::CameraInfo& info, const std::array<double, 3>& x);

struct EyeEstimate {
    std::array<double, 3> position_world{};
    double confidence = 0;
    bool tracking = false;       ///< false when this frame's box came from a fresh detection
    bool held = false;           ///< no head this frame; the last position is repeated
};

struct EyeEstimatorParams {
    HeadTrackerParams head;
    LiftParams lift;
    OneEuroParams smoothing;
    double max_jump_m = 0.3;     ///< larger step between frames: a tracked box is dropped (it slid
                                 ///< off the head); a fresh detection restarts the smoother (new visitor)
    int hold_frames = 15;        ///< frames to keep the last position after the head is lost
};

class EyeEstimator {
public:
    static Result<EyeEstimator> create(const EyeEstimatorParams& p);
    /// `bgr` CV_8UC3 and `depth_m` CV_32F of the same size; `info` their calibration.
    std::optional<EyeEstimate> update(const cv::Mat& bgr, const cv::Mat& depth_m,
                                      const msgs::CameraInfo& info, int64_t stamp_ns);
    const HeadObservation& last_observation() const { return last_obs_; }
    const HeadTracker& head() const { return head_; }

private:
    std::optional<EyeEstimate> hold();
    explicit EyeEstimator(const EyeEstimatorParams& p, HeadTracker t) : p_(p), head_(std::move(t)), filter_(p.smoothing) {}
    EyeEstimatorParams p_;
    HeadTracker head_;
    OneEuroFilter3 filter_;
    HeadObservation last_obs_;
    std::optional<EyeEstimate> last_;
    int missing_ = 0;
};

}  // namespace holo::eye
