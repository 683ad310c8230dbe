#include "shared/zed2/stereo.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace holo::zed2 {

namespace {
inline uint8_t sat(int v) { return static_cast<uint8_t>(std::clamp(v, 0, 255)); }
}  // namespace

void yuyv_to_bgr(const cv::Mat& yuyv, cv::Mat& bgr) {
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
}

void bgr_to_yuyv(const cv::Mat& bgr, cv::Mat& yuyv) {
    CV_Assert(bgr.type() == CV_8UC3 && bgr.cols % 2 == 0);
    yuyv.create(bgr.rows, bgr.cols, CV_8UC2);
    // BT.601 limited range, fixed point (x256), the inverse of what cvtColor's YUV2BGR_YUYV applies.
    for (int v = 0; v < bgr.rows; ++v) {
        const uint8_t* in = bgr.ptr<uint8_t>(v);
        uint8_t* out = yuyv.ptr<uint8_t>(v);
        for (int u = 0; u < bgr.cols; u += 2) {
            int y[2], cb = 0, cr = 0;
            for (int k = 0; k < 2; ++k) {
                int b = in[3 * (u + k)], g = in[3 * (u + k) + 1], r = in[3 * (u + k) + 2];
                y[k] = ((66 * r + 129 * g + 25 * b + 128) >> 8) + 16;
                cb += ((-38 * r - 74 * g + 112 * b + 128) >> 8) + 128;
                cr += ((112 * r - 94 * g - 18 * b + 128) >> 8) + 128;
            }
            out[2 * u + 0] = sat(y[0]);
            out[2 * u + 1] = sat(cb / 2);
            out[2 * u + 2] = sat(y[1]);
            out[2 * u + 3] = sat(cr / 2);
        }
    }
}

Result<StereoRectifier> StereoRectifier::create(const StereoCalibration& c, double scale) {
    if (!(scale > 0.0 && scale <= 1.0))
        return make_error("stereo scale {} outside (0, 1]", scale);
    const cv::Size in(c.width, c.height);
    auto k = [](const EyeIntrinsics& e) {
        return cv::Matx33d(e.fx, 0, e.cx, 0, e.fy, e.cy, 0, 0, 1);
    };
    cv::Mat kl(k(c.left)), kr(k(c.right));
    cv::Mat dl(c.left.distortion, true), dr(c.right.distortion, true);
    cv::Mat rvec = (cv::Mat_<double>(3, 1) << c.rotation_rodrigues[0], c.rotation_rodrigues[1],
                    c.rotation_rodrigues[2]);
    cv::Mat rot;
    cv::Rodrigues(rvec, rot);
    // OpenCV's T maps left-camera points into the right camera (x_r = R x_l + T); the right camera
    // sits at +baseline along x, so T.x is negative.
    cv::Mat t = (cv::Mat_<double>(3, 1) << -c.baseline_m, -c.ty_m, -c.tz_m);
    cv::Mat r1, r2, p1, p2, q;
    cv::stereoRectify(kl, dl, kr, dr, in, rot, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0, in);
    StereoRectifier s;
    s.out_size_ = cv::Size(std::max(2, static_cast<int>(std::lround(c.width * scale)) & ~1),
                           std::max(2, static_cast<int>(std::lround(c.height * scale))));
    const double sx = static_cast<double>(s.out_size_.width) / c.width;
    const double sy = static_cast<double>(s.out_size_.height) / c.height;
    // Scale the projection to the output grid. The pixel-centre offset keeps pixel centres aligned:
    // output pixel j covers input [j/s, (j+1)/s), whose centre is (j + 0.5)/s - 0.5.
    auto scaled = [&](const cv::Mat& p) {
        cv::Mat out = p.clone();
        out.at<double>(0, 0) *= sx;
        out.at<double>(0, 2) = (p.at<double>(0, 2) + 0.5) * sx - 0.5;
        out.at<double>(0, 3) *= sx;
        out.at<double>(1, 1) *= sy;
        out.at<double>(1, 2) = (p.at<double>(1, 2) + 0.5) * sy - 0.5;
        return out;
    };
    cv::Mat p1s = scaled(p1), p2s = scaled(p2);
    if (!std::isfinite(p1s.at<double>(0, 0)) || p1s.at<double>(0, 0) <= 0)
        return make_error("stereo rectification of the calibration is degenerate (fx = {})",
                          p1s.at<double>(0, 0));
    cv::initUndistortRectifyMap(kl, dl, r1, p1s, s.out_size_, CV_16SC2, s.map_lx_, s.map_ly_);
    cv::initUndistortRectifyMap(kr, dr, r2, p2s, s.out_size_, CV_16SC2, s.map_rx_, s.map_ry_);
    s.fx_ = p1s.at<double>(0, 0);
    s.fy_ = p1s.at<double>(1, 1);
    s.cx_ = p1s.at<double>(0, 2);
    s.cy_ = p1s.at<double>(1, 2);
    s.baseline_m_ = std::abs(p2s.at<double>(0, 3) / p2s.at<double>(0, 0));
    return s;
}

void StereoRectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                              cv::Mat& right_out) const {
    cv::remap(left, left_out, map_lx_, map_ly_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::remap(right, right_out, map_rx_, map_ry_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

Result<Matcher> parse_matcher(std::string_view s) {
    if (s == "sgbm") return Matcher::kSgbm;
    if (s == "bm") return Matcher::kBm;
    return make_error("stereo matcher '{}': allowed values are sgbm, bm", s);
}

Result<void> validate(const MatcherParams& p) {
    if (p.num_disparities < 16 || p.num_disparities > 512 || p.num_disparities % 16 != 0)
        return make_error("num_disparities = {}: must be a multiple of 16 in [16, 512]", p.num_disparities);
    const int min_block = p.matcher == Matcher::kBm ? 5 : 1;
    if (p.block_size < min_block || p.block_size > 51 || p.block_size % 2 == 0)
        return make_error("block_size = {}: must be odd in [{}, 51] for {}", p.block_size, min_block,
                          p.matcher == Matcher::kBm ? "bm" : "sgbm");
    if (p.uniqueness_ratio < 0 || p.uniqueness_ratio > 100)
        return make_error("uniqueness_ratio = {}: must be in [0, 100]", p.uniqueness_ratio);
    if (p.speckle_window < 0 || p.speckle_range < 0)
        return make_error("speckle_window = {}, speckle_range = {}: must be >= 0", p.speckle_window,
                          p.speckle_range);
    return ok();
}

Result<DisparityEstimator> DisparityEstimator::create(const MatcherParams& p) {
    if (auto v = validate(p); !v) return v.error();
    DisparityEstimator d;
    d.params_ = p;
    if (p.matcher == Matcher::kSgbm) {
        const int cn = 1, b = p.block_size;
        // P1, P2 as OpenCV's stereo_match sample: smoothness penalties scaled by the window area.
        d.matcher_ = cv::StereoSGBM::create(p.min_disparity, p.num_disparities, b, 8 * cn * b * b,
                                            32 * cn * b * b, 1, 63, p.uniqueness_ratio,
                                            p.speckle_window, p.speckle_range,
                                            cv::StereoSGBM::MODE_SGBM_3WAY);
    } else {
        auto bm = cv::StereoBM::create(p.num_disparities, p.block_size);
        bm->setMinDisparity(p.min_disparity);
        bm->setUniquenessRatio(p.uniqueness_ratio);
        bm->setSpeckleWindowSize(p.speckle_window);
        bm->setSpeckleRange(p.speckle_range);
        bm->setPreFilterCap(31);
        bm->setTextureThreshold(10);
        d.matcher_ = bm;
    }
    return d;
}

void DisparityEstimator::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) const {
    matcher_->compute(left, right, disp16_);
    // Fixed point with 4 fractional bits; invalid pixels come out as (min_disparity - 1) * 16.
    disp16_.convertTo(disparity, CV_32F, 1.0 / 16.0);
}

void disparity_to_depth(const cv::Mat& disparity, double fx, double baseline_m, float min_depth_m,
                        float max_depth_m, cv::Mat& depth) {
    CV_Assert(disparity.type() == CV_32F);
    depth.create(disparity.size(), CV_32F);
    const float fb = static_cast<float>(fx * baseline_m);
    for (int v = 0; v < disparity.rows; ++v) {
        const float* d = disparity.ptr<float>(v);
        float* z = depth.ptr<float>(v);
        for (int u = 0; u < disparity.cols; ++u) {
            float zz = d[u] > 0.f ? fb / d[u] : 0.f;
            z[u] = (zz >= min_depth_m && zz <= max_depth_m) ? zz : 0.f;
        }
    }
}

msgs::CameraInfo rectified_camera_info(const StereoRectifier& r, float min_depth_m, float max_depth_m) {
    msgs::CameraInfo info{};
    info.width = static_cast<uint32_t>(r.output_size().width);
    info.height = static_cast<uint32_t>(r.output_size().height);
    info.fx = r.fx();
    info.fy = r.fy();
    info.cx = r.cx() + 0.5;
    info.cy = r.cy() + 0.5;
    for (int i = 0; i < 16; ++i) info.world_from_camera[i] = (i % 5 == 0) ? 1.0 : 0.0;
    info.min_depth_m = min_depth_m;
    info.max_depth_m = max_depth_m;
    return info;
}

}  // namespace holo::zed2
