#pragma once
// A cloud shaped like what the merger filters in the exhibit (a standing figure seen by the base
// cameras, thinned to about one point per centimetre): points on a body-sized cylinder and a
// floor patch with millimetres of depth noise, plus a share of flying pixels scattered behind the
// surface. Seeded, so a test and bench_merger see the same cloud.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "msgs/point_cloud.hpp"
#include "nodes/point_cloud_merger/cloud_merge.hpp"

namespace holo::merger::testing {

inline std::vector<msgs::CloudPoint> figure_cloud(uint32_t seed, float spacing_m = 0.01f,
                                                  float flying_share = 0.02f) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.003f);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::vector<msgs::CloudPoint> pts;
    auto add = [&](float x, float y, float z) {
        msgs::CloudPoint p{};
        p.x = x; p.y = y; p.z = z;
        p.radius = 0.006f;
        pts.push_back(p);
    };
    // Front half of a cylinder (radius 0.2 m, 1.7 m tall) 1.2 m in front of the base.
    const float r = 0.2f;
    for (float h = 0.0f; h < 1.7f; h += spacing_m)
        for (float a = 0.0f; a < float(M_PI); a += spacing_m / r) {
            const float rr = r + noise(rng);
            add(1.2f + rr * std::cos(a + float(M_PI / 2)), rr * std::sin(a + float(M_PI / 2)) - 0.0f, h - 0.6f);
        }
    // A floor patch under it.
    for (float x = 0.8f; x < 1.6f; x += spacing_m)
        for (float y = -0.4f; y < 0.4f; y += spacing_m) add(x, y, -0.6f + noise(rng));
    // Flying pixels: displaced 5-60 cm behind random surface points.
    const size_t n = pts.size();
    const size_t flying = size_t(float(n) * flying_share);
    for (size_t i = 0; i < flying; ++i) {
        msgs::CloudPoint p = pts[size_t(u01(rng) * float(n - 1))];
        const float d = 0.05f + 0.55f * u01(rng);
        p.x += d;
        p.y += 0.1f * d * (u01(rng) - 0.5f);
        pts.push_back(p);
    }
    return pts;
}


/// Four 640x360 cameras on the sides of the base, each seeing the figure as an upright ellipse
/// (about 16 % of the frame) at 1.1-1.4 m, with holes in its depth (2 % of its pixels invalid, as
/// the depth filter leaves some), a strip of it cut by the left border of camera 3, and colour
/// everywhere. Seeded; the storage lives as long as the object.
struct FigureCameras {
    static constexpr int kWidth = 640, kHeight = 360;
    std::vector<std::vector<uint8_t>> color, mask;
    std::vector<std::vector<float>> depth;
    std::vector<CameraFrame> frames;

    explicit FigureCameras(uint32_t seed, int cameras = 4) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u01(0.0f, 1.0f);
        const size_t n = size_t(kWidth) * kHeight;
        for (int c = 0; c < cameras; ++c) {
            color.emplace_back(n * 3);
            mask.emplace_back(n, uint8_t(0));
            depth.emplace_back(n, 0.0f);
            for (auto& b : color.back()) b = uint8_t(u01(rng) * 255.0f);
            const float cx = c == 3 ? 40.0f : 300.0f + 20.0f * float(c), cy = 190.0f;
            const float rx = 0.125f * kWidth, ry = 0.42f * kHeight;
            for (int v = 0; v < kHeight; ++v)
                for (int u = 0; u < kWidth; ++u) {
                    const float dx = (u + 0.5f - cx) / rx, dy = (v + 0.5f - cy) / ry;
                    if (dx * dx + dy * dy >= 1.0f) continue;
                    const size_t i = size_t(v) * kWidth + size_t(u);
                    mask.back()[i] = 255;
                    depth.back()[i] = u01(rng) < 0.02f ? 0.0f : 1.1f + 0.3f * (dx * dx + dy * dy) + 0.01f * u01(rng);
                }
            CameraFrame f;
            msgs::CameraInfo& info = f.info;
            info.width = kWidth;
            info.height = kHeight;
            info.fx = info.fy = 380.0;
            info.cx = kWidth / 2.0;
            info.cy = kHeight / 2.0;
            // Camera c on side c of the base, looking at the centre (camera z = inward).
            const double a = double(c) * M_PI / 2.0, ca = std::cos(a), sa = std::sin(a);
            const double fwd[3] = {-ca, -sa, 0}, right[3] = {-sa, ca, 0}, down[3] = {0, 0, -1};
            double m[16] = {right[0], right[1], right[2], 0, down[0], down[1], down[2], 0,
                            fwd[0],   fwd[1],   fwd[2],   0, 1.2 * ca, 1.2 * sa, -0.3, 1};
            std::copy(m, m + 16, info.world_from_camera);
            info.min_depth_m = 0.2f;
            info.max_depth_m = 20.0f;
            f.camera_index = uint8_t(c);
            f.width = kWidth;
            f.height = kHeight;
            f.color = color.back().data();
            f.color_step = size_t(kWidth) * 3;
            f.depth = depth.back().data();
            f.depth_step = size_t(kWidth) * 4;
            f.mask = mask.back().data();
            f.mask_step = size_t(kWidth);
            frames.push_back(f);
        }
    }
    FigureCameras(const FigureCameras&) = delete;
    FigureCameras& operator=(const FigureCameras&) = delete;
};

}  // namespace holo::merger::testing
