#pragma once
// A seeded sequence of 640x360 camera frames of a figure (an upright ellipse, about 16 % of the
// frame) walking across the image, as the depth filter sees it: textured colour, depth 1.1-1.4 m
// with sensor noise and 2 % holes, the mask phi_i, and the predecessor flow of its motion inside
// the mask (with a little noise; zero outside). Frame `empty_at` has an empty mask; `border`
// puts the figure across the left border. Shared by pull_push_filter_test and bench_pull_push.

#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace holo::tdf::testing {

struct FigureFrame {
    cv::Mat color, depth, mask, flow;
};

inline FigureFrame figure_frame(int index, bool border = false, int empty_at = -1, uint32_t seed = 1) {
    const int w = 640, h = 360;
    const float step = 3.0f;  // pixels per frame
    cv::RNG rng(seed * 7919u + uint32_t(index));
    FigureFrame f;
    f.color.create(h, w, CV_8UC3);
    rng.fill(f.color, cv::RNG::UNIFORM, 0, 256);
    f.depth = cv::Mat::zeros(h, w, CV_32F);
    f.mask = cv::Mat::zeros(h, w, CV_8U);
    f.flow = cv::Mat::zeros(h, w, CV_32FC2);
    if (index == empty_at) return f;
    const float cx = (border ? 20.0f : 220.0f) + step * float(index), cy = 190.0f;
    const float rx = 80.0f, ry = 151.0f;
    for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
            const float dx = (u + 0.5f - cx) / rx, dy = (v + 0.5f - cy) / ry;
            const float r2 = dx * dx + dy * dy;
            if (r2 >= 1.0f) continue;
            f.mask.at<uint8_t>(v, u) = 255;
            const float hole = rng.uniform(0.0f, 1.0f);
            f.depth.at<float>(v, u) = hole < 0.02f ? 0.0f : 1.1f + 0.3f * r2 + float(rng.gaussian(0.004));
            f.flow.at<cv::Vec2f>(v, u) = {-step + float(rng.gaussian(0.3)), float(rng.gaussian(0.3))};
        }
    return f;
}

}  // namespace holo::tdf::testing
