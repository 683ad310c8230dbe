#include "nodes/background_subtractor/mask_kernel.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/core/check.hpp"

namespace holo::bgs {

namespace {

double ms_since(int64_t t0) {
    return double(cv::getTickCount() - t0) * 1000.0 / cv::getTickFrequency();
}

bool valid_depth(float d, float lo, float hi) { return d >= lo && d <= hi; }  // false for NaN

cv::Mat ellipse(int px, float scale) {
    if (px <= 0) return cv::Mat();
    // Odd, so the kernel is centred: an even one shifts the mask by a pixel per operation.
    const int k = std::max(1, int(std::lround(float(px) * scale))) | 1;
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
}

}  // namespace

ForegroundMasker::ForegroundMasker(const MaskParams& params)
    : params_(params),
      open_kernel_(ellipse(params.open_px, params.process_scale)),
      close_kernel_(ellipse(params.close_px, params.process_scale)),
      min_blob_work_px_(int(std::lround(double(params.min_blob_px) * params.process_scale *
                                        params.process_scale))) {
    HOLO_CHECK(params.process_scale > 0.0f && params.process_scale <= 1.0f,
               "process_scale %g outside (0, 1]", double(params.process_scale));
    reset();
}

void ForegroundMasker::to_work(const cv::Mat& color, const cv::Mat& depth) {
    work_size_ = cv::Size(std::max(1, int(std::lround(color.cols * params_.process_scale))),
                          std::max(1, int(std::lround(color.rows * params_.process_scale))));
    if (work_size_ == color.size()) {
        work_color_ = color;
        work_depth_ = depth;
        return;
    }
    cv::resize(color, work_color_, work_size_, 0, 0, cv::INTER_AREA);
    // Nearest, not area: averaging would mix invalid zeros and the two sides of an edge.
    cv::resize(depth, work_depth_, work_size_, 0, 0, cv::INTER_NEAREST);
}

void ForegroundMasker::reset() {
    mog2_ = cv::createBackgroundSubtractorMOG2(params_.history, params_.var_threshold,
                                               params_.detect_shadows);
    background_frames_ = 0;
    size_ = {};
    bg_sum_.release();
    bg_count_.release();
    bg_depth_.release();
    bg_image_stale_ = true;
    prev_mask_valid_ = false;
}

void ForegroundMasker::train(const cv::Mat& color, const cv::Mat& depth) {
    HOLO_CHECK(color.type() == CV_8UC3 && depth.type() == CV_32F && color.size() == depth.size(),
               "train: color type %d depth type %d", color.type(), depth.type());
    if (size_ != color.size()) {
        reset();
        size_ = color.size();
    }
    to_work(color, depth);
    if (bg_sum_.empty()) {
        bg_sum_ = cv::Mat::zeros(work_size_, CV_32F);
        bg_count_ = cv::Mat::zeros(work_size_, CV_32F);
        bg_depth_ = cv::Mat::zeros(work_size_, CV_32F);
    }
    // Every background frame counts fully: the automatic rate (1/n while n < history) makes MOG2
    // the average of the frames it has seen, which is what a set of gamma_s frames is for.
    cv::Mat ignored;
    mog2_->apply(work_color_, ignored, -1.0);
    for (int v = 0; v < work_size_.height; ++v) {
        const float* d = work_depth_.ptr<float>(v);
        float* s = bg_sum_.ptr<float>(v);
        float* c = bg_count_.ptr<float>(v);
        float* b = bg_depth_.ptr<float>(v);
        for (int u = 0; u < work_size_.width; ++u) {
            if (valid_depth(d[u], params_.min_depth_m, params_.max_depth_m)) {
                s[u] += d[u];
                c[u] += 1.0f;
                b[u] = s[u] / c[u];
            }
        }
    }
    ++background_frames_;
    bg_image_stale_ = true;
    prev_mask_valid_ = false;
}

// An exposure or gain change scales the light, not the sRGB-encoded bytes (the encoding's offset
// and linear toe make the byte ratio of a 1.8x step range from 1.3 in the highlights to 1.4 near
// black), so the gain is measured and divided out in linear light: each byte is decoded with the
// sRGB curve. Luminance is the sum of the three linear channels. Near-black pixels carry no ratio
// (noise and quantisation dominate) and a pixel with a channel near 255 may be clipped, so both
// are left out in either image.
namespace {
constexpr int kDarkSum = 3 * 16;
constexpr uint8_t kNearSaturated = 250;
constexpr size_t kMinSamples = 64;
constexpr double kClipLinear = 0.9;  // linear light at which a background channel would clip

double srgb_decode(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double srgb_encode(double l) {
    return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}
const std::array<float, 256>& linear_lut() {
    static const std::array<float, 256> lut = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[size_t(i)] = float(srgb_decode(i / 255.0));
        return t;
    }();
    return lut;
}
}  // namespace

double ForegroundMasker::estimate_gain(const cv::Mat& color) {
    if (bg_image_stale_) {
        mog2_->getBackgroundImage(bg_image_);
        bg_image_stale_ = false;
    }
    if (bg_image_.size() != color.size() || bg_image_.type() != CV_8UC3) return 1.0;
    const int step = std::max(1, params_.gain_step_px);
    // Last frame's background pixels first (a figure does not take part); if too few of them
    // qualify (the last mask was mostly foreground), every pixel of the grid.
    const bool have_mask = prev_mask_valid_ && work_mask_.size() == color.size() &&
                           work_mask_.type() == CV_8U;
    for (int pass = have_mask ? 0 : 1; pass < 2; ++pass) {
        ratios_.clear();
        for (int v = step / 2; v < color.rows; v += step) {
            const cv::Vec3b* c = color.ptr<cv::Vec3b>(v);
            const cv::Vec3b* b = bg_image_.ptr<cv::Vec3b>(v);
            const uint8_t* m = pass == 0 ? work_mask_.ptr<uint8_t>(v) : nullptr;
            for (int u = step / 2; u < color.cols; u += step) {
                if (m != nullptr && m[u] != 0) continue;
                const cv::Vec3b& x = c[u];
                const cv::Vec3b& y = b[u];
                if (std::max({x[0], x[1], x[2], y[0], y[1], y[2]}) >= kNearSaturated) continue;
                if (x[0] + x[1] + x[2] < kDarkSum || y[0] + y[1] + y[2] < kDarkSum) continue;
                const auto& lin = linear_lut();
                const float lx = lin[x[0]] + lin[x[1]] + lin[x[2]];
                const float ly = lin[y[0]] + lin[y[1]] + lin[y[2]];
                ratios_.push_back(lx / ly);
            }
        }
        if (ratios_.size() >= kMinSamples) break;
    }
    if (ratios_.size() < kMinSamples) return 1.0;
    const auto mid = ratios_.begin() + std::ptrdiff_t(ratios_.size() / 2);
    std::nth_element(ratios_.begin(), mid, ratios_.end());
    return double(*mid);
}

void ForegroundMasker::compensate_gain() {
    // Never write into the caller's frame: without a resize work_color_ is a view of it.
    work_color_ = work_color_.clone();
    // Per byte value: decode, divide by g in linear light, encode.
    std::array<uint8_t, 256> lut{};
    for (int i = 0; i < 256; ++i) {
        lut[size_t(i)] = cv::saturate_cast<uint8_t>(
            255.0 * srgb_encode(std::min(1.0, double(linear_lut()[size_t(i)]) / last_gain_)));
    }
    cv::parallel_for_(cv::Range(0, work_color_.rows), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            cv::Vec3b* c = work_color_.ptr<cv::Vec3b>(v);
            const cv::Vec3b* b = bg_image_.ptr<cv::Vec3b>(v);
            for (int u = 0; u < work_color_.cols; ++u) {
                cv::Vec3b& x = c[u];
                if (x[0] == 255 || x[1] == 255 || x[2] == 255) {
                    if (!params_.clipped_from_background) continue;  // clipped: stays
                    // A channel clipped at 255 only says "at least this bright". Where the
                    // background at this gain would clip too (linear x g >= kClipLinear) it is no
                    // evidence of anything: take the background's value. Brighter than that
                    // background could be: it stays 255 (foreground evidence).
                    const cv::Vec3b& y = b[u];
                    for (int k = 0; k < 3; ++k) {
                        if (x[k] != 255) {
                            x[k] = lut[x[k]];
                        } else if (double(linear_lut()[y[k]]) * last_gain_ >= kClipLinear) {
                            x[k] = y[k];
                        }
                    }
                    continue;
                }
                for (int k = 0; k < 3; ++k) x[k] = lut[x[k]];
            }
        }
    });
}

