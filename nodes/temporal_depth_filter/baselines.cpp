#include "nodes/temporal_depth_filter/baselines.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "shared/core/check.hpp"

namespace holo::tdf {

namespace {

cv::Mat masked(const cv::Mat& depth, const cv::Mat& mask) {
    cv::Mat m = cv::Mat::zeros(depth.size(), CV_32F);
    depth.copyTo(m, mask);
    return m;
}

}  // namespace

MedianFilter::MedianFilter(int kernel, int frames) : kernel_(kernel), frames_(frames) {
    HOLO_CHECK(kernel >= 1 && kernel % 2 == 1, "median kernel %d must be odd and >= 1", kernel);
    HOLO_CHECK(frames >= 1, "median frames %d must be >= 1", frames);
}

void MedianFilter::process(const cv::Mat& depth, const cv::Mat& mask, cv::Mat& out) {
    if (!history_.empty() && history_.front().size() != depth.size()) history_.clear();
    history_.push_front(masked(depth, mask));
    while (int(history_.size()) > frames_) history_.pop_back();
    out = cv::Mat::zeros(depth.size(), CV_32F);
    const int r = kernel_ / 2;
    const int n_frames = int(history_.size());
    cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
        std::vector<float> vals;
        vals.reserve(size_t(kernel_ * kernel_ * n_frames));
        for (int v = rows.start; v < rows.end; ++v) {
            const uint8_t* m = mask.ptr<uint8_t>(v);
            float* o = out.ptr<float>(v);
            const int v0 = std::max(0, v - r), v1 = std::min(depth.rows - 1, v + r);
            for (int u = 0; u < depth.cols; ++u) {
                if (m[u] == 0) continue;
                const int u0 = std::max(0, u - r), u1 = std::min(depth.cols - 1, u + r);
                vals.clear();
                for (int f = 0; f < n_frames; ++f) {
                    const cv::Mat& h = history_[size_t(f)];
                    for (int y = v0; y <= v1; ++y) {
                        const float* hr = h.ptr<float>(y);
                        for (int x = u0; x <= u1; ++x) {
                            if (hr[x] > 0.0f) vals.push_back(hr[x]);
                        }
                    }
                }
                if (vals.empty()) continue;
                auto mid = vals.begin() + vals.size() / 2;
                std::nth_element(vals.begin(), mid, vals.end());
                o[u] = *mid;
            }
        }
    });
}

void TaaFilter::process(const cv::Mat& depth, const cv::Mat& mask, const cv::Mat& flow,
                        cv::Mat& out) {
    if (!history_.empty() && history_.size() != depth.size()) reset();
    out = cv::Mat::zeros(depth.size(), CV_32F);
    const bool have_history = !history_.empty() && !flow.empty();
    cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            const uint8_t* m = mask.ptr<uint8_t>(v);
            const float* d = depth.ptr<float>(v);
            float* o = out.ptr<float>(v);
            for (int u = 0; u < depth.cols; ++u) {
                if (m[u] == 0) continue;
                float lo = INFINITY, hi = 0.0f, sum = 0.0f;
                int n = 0;
                for (int y = std::max(0, v - 1); y <= std::min(depth.rows - 1, v + 1); ++y) {
                    const float* dr = depth.ptr<float>(y);
                    const uint8_t* mr = mask.ptr<uint8_t>(y);
                    for (int x = std::max(0, u - 1); x <= std::min(depth.cols - 1, u + 1); ++x) {
                        if (mr[x] == 0 || dr[x] <= 0.0f) continue;
                        lo = std::min(lo, dr[x]);
                        hi = std::max(hi, dr[x]);
                        sum += dr[x];
                        ++n;
                    }
                }
                const float cur = d[u] > 0.0f ? d[u] : (n > 0 ? sum / float(n) : 0.0f);
                float hist = 0.0f;
                if (have_history) {
                    const cv::Vec2f f = flow.at<cv::Vec2f>(v, u);
                    if (std::isfinite(f[0]) && std::isfinite(f[1])) {
                        const int pu = int(std::lround(float(u) + f[0]));
                        const int pv = int(std::lround(float(v) + f[1]));
                        if (pu >= 0 && pv >= 0 && pu < depth.cols && pv < depth.rows &&
                            prev_mask_.at<uint8_t>(pv, pu) != 0) {
                            hist = history_.at<float>(pv, pu);
                        }
                    }
                }
                if (hist > 0.0f && n > 0) hist = std::clamp(hist, lo, hi);
                if (cur > 0.0f && hist > 0.0f) {
                    o[u] = blend_ * cur + (1.0f - blend_) * hist;
                } else {
                    o[u] = cur > 0.0f ? cur : hist;
                }
            }
        }
    });
    out.copyTo(history_);
    mask.copyTo(prev_mask_);
}

