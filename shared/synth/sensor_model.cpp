#include "shared/synth/sensor_model.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "shared/scene/texture.hpp"
#include "shared/synth/image_io.hpp"

namespace holo::synth {
namespace {

uint64_t splitmix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

enum Stream : uint64_t { kColor = 1, kFlying = 2, kFlyMix = 3, kDepth = 4, kFlicker = 5 };

/// A generator for one frame of one camera: stream + pixel index pick the number.
struct FrameRng {
    uint64_t key;
    float uniform(uint64_t stream, uint64_t index) const {
        return static_cast<float>(splitmix(key ^ splitmix(stream * 0x100000001B3ull + index)) >> 40) * 0x1p-24f;
    }
    float gaussian(uint64_t stream, uint64_t index) const {
        float u1 = std::max(uniform(stream, 2 * index), 1e-7f);
        float u2 = uniform(stream, 2 * index + 1);
        return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.28318530718f * u2);
    }
};

}  // namespace

float hash_uniform(uint64_t seed, uint64_t stream, uint64_t index) {
    return FrameRng{splitmix(seed)}.uniform(stream, index);
}

float depth_sigma_m(const scene::SensorModel& m, double fx, float z) {
    return static_cast<float>(z * z * m.disparity_sigma_px / (fx * m.baseline_m));
}

void apply_sensor_model(const scene::SensorModel& m, const msgs::CameraInfo& info, int camera_index,
                        uint64_t frame_index, const cv::Mat& radiance, const cv::Mat& depth, cv::Mat& rgb8,
                        cv::Mat& depth_out, SensorStats* stats) {
    const int w = radiance.cols, h = radiance.rows;
    SensorStats st;
    FrameRng rng{splitmix(splitmix(m.seed) ^ splitmix(static_cast<uint64_t>(camera_index) << 48 ^ frame_index))};
    const bool on = m.enabled;

    if (on && m.color_noise && m.color_sigma > 0.0f) {
        cv::Mat noisy(h, w, CV_32FC3);
        for (int v = 0; v < h; ++v) {
            const float* in = radiance.ptr<float>(v);
            float* o = noisy.ptr<float>(v);
            for (int i = 0; i < w * 3; ++i)
                o[i] = in[i] + m.color_sigma * rng.gaussian(kColor, static_cast<uint64_t>(v) * w * 3 + i);
        }
        rgb8 = to_srgb8(noisy);
    } else {
        rgb8 = to_srgb8(radiance);
    }

    cv::Mat d = depth.clone();
    if (!on) {
        for (int v = 0; v < h; ++v) {
            float* row = d.ptr<float>(v);
            for (int u = 0; u < w; ++u)
                if (row[u] < info.min_depth_m || row[u] > info.max_depth_m) row[u] = 0.0f;
        }
        depth_out = d;
        if (stats) *stats = st;
        return;
    }
    // Jump detection on the ideal depth (0 = nothing hit counts as infinitely far).
    auto z_at = [&](int u, int v) {
        float z = depth.at<float>(v, u);
        return z > 0.0f ? z : 1e9f;
    };
    const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
    if (m.flying_pixels && m.flying_probability > 0.0f) {
        for (int v = 0; v < h; ++v) {
            for (int u = 0; u < w; ++u) {
                float z = z_at(u, v);
                if (z >= 1e9f) continue;
                for (int k = 0; k < 4; ++k) {
                    int uu = u + du[k], vv = v + dv[k];
                    if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
                    float zn = z_at(uu, vv);
                    if (zn >= 1e9f || std::abs(zn - z) <= m.edge_jump_m) continue;
                    uint64_t idx = static_cast<uint64_t>(v) * w + u;
                    if (rng.uniform(kFlying, idx) < m.flying_probability) {
                        float a = rng.uniform(kFlyMix, idx);
                        d.at<float>(v, u) = z + a * (zn - z);
                        ++st.flying;
                    }
                    break;
                }
            }
        }
    }
    if (m.edge_holes && m.edge_width_px > 0) {
        cv::Mat drop(h, w, CV_8UC1, cv::Scalar(0));
        const int r = m.edge_width_px;
        for (int v = 0; v < h; ++v) {
            for (int u = 0; u < w; ++u) {
                float z = z_at(u, v);
                bool far_side = false;
                for (int k = 0; k < 4 && !far_side; ++k) {
                    for (int s = 1; s <= r && !far_side; ++s) {
                        int uu = u + du[k] * s, vv = v + dv[k] * s;
                        if (uu < 0 || vv < 0 || uu >= w || vv >= h) break;
                        if (z - z_at(uu, vv) > m.edge_jump_m) far_side = true;
                    }
                }
                if (far_side) drop.at<uint8_t>(v, u) = 1;
            }
        }
        for (int v = 0; v < h; ++v)
            for (int u = 0; u < w; ++u)
                if (drop.at<uint8_t>(v, u) && d.at<float>(v, u) > 0.0f) {
                    d.at<float>(v, u) = 0.0f;
                    ++st.edge_holes;
                }
    }
    if (m.textureless_holes && m.textureless_drop > 0.0f) {
        cv::Mat lum(h, w, CV_32FC1);
        for (int v = 0; v < h; ++v) {
            const float* in = radiance.ptr<float>(v);
            float* o = lum.ptr<float>(v);
            for (int u = 0; u < w; ++u) o[u] = 0.2126f * in[3 * u] + 0.7152f * in[3 * u + 1] + 0.0722f * in[3 * u + 2];
        }
        cv::Mat mean, mean2;
        cv::Size win(m.textureless_window_px, m.textureless_window_px);
        cv::boxFilter(lum, mean, CV_32F, win, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
        cv::boxFilter(lum.mul(lum), mean2, CV_32F, win, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
        // Blobs of about 12 px that drift over ~10 frames; threshold so `drop` of the area is covered
        // (the value noise is roughly uniform after its contrast stretch; measured, not exact).
        const float t = static_cast<float>(frame_index) * 0.1f;
        const uint32_t nseed = static_cast<uint32_t>(m.seed * 7 + camera_index);
        for (int v = 0; v < h; ++v) {
            for (int u = 0; u < w; ++u) {
                float var = mean2.at<float>(v, u) - mean.at<float>(v, u) * mean.at<float>(v, u);
                if (std::sqrt(std::max(var, 0.0f)) >= m.textureless_contrast) continue;
                float n = scene::value_noise(glm::vec3(u / 12.0f, v / 12.0f, t), nseed);
                if (n < m.textureless_drop && d.at<float>(v, u) > 0.0f) {
                    d.at<float>(v, u) = 0.0f;
                    ++st.textureless_holes;
                }
            }
        }
    }
    for (int v = 0; v < h; ++v) {
        float* row = d.ptr<float>(v);
        for (int u = 0; u < w; ++u) {
            if (row[u] <= 0.0f) continue;
            uint64_t idx = static_cast<uint64_t>(v) * w + u;
            if (m.depth_noise) row[u] += depth_sigma_m(m, info.fx, row[u]) * rng.gaussian(kDepth, idx);
            if (m.flicker && rng.uniform(kFlicker, idx) < m.flicker_dropout) {
                row[u] = 0.0f;
                ++st.flicker;
                continue;
            }
            if (row[u] < info.min_depth_m || row[u] > info.max_depth_m) {
                row[u] = 0.0f;
                ++st.out_of_range;
            }
        }
    }
    depth_out = d;
    if (stats) *stats = st;
}

}  // namespace holo::synth
