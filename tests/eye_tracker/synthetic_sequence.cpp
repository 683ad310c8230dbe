#include "tests/eye_tracker/synthetic_sequence.hpp"

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace holo::eye::testing {

namespace {
constexpr double kFaceWidthM = 0.16;  // brow-to-chin box a frontal Haar cascade reports
// messi5.jpg: the cascade finds the face at (226, 94, 38 x 38); crop 2x around it.
const cv::Rect kFaceBox(226, 94, 38, 38);
}  // namespace

std::optional<SyntheticVisitor> SyntheticVisitor::load(const std::string& dir) {
    cv::Mat src = cv::imread(dir + "/messi5.jpg");
    cv::Mat bg = cv::imread(dir + "/home.jpg");
    if (src.empty() || bg.empty()) return std::nullopt;
    SyntheticVisitor v;
    const cv::Rect crop(kFaceBox.x - 19, kFaceBox.y - 19, 76, 76);
    v.face_ = src(crop).clone();
    v.anchor_ = cv::Point2d(kFaceBox.x + kFaceBox.width / 2.0 - crop.x,
                            kFaceBox.y + 0.4 * kFaceBox.height - crop.y);
    v.crop_width_m_ = kFaceWidthM * crop.width / kFaceBox.width;
    v.mask_ = cv::Mat(crop.size(), CV_32F, cv::Scalar(0));
    cv::ellipse(v.mask_, cv::Point(38, 40), cv::Size(28, 36), 0, 0, 360, cv::Scalar(1), -1);
    cv::GaussianBlur(v.mask_, v.mask_, cv::Size(9, 9), 3);
    cv::resize(bg, v.background_, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
    v.info_.width = 640;
    v.info_.height = 480;
    v.info_.fx = v.info_.fy = 500;
    v.info_.cx = 320;
    v.info_.cy = 240;
    for (int i = 0; i < 16; ++i) v.info_.world_from_camera[i] = (i % 5 == 0) ? 1 : 0;
    v.info_.min_depth_m = 0.2f;
    v.info_.max_depth_m = 20.f;
    return v;
}

std::array<double, 3> SyntheticVisitor::trajectory(double t) {
    // A visitor strolling sideways and leaning in: 0.25 m amplitude at 0.15 Hz, depth 0.9-1.3 m.
    return {0.25 * std::sin(2 * M_PI * 0.15 * t), 0.03 * std::sin(2 * M_PI * 0.4 * t),
            1.1 + 0.2 * std::sin(2 * M_PI * 0.1 * t + 1.0)};
}

SyntheticFrame SyntheticVisitor::empty() const {
    SyntheticFrame f;
    f.bgr = background_.clone();
    f.depth = cv::Mat(background_.size(), CV_32F, cv::Scalar(3.0f));
    f.face_visible = false;
    return f;
}

SyntheticFrame SyntheticVisitor::render(int i, int occlude_from, int occlude_to) const {
    SyntheticFrame f;
    const double t = i / 30.0;
    f.eye_camera = trajectory(t);
    const double z = f.eye_camera[2];
    const double scale = info_.fx * crop_width_m_ / z / face_.cols;   // output px per crop px
    // Pixel (in message convention) of the eye, then the crop's top-left so the anchor lands there.
    const double ue = info_.fx * f.eye_camera[0] / z + info_.cx;
    const double ve = info_.fy * f.eye_camera[1] / z + info_.cy;
    cv::Mat m = (cv::Mat_<double>(2, 3) << scale, 0, ue - anchor_.x * scale, 0, scale, ve - anchor_.y * scale);
    // warpAffine maps pixel centres (integers); the crop's edge convention adds half a pixel each way.
    m.at<double>(0, 2) += 0.5 * scale - 0.5;
    m.at<double>(1, 2) += 0.5 * scale - 0.5;
    cv::Mat face, mask;
    cv::warpAffine(face_, face, m, background_.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::warpAffine(mask_, mask, m, background_.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    f.bgr = background_.clone();
    f.depth = cv::Mat(background_.size(), CV_32F, cv::Scalar(3.0f));
    for (int v = 0; v < f.bgr.rows; ++v) {
        const float* a = mask.ptr<float>(v);
        const cv::Vec3b* s = face.ptr<cv::Vec3b>(v);
        cv::Vec3b* d = f.bgr.ptr<cv::Vec3b>(v);
        float* dz = f.depth.ptr<float>(v);
        for (int u = 0; u < f.bgr.cols; ++u) {
            if (a[u] <= 0.01f) continue;
            for (int c = 0; c < 3; ++c) d[u][c] = cv::saturate_cast<uint8_t>(a[u] * s[u][c] + (1 - a[u]) * d[u][c]);
            if (a[u] > 0.5f) dz[u] = static_cast<float>(z);
        }
    }
    if (i >= occlude_from && i < occlude_to) {
        // A hand-sized board sweeps in front of the face at 0.5 m.
        const cv::Rect occ(static_cast<int>(ue) - 90, static_cast<int>(ve) - 90, 180, 200);
        const cv::Rect clipped = occ & cv::Rect(0, 0, 640, 480);
        f.bgr(clipped).setTo(cv::Scalar(60, 110, 160));
        cv::randn(f.bgr(clipped), cv::Scalar(60, 110, 160), cv::Scalar(25, 25, 25));
        f.depth(clipped).setTo(0.5f);
        f.face_visible = false;
    }
    return f;
}

}  // namespace holo::eye::testing
