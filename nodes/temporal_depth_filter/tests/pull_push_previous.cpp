#include "nodes/temporal_depth_filter/tests/pull_push_previous.hpp"

#include <algorithm>
#include <limits>

#include <opencv2/core/utility.hpp>

#include "shared/core/check.hpp"

namespace holo::tdf_previous {

namespace {

double ms_since(int64_t t0) {
    return double(cv::getTickCount() - t0) * 1000.0 / cv::getTickFrequency();
}

// The output's masking (0 outside phi_i or where nothing was filled) applied to a layer-1 result.
void state_depth_from(const PairLayer& l1, const cv::Mat& mask, cv::Mat& out) {
    l1.depth.copyTo(out);
    for (int v = 0; v < out.rows; ++v) {
        const uint8_t* m = mask.ptr<uint8_t>(v);
        float* od = out.ptr<float>(v);
        for (int u = 0; u < out.cols; ++u)
            if (m[u] == 0 || od[u] <= 0.0f) od[u] = 0.0f;
    }
}
}  // namespace

PullPushFilter::PullPushFilter(const PullPushParams& params)
    : params_(params),
      pdf_alpha_(params.pdf_bins, kMaxColorDistance),
      pdf_depth_(params.pdf_bins, params.depth_diff_max_m) {
    HOLO_CHECK(params.levels >= 1, "levels %d must be >= 1", params.levels);
    HOLO_CHECK(params.warmup_frames >= 1, "warmup_frames %d must be >= 1", params.warmup_frames);
}

void PullPushFilter::reset() {
    pdf_alpha_.clear();
    pdf_depth_.clear();
    frame_index_ = 0;
    warmup_done_ = 0;
    prev_color_.release();
    prev_depth_.release();
    prev_mask_.release();
}

void PullPushFilter::build_layer1(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                                  const cv::Mat& flow, bool gather, bool correct) {
    PairLayer& l1 = pyramid_[0];
    const bool have_prev = !flow.empty() && !prev_depth_.empty();
    if (gather) {
        alpha_samples_.create(depth.size(), CV_32F);
        diff_samples_.create(depth.size(), CV_32F);
    }
    cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
        for (int v = rows.start; v < rows.end; ++v) {
            const float* dr = depth.ptr<float>(v);
            const uint8_t* mr = mask.ptr<uint8_t>(v);
            const uint8_t* cr = color.ptr<uint8_t>(v);
            float* od = l1.depth.ptr<float>(v);
            float* oc = l1.confidence.ptr<float>(v);
            float* as = gather ? alpha_samples_.ptr<float>(v) : nullptr;
            float* ds = gather ? diff_samples_.ptr<float>(v) : nullptr;
            for (int u = 0; u < depth.cols; ++u) {
                if (as != nullptr) as[u] = ds[u] = -1.0f;
                // Only the foreground of phi_i enters the pyramid, so a hole is filled from the
                // figure's own depth and never from the wall behind it (R5).
                if (mr[u] == 0) {
                    od[u] = 0.0f;
                    oc[u] = 1.0f;
                    continue;
                }
                const float d = dr[u];
                od[u] = d;
                oc[u] = 1.0f;
                int pu = 0, pv = 0;
                if (!have_prev || !find_precursor(u, v, flow, prev_mask_, &pu, &pv)) continue;
                const float alpha = color_distance(cr + 3 * u, prev_color_.ptr<uint8_t>(pv) + 3 * pu);
                const float d_pre = prev_depth_.at<float>(pv, pu);
                // R10: a depth jump larger than the surface can make between two frames means
                // the flow matched another surface (or the figure moved in depth): no precursor.
                if (params_.max_depth_jump_m > 0.0f && d > 0.0f &&
                    (d_pre <= 0.0f || std::fabs(d - d_pre) > params_.max_depth_jump_m)) {
                    continue;
                }
                if (as != nullptr) {
                    as[u] = alpha;
                    if (d > 0.0f && d_pre > 0.0f) ds[u] = std::fabs(d - d_pre);
                }
                if (!correct) continue;
                oc[u] = pdf_alpha_.cdf(alpha);
                if (d_pre <= 0.0f) continue;
                if (d > 0.0f) {
                    const float p = std::min(pdf_depth_.cdf(std::fabs(d - d_pre)), params_.max_precursor_weight);
                    od[u] = (1.0f - p) * d + p * d_pre;
                } else if (params_.hole_from_precursor) {
                    // A missing depth treated as an infinitely large |d|: P_|d| = 1 and the
                    // corrected depth is the precursor's (R4, optional).
                    od[u] = d_pre;
                }
            }
        }
    });
}

