#pragma once
// Rectification and CPU stereo depth for the ZED2: side-by-side YUYV -> rectified left colour +
// metric depth registered to it, at a processing scale that keeps the frame rate on a CPU.
// Kernels only: no devices, no logging.

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"
#include "shared/zed2/calibration.hpp"
#include "msgs/camera.hpp"

namespace cv {
class StereoMatcher;
}

namespace holo::zed2 {

/// YUYV 4:2:2 (BT.601, limited range, as uvcvideo delivers the ZED's stream) to BGR, and back
/// (the fake source and tests use bgr_to_yuyv). `yuyv` is CV_8UC2, `bgr` CV_8UC3.
void yuyv_to_bgr(const cv::Mat& yuyv, cv::Mat& bgr);
void bgr_to_yuyv(const cv::Mat& bgr, cv::Mat& yuyv);

/// Builds rectification maps from the factory calibration (cv::stereoRectify with
/// CALIB_ZERO_DISPARITY, alpha 0) straight to the output size eye_size * scale, so one remap both
/// rectifies and downsamples.
class StereoRectifier {
public:
    /// Errors: scale outside (0, 1], or a calibration whose rectification is degenerate.
    static Result<StereoRectifier> create(const StereoCalibration& calib, double scale);

    /// `left`, `right`: one eye each at the calibration's resolution (any type remap accepts).
    void rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out, cv::Mat& right_out) const;

    cv::Size output_size() const { return out_size_; }
    /// Rectified left camera at the output size, OpenCV convention (pixel centre at integers).
    double fx() const { return fx_; }
    double fy() const { return fy_; }
    double cx() const { return cx_; }
    double cy() const { return cy_; }
    double baseline_m() const { return baseline_m_; }

private:
    cv::Mat map_lx_, map_ly_, map_rx_, map_ry_;
    cv::Size out_size_;
    double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0, baseline_m_ = 0;
};

enum class Matcher { kSgbm, kBm };
/// "sgbm" or "bm"; the error lists both.
Result<Matcher> parse_matcher(std::string_view s);

struct MatcherParams {
    Matcher matcher = Matcher::kSgbm;
    int num_disparities = 64;   ///< search range in pixels at the processing scale, multiple of 16
    int block_size = 5;         ///< odd; BM needs >= 5
    int uniqueness_ratio = 10;  ///< percent
    int speckle_window = 100;   ///< pixels; 0 disables speckle filtering
    int speckle_range = 2;      ///< disparity units (pixels)
    int min_disparity = 0;
};
/// Checks ranges; errors name the parameter, the allowed range and the value found.
Result<void> validate(const MatcherParams& p);

/// Disparity (left reference) in pixels, CV_32F; invalid pixels are <= min_disparity - 1.
class DisparityEstimator {
public:
    static Result<DisparityEstimator> create(const MatcherParams& p);
    /// `left`, `right`: rectified 8-bit grey images of the same size.
    void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) const;
    const MatcherParams& params() const { return params_; }

private:
    MatcherParams params_;
    cv::Ptr<cv::StereoMatcher> matcher_;
    mutable cv::Mat disp16_;
};

/// depth = fx * baseline / disparity in metres; 0 where the disparity is invalid (<= 0) or the
/// depth falls outside [min_depth_m, max_depth_m]. `depth` becomes CV_32F.
void disparity_to_depth(const cv::Mat& disparity, double fx, double baseline_m, float min_depth_m,
                        float max_depth_m, cv::Mat& depth);

/// The CameraInfo of the rectified left camera (distortion zero), in the message's convention
/// (pixel centre at +0.5). world_from_camera is identity; the caller sets pose and camera_id.
msgs::CameraInfo rectified_camera_info(const StereoRectifier& r, float min_depth_m = 0.2f,
                                       float max_depth_m = 20.0f);

}  // namespace holo::zed2