void ForegroundMasker::depth_cue(const cv::Mat& depth, cv::Mat& mask) const {
    cv::parallel_for_(cv::Range(0, mask.rows), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            const float* d = depth.ptr<float>(v);
            const float* b = bg_depth_.ptr<float>(v);
            uint8_t* m = mask.ptr<uint8_t>(v);
            for (int u = 0; u < mask.cols; ++u) {
                // MOG2's shadow label (127) is background; only 255 is colour foreground.
                m[u] = m[u] == 255 ? 255 : 0;
                // Invalid depth, either now or in the background, decides nothing.
                if (!valid_depth(d[u], params_.min_depth_m, params_.max_depth_m) || b[u] <= 0.0f) {
                    continue;
                }
                const float margin = params_.depth_margin_m + params_.depth_margin_per_m2 * b[u] * b[u];
                if (d[u] < b[u] - margin) {
                    m[u] = 255;  // clearly nearer than the wall: something stands there
                } else if (d[u] <= b[u] + margin) {
                    m[u] = 0;    // at the wall's depth: a shadow, a light change, a reflection
                }
                // Farther than the background (it was occluded while training): colour decides.
            }
        }
    });
}

void ForegroundMasker::learn(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask) {
    cv::Mat ignored;
    if (!params_.learn_background_only) {
        mog2_->apply(color, ignored, params_.learning_rate);
        bg_image_stale_ = true;
        return;
    }
    // MOG2 has no per-pixel learning mask: show it the live frame where phi_i is background and
    // its own background image where phi_i is foreground, so the figure never leaks into it.
    cv::Mat composite;
    mog2_->getBackgroundImage(composite);
    if (composite.size() != color.size() || composite.type() != color.type()) return;
    color.copyTo(composite, mask == 0);
    mog2_->apply(composite, ignored, params_.learning_rate);
    bg_image_stale_ = true;
    if (bg_depth_.empty()) return;
    const float rate = float(params_.learning_rate);
    for (int v = 0; v < depth.rows; ++v) {
        const float* d = depth.ptr<float>(v);
        const uint8_t* m = mask.ptr<uint8_t>(v);
        float* b = bg_depth_.ptr<float>(v);
        for (int u = 0; u < depth.cols; ++u) {
            if (m[u] != 0 || !valid_depth(d[u], params_.min_depth_m, params_.max_depth_m)) continue;
            b[u] = b[u] > 0.0f ? (1.0f - rate) * b[u] + rate * d[u] : d[u];
        }
    }
}