RealsenseTemporalFilter::RealsenseTemporalFilter(float alpha, float delta_m, int persistence)
    : alpha_(alpha), delta_m_(delta_m), persistence_(persistence) {
    HOLO_CHECK(alpha >= 0.0f && alpha <= 1.0f, "alpha %g outside [0, 1]", double(alpha));
    HOLO_CHECK(persistence >= 0 && persistence <= 8, "persistence %d outside 0..8", persistence);
}

bool RealsenseTemporalFilter::credible(uint8_t history, int mode) {
    // (window of most recent frames, valid frames needed) per mode, as librealsense names them:
    // 1 "valid in 8/8", 2 "2/last 3", 3 "2/last 4", 4 "2/8", 5 "1/last 2", 6 "1/last 5",
    // 7 "1/8", 8 "always on", 0 disabled.
    static constexpr int kWindow[9] = {0, 8, 3, 4, 8, 2, 5, 8, 0};
    static constexpr int kNeeded[9] = {0, 8, 2, 2, 2, 1, 1, 1, 0};
    if (mode == 8) return true;
    if (mode <= 0 || mode > 8) return false;
    const unsigned window_bits = (1u << kWindow[mode]) - 1u;
    return std::popcount(unsigned(history) & window_bits) >= kNeeded[mode];
}

void RealsenseTemporalFilter::process(const cv::Mat& depth, const cv::Mat& mask, cv::Mat& out) {
    if (!last_.empty() && last_.size() != depth.size()) reset();
    if (last_.empty()) {
        last_ = cv::Mat::zeros(depth.size(), CV_32F);
        history_ = cv::Mat::zeros(depth.size(), CV_8U);
    }
    const cv::Mat cur_all = masked(depth, mask);
    out = cv::Mat::zeros(depth.size(), CV_32F);
    for (int v = 0; v < depth.rows; ++v) {
        const float* cur = cur_all.ptr<float>(v);
        float* last = last_.ptr<float>(v);
        uint8_t* hist = history_.ptr<uint8_t>(v);
        float* o = out.ptr<float>(v);
        for (int u = 0; u < depth.cols; ++u) {
            const float c = cur[u];
            const float p = last[u];
            // The history is a shift register, newest frame in bit 0; it holds the validity of
            // the frames before this one when the persistence test runs.
            const uint8_t h = hist[u];
            if (c > 0.0f) {
                if (p > 0.0f && std::fabs(c - p) < delta_m_) {
                    const float f = alpha_ * c + (1.0f - alpha_) * p;
                    o[u] = f;
                    last[u] = f;
                    hist[u] = uint8_t((h << 1) | 1u);
                } else {
                    // A new surface (or none before): start again from this value.
                    o[u] = c;
                    last[u] = c;
                    hist[u] = 1u;
                }
            } else {
                if (p > 0.0f && credible(h, persistence_)) o[u] = p;
                hist[u] = uint8_t(h << 1);
            }
        }
    }
    // Nothing outside the mask, whatever the history remembers.
    out.setTo(0.0f, mask == 0);
}

}  // namespace holo::tdf