void PullPushFilter::process(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                             const cv::Mat& flow, cv::Mat& out_depth, cv::Mat& out_confidence) {
    HOLO_CHECK(color.type() == CV_8UC3 && depth.type() == CV_32F && mask.type() == CV_8U,
               "types color %d depth %d mask %d", color.type(), depth.type(), mask.type());
    HOLO_CHECK(color.size() == depth.size() && mask.size() == depth.size(),
               "plane sizes differ: color %dx%d depth %dx%d mask %dx%d", color.cols, color.rows,
               depth.cols, depth.rows, mask.cols, mask.rows);
    HOLO_CHECK(flow.empty() || (flow.type() == CV_32FC2 && flow.size() == depth.size()),
               "flow type %d size %dx%d", flow.type(), flow.cols, flow.rows);
    if (!prev_depth_.empty() && prev_depth_.size() != depth.size()) reset();

    int64_t t0 = cv::getTickCount();
    depth.copyTo(depth_work_);  // reused frame after frame
    cv::Mat& d = depth_work_;
    too_close_ = resolve_too_close(d, mask, params_.too_close_depth_m, &too_close_taken_);  // R14
    sanitized_ = sanitize_depth(d, params_.min_depth_m, params_.max_depth_m, too_close_taken_);

    // Levels beyond a 1x1 layer add nothing; cap them for tiny images.
    int levels = 1;
    for (int w = d.cols, h = d.rows; levels < params_.levels && (w > 1 || h > 1); ++levels) {
        w = (w + 1) / 2;
        h = (h + 1) / 2;
    }
    pyramid_.resize(size_t(levels));
    pyramid_[0].depth.create(d.size(), CV_32F);
    pyramid_[0].confidence.create(d.size(), CV_32F);

    // Frame 0 has no precursor. Frames 1..C gather the distributions (R3); after that they are
    // held and every frame is corrected with them.
    const bool have_prev = !flow.empty() && !prev_depth_.empty();
    const bool gather = have_prev && warmup_done_ < params_.warmup_frames;
    const bool correct = have_prev && !gather;
    build_layer1(color, d, mask, flow, gather, correct);
    times_.layer1_ms = ms_since(t0);

    t0 = cv::getTickCount();
    if (gather) {
        uint64_t before = pdf_alpha_.count() + pdf_depth_.count();
        for (int v = 0; v < d.rows; ++v) {
            const float* as = alpha_samples_.ptr<float>(v);
            const float* ds = diff_samples_.ptr<float>(v);
            for (int u = 0; u < d.cols; ++u) {
                if (as[u] >= 0.0f) pdf_alpha_.add(as[u]);
                if (ds[u] >= 0.0f) pdf_depth_.add(ds[u]);
            }
        }
        pdf_alpha_.finalize();
        pdf_depth_.finalize();
        // A frame with an empty mask teaches nothing and does not count towards C.
        if (pdf_alpha_.count() + pdf_depth_.count() > before) ++warmup_done_;
    }
    times_.pdf_ms = ms_since(t0);

    t0 = cv::getTickCount();
    // Only the mask's box and its ancestors matter: every pair outside them is empty, and the
    // output keeps only pixels of the mask (params_.whole_layers: every layer in full instead).
    boxes_.resize(size_t(levels));
    boxes_[0] = params_.whole_layers ? LayerBox::whole(d.cols, d.rows) : LayerBox::of_mask(mask);
    for (int l = 1; l < levels; ++l) {
        pull_layer(pyramid_[size_t(l - 1)], pyramid_[size_t(l)], params_.confidence_tolerance, boxes_[size_t(l - 1)],
                   !params_.whole_layers);
        boxes_[size_t(l)] = boxes_[size_t(l - 1)].parent();
    }
    times_.pull_ms = ms_since(t0);

    t0 = cv::getTickCount();
    const PushMode push_mode = (!correct && params_.warmup_fill_only) ? PushMode::kFill : params_.push_mode;
    // R13: a frame without correction publishes the fill-only push (the traditional pull-push:
    // measured depth kept, holes filled) while the state frame i+1 reads (d_pre, and through it
    // the warm-up's |d| samples) stays the configured push's. With every pair at confidence 1 the
    // blend push would publish one flat average of the figure for the whole warm-up.
    const bool fill_output = !correct && params_.warmup_output_fill && push_mode != PushMode::kFill;
    if (fill_output) {
        published_.resize(pyramid_.size());
        for (size_t l = 0; l < pyramid_.size(); ++l) {
            pyramid_[l].depth.copyTo(published_[l].depth);
            pyramid_[l].confidence.copyTo(published_[l].confidence);
        }
        for (int l = levels - 2; l >= 0; --l)
            push_layer(published_[size_t(l + 1)], published_[size_t(l)], PushMode::kFill, l == 0 ? mask : cv::Mat(),
                       0.0f, boxes_[size_t(l)], !params_.whole_layers);
    }
    for (int l = levels - 2; l >= 0; --l) {
        push_layer(pyramid_[size_t(l + 1)], pyramid_[size_t(l)], push_mode,
                   l == 0 ? mask : cv::Mat(), params_.push_keep_within_m, boxes_[size_t(l)],
                   !params_.whole_layers);
    }
    const PairLayer& shown = fill_output ? published_[0] : pyramid_[0];
    // The output planes are kept from frame to frame (no allocation, no fresh pages to fault in)
    // while the caller has let go of the last ones; a caller that still holds them gets new ones.
    reuse_or_detach(out_depth_buf_);
    reuse_or_detach(out_conf_buf_);
    shown.depth.copyTo(out_depth_buf_);
    shown.confidence.copyTo(out_conf_buf_);
    out_depth = out_depth_buf_;
    out_confidence = out_conf_buf_;
    for (int v = 0; v < d.rows; ++v) {
        const uint8_t* m = mask.ptr<uint8_t>(v);
        float* od = out_depth.ptr<float>(v);
        float* oc = out_confidence.ptr<float>(v);
        for (int u = 0; u < d.cols; ++u) {
            if (m[u] == 0 || od[u] <= 0.0f) {
                od[u] = 0.0f;
                oc[u] = 1.0f;
            }
        }
    }
    // R14: line 17 and the blend push may carry a too-close pixel back out to d_pre or the
    // coarse average; the sensor bounds it at the prior (in the output and in the state).
    if (too_close_ > 0) bound_too_close(out_depth, too_close_taken_, params_.too_close_depth_m);
    times_.push_ms = ms_since(t0);

    color.copyTo(prev_color_);
    mask.copyTo(prev_mask_);
    if (params_.recursive && fill_output) {
        state_depth_from(pyramid_[0], mask, prev_depth_);
        if (too_close_ > 0) bound_too_close(prev_depth_, too_close_taken_, params_.too_close_depth_m);
    } else if (params_.recursive) {
        out_depth.copyTo(prev_depth_);
    } else {
        d.copyTo(prev_depth_);
    }
    ++frame_index_;
}

}  // namespace holo::tdf_previous