int ForegroundMasker::segment(const cv::Mat& color, const cv::Mat& depth, cv::Mat& mask) {
    HOLO_CHECK(color.type() == CV_8UC3 && depth.type() == CV_32F && color.size() == depth.size(),
               "segment: color type %d depth type %d", color.type(), depth.type());
    if (size_ != color.size()) {
        // Nothing trained at this size: start an untrained model that learns as it goes.
        reset();
        size_ = color.size();
    }
    int64_t t0 = cv::getTickCount();
    to_work(color, depth);
    times_.resize_ms = ms_since(t0);
    t0 = cv::getTickCount();
    // A global exposure change (auto-exposure, a gain step) would make the frozen model call
    // most of the image foreground: divide the frame by its gain to the background image.
    last_gain_ = 1.0;
    gain_applied_ = false;
    if (params_.compensate_gain && trained()) {
        last_gain_ = estimate_gain(work_color_);
        if (std::abs(last_gain_ - 1.0) > params_.gain_threshold) {
            gain_applied_ = true;
            compensate_gain();
        }
    }
    times_.gain_ms = ms_since(t0);
    t0 = cv::getTickCount();
    cv::Mat& m = work_mask_;
    mog2_->apply(work_color_, m, trained() ? 0.0 : -1.0);
    times_.mog2_ms = ms_since(t0);

    t0 = cv::getTickCount();
    if (params_.use_depth && !bg_depth_.empty()) {
        depth_cue(work_depth_, m);
    } else {
        cv::threshold(m, m, 254, 255, cv::THRESH_BINARY);
    }
    times_.depth_ms = ms_since(t0);

    t0 = cv::getTickCount();
    if (!open_kernel_.empty()) cv::morphologyEx(m, m, cv::MORPH_OPEN, open_kernel_);
    if (!close_kernel_.empty()) cv::morphologyEx(m, m, cv::MORPH_CLOSE, close_kernel_);
    times_.morph_ms = ms_since(t0);

    t0 = cv::getTickCount();
    if (min_blob_work_px_ > 1) {
        const int n = cv::connectedComponentsWithStats(m, labels_, stats_, centroids_, 8, CV_32S);
        std::vector<uint8_t> keep(size_t(n), 0);
        bool any_small = false;
        for (int i = 1; i < n; ++i) {
            const bool big = stats_.at<int>(i, cv::CC_STAT_AREA) >= min_blob_work_px_;
            keep[size_t(i)] = big ? 255 : 0;
            any_small |= !big;
        }
        if (any_small) {
            for (int v = 0; v < m.rows; ++v) {
                const int* l = labels_.ptr<int>(v);
                uint8_t* r = m.ptr<uint8_t>(v);
                for (int u = 0; u < m.cols; ++u) r[u] = keep[size_t(l[u])];
            }
        }
    }
    if (work_size_ != color.size()) {
        // Linear then threshold: a smooth silhouette instead of a staircase of work pixels.
        cv::resize(m, mask, color.size(), 0, 0, cv::INTER_LINEAR);
        cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
    } else {
        m.copyTo(mask);
    }
    const int count = cv::countNonZero(mask);
    times_.blobs_ms = ms_since(t0);

    t0 = cv::getTickCount();
    if (trained() && params_.learning_rate > 0.0) learn(work_color_, work_depth_, work_mask_);
    times_.learn_ms = ms_since(t0);
    prev_mask_valid_ = true;
    return count;
}

