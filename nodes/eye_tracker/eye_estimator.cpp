#include "nodes/eye_tracker/eye_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace holo::eye {

std::optional<std::array<double, 3>> lift_eye_camera(const cv::Rect2d& box, const cv::Mat& depth_m,
                                                     const msgs::CameraInfo& info, const LiftParams& p) {
    if (depth_m.empty() || depth_m.type() != CV_32F) return std::nullopt;
    const double f = p.depth_roi_frac;
    const cv::Rect roi = cv::Rect(cv::Rect2d(box.x + box.width * (1 - f) / 2, box.y + box.height * (1 - f) / 2,
                                             box.width * f, box.height * f)) &
                         cv::Rect(0, 0, depth_m.cols, depth_m.rows);
    std::vector<float> z;
    z.reserve(static_cast<size_t>(std::max(0, roi.area())));
    for (int v = roi.y; v < roi.y + roi.height; ++v) {
        const float* row = depth_m.ptr<float>(v);
        for (int u = roi.x; u < roi.x + roi.width; ++u) {
            const float d = row[u];
            if (d > info.min_depth_m && d < info.max_depth_m) z.push_back(d);
        }
    }
    if (static_cast<int>(z.size()) < p.min_valid_depths) return std::nullopt;
    const size_t k = std::min(z.size() - 1, static_cast<size_t>(p.depth_percentile * (z.size() - 1)));
    std::nth_element(z.begin(), z.begin() + static_cast<long>(k), z.end());
    const double depth = z[k];
    // Box coordinates and cx, cy both put pixel u's centre at u + 0.5.
    const double u = box.x + box.width / 2, v = box.y + box.height * p.eye_height_frac;
    return std::array<double, 3>{(u - info.cx) / info.fx * depth, (v - info.cy) / info.fy * depth, depth};
}

std::array<double, 3> camera_to_world(const msgs::CameraInfo& info, const std::array<double, 3>& x) {
    const double* t = info.world_from_camera;
    std::array<double, 3> w{};
    for (int r = 0; r < 3; ++r) w[r] = t[r] * x[0] + t[4 + r] * x[1] + t[8 + r] * x[2] + t[12 + r];
    return w;
}

std::optional<EyeEstimate> EyeEstimator::hold() {
    if (last_ && ++missing_ <= p_.hold_frames) {
        EyeEstimate held = *last_;
        held.held = true;
        held.confidence *= 0.5;
        return held;
    }
    last_.reset();
    filter_.reset();
    return std::nullopt;
}

Result<EyeEstimator> EyeEstimator::create(const EyeEstimatorParams& p) {
    auto t = HeadTracker::create(p.head);
    if (!t) return t.error();
    return EyeEstimator(p, std::move(*t));
}

std::optional<EyeEstimate> EyeEstimator::update(const cv::Mat& bgr, const cv::Mat& depth_m,
                                                const msgs::CameraInfo& info, int64_t stamp_ns) {
    // A face has a physical size: a hit whose width at its measured depth is not a head's is a
    // texture in the background (the cascade's typical false positive), not a visitor.
    auto plausible = [&](const cv::Rect& r) {
        auto x = lift_eye_camera(r, depth_m, info, p_.lift);
        if (!x || (*x)[2] > p_.lift.max_distance_m) return false;
        const double width_m = r.width * (*x)[2] / info.fx;
        return width_m >= p_.lift.min_face_width_m && width_m <= p_.lift.max_face_width_m;
    };
    last_obs_ = head_.update(bgr, plausible);
    std::optional<std::array<double, 3>> cam;
    if (last_obs_.found) cam = lift_eye_camera(last_obs_.box, depth_m, info, p_.lift);
    if (!cam) return hold();
    const auto world = camera_to_world(info, *cam);
    if (last_) {
        double d2 = 0;
        for (int i = 0; i < 3; ++i) d2 += (world[i] - last_->position_world[i]) * (world[i] - last_->position_world[i]);
        if (std::sqrt(d2) > p_.max_jump_m) {
            if (!last_obs_.from_detection) {
                // A head does not move half a metre in one frame: the tracker slid onto something
                // else (an occluder, the background). Drop the track and hold until a face is found.
                head_.reset();
                last_obs_.found = false;
                return hold();
            }
            filter_.reset();  // a fresh detection far away: another visitor
        }
    }
    missing_ = 0;
    EyeEstimate e;
    e.position_world = filter_.filter(world, static_cast<double>(stamp_ns) * 1e-9);
    e.confidence = last_obs_.confidence;
    e.tracking = !last_obs_.from_detection;
    last_ = e;
    return e;
}

}  // namespace holo::eye
