#include "shared/synth/sensor_model.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "shared/scene/texture.hpp"
#include "shared/core/hash.hpp"
#include "shared/synth/image_io.hpp"

namespace holo::synth {
namespace {

enum Stream : uint64_t { kColor = 1, kFlying = 2, kFlyMix = 3, kDepth = 4, kFlicker = 5 };

/// A generator for one frame of one camera: stream + pixel index pick the number.
struct FrameRng {
    uint64_t key;
    float uniform(uint64_t stream, uint64_t index) const {
        return static_cast<float>(splitmix(key ^ splitmix(stream * 0x100000001B3ull + index)) >> 40) * 0x1p-24f;
    }
    /// Unit-variance, zero-mean noise from one hash: the sum of four 16-bit uniforms (Irwin-Hall,
    /// n = 4) scaled to variance 1. Its tails stop at 3.46 sigma, which a sensor model does not
    /// miss, and it costs no log/cos per sample (colour noise draws three per pixel per frame).
    float gaussian(uint64_t stream, uint64_t index) const {
        uint64_t h = splitmix(key ^ splitmix(stream * 0x100000001B3ull + index));
        float sum = static_cast<float>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48));
        return (sum * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
    }
};

/// The depth range of a hit pixel: nearer than min_depth_m is "too close" (the sensor knows
/// something is there, msgs/camera.hpp, so it does not say "unknown"), farther than max_depth_m is
/// unknown (0).
void apply_range(const msgs::CameraInfo& info, float& d, SensorStats& st) {
    if (d < info.min_depth_m) {
        d = msgs::kDepthTooClose;
        ++st.out_of_range;
        ++st.too_close;
    } else if (d > info.max_depth_m) {
        d = 0.0f;
        ++st.out_of_range;
    }
}

}  // namespace

float hash_uniform(uint64_t seed, uint64_t stream, uint64_t index) {
    return FrameRng{splitmix(seed)}.uniform(stream, index);
}

float depth_sigma_m(const scene::SensorModel& m, double fx, float z) {
    return static_cast<float>(z * z * m.disparity_sigma_px / (fx * m.baseline_m));
}

void apply_sensor_model(const scene::SensorModel& m, const msgs::CameraInfo& info, int camera_index,
                        uint64_t frame_index, const cv::Mat& radiance, const cv::Mat& depth, cv::Mat& rgb8,
                        cv::Mat& depth_out, SensorStats* stats, float gain) {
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
                o[i] = gain * in[i] + m.color_sigma * rng.gaussian(kColor, static_cast<uint64_t>(v) * w * 3 + i);
        }
        rgb8 = to_srgb8(noisy);
    } else {
        rgb8 = to_srgb8(radiance, gain);
    }

    cv::Mat d = depth.clone();
    if (!on) {
        for (int v = 0; v < h; ++v) {
            float* row = d.ptr<float>(v);
            for (int u = 0; u < w; ++u) {
                if (row[u] <= 0.0f) continue;  // nothing hit
                apply_range(info, row[u], st);
            }
        }
        depth_out = d;
        if (stats) *stats = st;
        return;
    }
    // Jump detection on the ideal depth (0 = nothing hit counts as infinitely far).
    // Ideal depth with 0 (nothing hit) as "infinitely far", with a border of the same so the
    // neighbour loops need no bounds checks.
    const int pad = std::max(m.edge_width_px, 1);
    cv::Mat zp;
    cv::copyMakeBorder(depth, zp, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
    zp.setTo(1e9f, zp == 0.0f);
    auto z_at = [&](int u, int v) { return zp.at<float>(v + pad, u + pad); };
    const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
    if (m.flying_pixels && m.flying_probability > 0.0f) {
        for (int v = 0; v < h; ++v) {
            for (int u = 0; u < w; ++u) {
                float z = z_at(u, v);
                if (z >= 1e9f) continue;
                for (int k = 0; k < 4; ++k) {
                    int uu = u + du[k], vv = v + dv[k];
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
        // Far side of a jump: some pixel within edge_width_px along a row or column is nearer by
        // more than edge_jump_m, i.e. the minimum over a plus-shaped window (an erosion) is.
        const int r = m.edge_width_px;
        cv::Mat nearest;
        cv::erode(zp(cv::Rect(pad, pad, w, h)), nearest,
                  cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(2 * r + 1, 2 * r + 1)), cv::Point(-1, -1), 1,
                  cv::BORDER_CONSTANT, cv::Scalar(1e9f));
        for (int v = 0; v < h; ++v) {
            const float* zr = zp.ptr<float>(v + pad) + pad;
            const float* nr = nearest.ptr<float>(v);
            float* dr = d.ptr<float>(v);
            for (int u = 0; u < w; ++u) {
                if (dr[u] > 0.0f && nr[u] < 1e9f && zr[u] - nr[u] > m.edge_jump_m) {
                    dr[u] = 0.0f;
                    ++st.edge_holes;
                }
            }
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
        // The noise is smooth at that scale, so it is evaluated on a 4x coarser grid and
        // interpolated (16x fewer evaluations, same blobs).
        const float t = static_cast<float>(frame_index) * 0.1f;
        const uint32_t nseed = static_cast<uint32_t>(m.seed * 7 + camera_index);
        cv::Mat coarse((h + 3) / 4 + 1, (w + 3) / 4 + 1, CV_32FC1), noise;
        for (int v = 0; v < coarse.rows; ++v)
            for (int u = 0; u < coarse.cols; ++u)
                coarse.at<float>(v, u) = scene::value_noise(glm::vec3(u * 4 / 12.0f, v * 4 / 12.0f, t), nseed);
        cv::resize(coarse, noise, cv::Size(coarse.cols * 4, coarse.rows * 4), 0, 0, cv::INTER_LINEAR);
        for (int v = 0; v < h; ++v) {
            const float* mr = mean.ptr<float>(v);
            const float* m2 = mean2.ptr<float>(v);
            const float* nr = noise.ptr<float>(v);
            for (int u = 0; u < w; ++u) {
                float var = m2[u] - mr[u] * mr[u];
                if (var >= m.textureless_contrast * m.textureless_contrast) continue;
                float n = nr[u];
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
            apply_range(info, row[u], st);
        }
    }
    depth_out = d;
    if (stats) *stats = st;
}

}  // namespace holo::synth