BackgroundSubtractor::BackgroundSubtractor(const MaskParams& params, uint64_t max_seq_gap)
    : masker_(params), guard_(max_seq_gap) {}

BackgroundSubtractor::Output BackgroundSubtractor::process(const cv::Mat& color,
                                                           const cv::Mat& depth, uint64_t seq,
                                                           uint32_t flags, cv::Mat& mask) {
    constexpr uint32_t kFlagBackground = 1u << 0;  // msgs::kFlagBackground
    constexpr uint32_t kFlagRestart = 1u << 1;     // msgs::kFlagRestart
    Output out;
    out.reinit = guard_.check(color.cols, color.rows, seq, (flags & kFlagRestart) != 0);
    if (out.reinit == Reinit::kSize) {
        masker_.reset();
        retrain_ = false;
    } else if (out.reinit == Reinit::kRestart || out.reinit == Reinit::kSeqJump) {
        // The static background is the same room: keep the model until new gamma_s frames come,
        // and then learn them from scratch (a bag that loops replays its background frames).
        retrain_ = true;
    }
    if ((flags & kFlagBackground) != 0) {
        if (retrain_) {
            masker_.reset();
            retrain_ = false;
        }
        masker_.train(color, depth);
        mask = cv::Mat::zeros(color.size(), CV_8U);
        out.background_frame = true;
        return out;
    }
    retrain_ = false;  // live frames now: whatever model there is stays
    out.foreground_pixels = masker_.segment(color, depth, mask);
    return out;
}

}  // namespace holo::bgs
