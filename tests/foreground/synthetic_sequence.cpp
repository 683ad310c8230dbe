#include "tests/foreground/synthetic_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace holo::fgeval {

namespace {

constexpr float kPi = 3.14159265f;
constexpr float kFigureTexPerM = 400.0f;  // texels per metre on the figure
constexpr float kWallTexPerM = 160.0f;

// Multi-octave value noise, per channel, tinted: enough structure at every scale for DIS and MOG2.
cv::Mat make_texture(int w, int h, uint64_t seed, cv::Scalar tint) {
    cv::RNG rng(seed);
    cv::Mat acc = cv::Mat::zeros(h, w, CV_32FC3);
    float amp = 1.0f, total = 0.0f;
    for (int cell : {48, 16, 6, 2}) {
        cv::Mat small(std::max(2, h / cell), std::max(2, w / cell), CV_32FC3);
        rng.fill(small, cv::RNG::UNIFORM, 0.0, 1.0);
        cv::Mat up;
        cv::resize(small, up, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
        acc += up * amp;
        total += amp;
        amp *= 0.7f;
    }
    acc /= total;
    cv::Mat out;
    std::vector<cv::Mat> ch;
    cv::split(acc, ch);
    for (int c = 0; c < 3; ++c) ch[size_t(c)] = ch[size_t(c)] * 200.0 * (tint[c] / 255.0) + 25.0;
    cv::merge(ch, acc);
    acc.convertTo(out, CV_8UC3);
    return out;
}

}  // namespace

SyntheticSequence::SyntheticSequence(const SequenceParams& p) : p_(p) {
    fx_ = float(p.width) * 0.5f / std::tan(p.hfov_deg * 0.5f * kPi / 180.0f);
    fy_ = fx_;  // square pixels: vfov follows from the aspect ratio
    cx_ = float(p.width) * 0.5f;
    cy_ = float(p.height) * 0.5f;
    wall_tex_ = make_texture(int(12 * kWallTexPerM), int(8 * kWallTexPerM), p.seed * 7 + 1,
                             cv::Scalar(210, 200, 170));
    figure_tex_ = make_texture(int(1.2f * kFigureTexPerM), int(1.6f * kFigureTexPerM),
                               p.seed * 7 + 2, cv::Scalar(90, 140, 255));
    // Holes: smooth noise in figure coordinates, thresholded at the quantile that covers
    // hole_fraction of it; it drifts so the holes wander like a stereo camera's do.
    cv::Mat n(int(1.6f * kFigureTexPerM) / 8, int(3.0f * kFigureTexPerM) / 8, CV_32F);
    cv::RNG rng(p.seed * 7 + 3);
    rng.fill(n, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::resize(n, hole_noise_, cv::Size(int(3.0f * kFigureTexPerM), int(1.6f * kFigureTexPerM)), 0, 0,
               cv::INTER_CUBIC);
    std::vector<float> values(hole_noise_.begin<float>(), hole_noise_.end<float>());
    const size_t q = size_t(std::clamp(p.hole_fraction, 0.0f, 1.0f) * float(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + long(q), values.end());
    hole_threshold_ = p.hole_fraction > 0.0f ? values[q] : -1.0f;
}

Frame SyntheticSequence::frame(int k) const {
    Frame f;
    f.seq = uint64_t(k);
    f.background = k < p_.background_frames;
    const int w = p_.width, h = p_.height;
    const int j = k - p_.background_frames;
    const float t = float(std::max(j, 0) / p_.rate_hz);
    float tx = 0.0f, ty = 0.15f, tz = 0.0f;
    if (p_.motion == Motion::kMoving) {
        tx = 0.35f * std::sin(2.0f * kPi * t / 4.0f);
        tz = 0.15f * std::sin(2.0f * kPi * t / 3.0f);
    }
    const float bulge = 0.08f, radius = 0.3f;
    const float zc = p_.figure_m + bulge + tz;

    cv::Mat fig_x(h, w, CV_32F), fig_y(h, w, CV_32F), hole_x(h, w, CV_32F), hole_y(h, w, CV_32F);
    cv::Mat wall_x(h, w, CV_32F), wall_y(h, w, CV_32F);
    f.gt_depth = cv::Mat(h, w, CV_32F, cv::Scalar(p_.wall_m));
    f.gt_mask = cv::Mat::zeros(h, w, CV_8U);
    const float drift = 25.0f * t;  // texels per second
    for (int v = 0; v < h; ++v) {
        const float yn = (float(v) + 0.5f - cy_) / fy_;
        for (int u = 0; u < w; ++u) {
            const float xn = (float(u) + 0.5f - cx_) / fx_;
            wall_x.at<float>(v, u) = (xn * p_.wall_m + 6.0f) * kWallTexPerM;
            wall_y.at<float>(v, u) = (yn * p_.wall_m + 4.0f) * kWallTexPerM;
            if (f.background) continue;
            // Ray against the curved front surface Z(X) = zc - bulge * (1 - ((X - tx) / r)^2).
            float z = zc;
            for (int it = 0; it < 4; ++it) {
                const float q = std::min(1.0f, std::fabs(xn * z - tx) / radius);
                z = zc - bulge * (1.0f - q * q);
            }
            const float X = xn * z - tx, Y = yn * z - ty;
            const bool torso = std::fabs(X) < 0.25f && Y > -0.15f && Y < 0.9f;
            const bool head = X * X + (Y + 0.32f) * (Y + 0.32f) < 0.13f * 0.13f;
            if (!torso && !head) continue;
            f.gt_mask.at<uint8_t>(v, u) = 255;
            f.gt_depth.at<float>(v, u) = z;
            fig_x.at<float>(v, u) = (X + 0.6f) * kFigureTexPerM;
            fig_y.at<float>(v, u) = (Y + 0.6f) * kFigureTexPerM;
            hole_x.at<float>(v, u) = (X + 0.6f) * kFigureTexPerM + drift + 600.0f;
            hole_y.at<float>(v, u) = (Y + 0.6f) * kFigureTexPerM;
        }
    }
    cv::Mat wall, fig;
    cv::remap(wall_tex_, wall, wall_x, wall_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    f.color = wall;
    if (!f.background) {
        cv::remap(figure_tex_, fig, fig_x, fig_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        fig.copyTo(f.color, f.gt_mask);
    }

    cv::RNG rng(p_.seed * 1000003ull + uint64_t(k) * 7919ull + 11);
    // Colour noise.
    cv::Mat noise(h, w, CV_32FC3), c32;
    rng.fill(noise, cv::RNG::NORMAL, 0.0, p_.color_sigma);
    f.color.convertTo(c32, CV_32FC3);
    c32 += noise;
    c32.convertTo(f.color, CV_8UC3);

    // Depth noise ~ z^2.
    const float k_sigma = p_.disparity_sigma_px / (fx_ * p_.baseline_m);
    cv::Mat dn(h, w, CV_32F);
    rng.fill(dn, cv::RNG::NORMAL, 0.0, 1.0);
    f.depth = f.gt_depth + dn.mul(f.gt_depth.mul(f.gt_depth)) * k_sigma;
    if (!f.background) {
        // Flying pixels across the silhouette: a depth mixed between the figure and the wall.
        cv::Mat near, far, inner, outer;
        const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
        cv::erode(f.gt_depth, near, k3);
        cv::dilate(f.gt_depth, far, k3);
        cv::dilate(f.gt_mask, outer, k3);
        cv::erode(f.gt_mask, inner, k3);
        cv::Mat hole_field;
        cv::remap(hole_noise_, hole_field, hole_x, hole_y, cv::INTER_LINEAR, cv::BORDER_REFLECT);
        for (int v = 0; v < h; ++v) {
            for (int u = 0; u < w; ++u) {
                float& d = f.depth.at<float>(v, u);
                const bool on_figure = f.gt_mask.at<uint8_t>(v, u) != 0;
                if (outer.at<uint8_t>(v, u) != 0 && inner.at<uint8_t>(v, u) == 0 &&
                    rng.uniform(0.0f, 1.0f) < p_.flying_probability) {
                    const float a = rng.uniform(0.0f, 1.0f);
                    d = near.at<float>(v, u) + a * (far.at<float>(v, u) - near.at<float>(v, u));
                }
                // Stereo loses the wall strip just left of the figure (occluded in one eye).
                if (!on_figure) {
                    for (int s = 1; s <= p_.edge_hole_px && u + s < w; ++s) {
                        if (f.gt_mask.at<uint8_t>(v, u + s) != 0) {
                            d = 0.0f;
                            break;
                        }
                    }
                } else if (hole_field.at<float>(v, u) < hole_threshold_) {
                    d = 0.0f;
                }
            }
        }
    }
    for (int v = 0; v < h; ++v) {
        float* d = f.depth.ptr<float>(v);
        for (int u = 0; u < w; ++u) {
            if (rng.uniform(0.0f, 1.0f) < p_.dropout) d[u] = 0.0f;
        }
    }
    return f;
}

}  // namespace holo::fgeval
