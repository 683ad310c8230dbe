#include "nodes/temporal_depth_filter/depth_filter.hpp"

#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/core/check.hpp"

namespace holo::tdf {

namespace {

double ms_since(int64_t t0) {
    return double(cv::getTickCount() - t0) * 1000.0 / cv::getTickFrequency();
}

}  // namespace

std::string_view method_name(Method m) {
    switch (m) {
        case Method::kPullPush: return "pull_push";
        case Method::kNone: return "none";
        case Method::kMedian: return "median";
        case Method::kTaa: return "taa";
        case Method::kRealsenseTemporal: return "realsense_temporal";
    }
    return "?";
}

std::optional<Method> parse_method(std::string_view name) {
    for (Method m : {Method::kPullPush, Method::kNone, Method::kMedian, Method::kTaa,
                     Method::kRealsenseTemporal}) {
        if (name == method_name(m)) return m;
    }
    return std::nullopt;
}

FlowEstimator::FlowEstimator(int preset, float scale)
    : dis_(cv::DISOpticalFlow::create(preset)), scale_(scale) {
    HOLO_CHECK(scale > 0.0f && scale <= 1.0f, "flow scale %g outside (0, 1]", double(scale));
}

bool FlowEstimator::compute(const cv::Mat& color, cv::Mat& flow) {
    if (scale_ < 1.0f) {
        cv::cvtColor(color, full_gray_, cv::COLOR_RGB2GRAY);
        cv::resize(full_gray_, gray_, cv::Size(), scale_, scale_, cv::INTER_AREA);
    } else {
        cv::cvtColor(color, gray_, cv::COLOR_RGB2GRAY);
    }
    const bool ok = !prev_gray_.empty() && prev_gray_.size() == gray_.size();
    if (ok) {
        // DIS(I0, I1) gives I0(x) ~ I1(x + flow(x)); with I0 the current frame and I1 the previous
        // one that is exactly the predecessor offset the filter needs.
        if (scale_ < 1.0f) {
            dis_->calc(gray_, prev_gray_, small_flow_);
            const double inv = 1.0 / double(scale_);
            int e = 0;
            if (std::frexp(inv, &e) == 0.5) {
                // A power of two scales every product and sum of the interpolation exactly, so
                // the small flow is scaled (a quarter of the pixels or fewer): the same values.
                // Into a buffer of its own: DIS starts the next frame from small_flow_ as it left it.
                small_flow_.convertTo(scaled_flow_, CV_32FC2, inv);
                cv::resize(scaled_flow_, flow, color.size(), 0, 0, cv::INTER_LINEAR);
            } else {
                cv::resize(small_flow_, flow, color.size(), 0, 0, cv::INTER_LINEAR);
                flow *= inv;
            }
        } else {
            dis_->calc(gray_, prev_gray_, flow);
        }
    } else {
        flow.release();
    }
    std::swap(prev_gray_, gray_);
    return ok;
}

DepthFilter::DepthFilter(const DepthFilterParams& params)
    : params_(params),
      guard_(params.max_seq_gap),
      flow_(params.flow_preset),
      pull_push_(params.pull_push),
      median_(params.median_kernel, params.median_frames),
      taa_(params.taa_blend),
      realsense_(params.rs_alpha, params.rs_delta_m, params.rs_persistence) {}

void DepthFilter::reset() {
    flow_.reset();
    pull_push_.reset();
    median_.reset();
    taa_.reset();
    realsense_.reset();
}

DepthFilter::Output DepthFilter::process(const cv::Mat& color, const cv::Mat& depth,
                                         const cv::Mat& mask, uint64_t seq, uint32_t flags,
                                         const cv::Mat& depth_out, const cv::Mat& confidence_out) {
    const bool into = !depth_out.empty();
    HOLO_CHECK(!into || (depth_out.type() == CV_32F && depth_out.size() == depth.size() &&
                         confidence_out.type() == CV_32F && confidence_out.size() == depth.size()),
               "output planes: depth type %d %dx%d, confidence type %d %dx%d for a %dx%d frame",
               depth_out.type(), depth_out.cols, depth_out.rows, confidence_out.type(), confidence_out.cols,
               confidence_out.rows, depth.cols, depth.rows);
    constexpr uint32_t kFlagRestart = 1u << 1;  // msgs::kFlagRestart; the kernel takes no msgs dependency
    Output out;
    out.reinit = guard_.check(depth.cols, depth.rows, seq, (flags & kFlagRestart) != 0);
    if (out.reinit != Reinit::kNone) reset();

    const bool uses_flow = params_.method == Method::kPullPush || params_.method == Method::kTaa;
    int64_t t0 = cv::getTickCount();
    if (uses_flow) {
        reuse_or_detach(flow_buf_);  // kept from frame to frame while the caller lets go of it
        flow_.compute(color, flow_buf_);
        out.flow = flow_buf_;
    }
    out.flow_ms = ms_since(t0);

    t0 = cv::getTickCount();
    cv::Mat d;
    if (params_.method == Method::kPullPush) {
        // The filter sanitises its own copy of the depth; no second copy here.
        if (into) {
            pull_push_.process_into(color, depth, mask, out.flow, depth_out, confidence_out);
            out.depth = depth_out;
            out.confidence = confidence_out;
        } else {
            pull_push_.process(color, depth, mask, out.flow, out.depth, out.confidence);
        }
        out.sanitized = pull_push_.last_sanitized();
        out.too_close = pull_push_.last_too_close();
    } else {
        d = depth.clone();
        out.too_close = resolve_too_close(d, mask, params_.pull_push.too_close_depth_m, &too_close_);  // R14, every method
        out.sanitized = sanitize_depth(d, params_.pull_push.min_depth_m, params_.pull_push.max_depth_m, too_close_);
    }
    switch (params_.method) {
        case Method::kPullPush:
            break;
        case Method::kNone:
            out.depth = cv::Mat::zeros(d.size(), CV_32F);
            d.copyTo(out.depth, mask);
            break;
        case Method::kMedian: median_.process(d, mask, out.depth); break;
        case Method::kTaa: taa_.process(d, mask, out.flow, out.depth); break;
        case Method::kRealsenseTemporal: realsense_.process(d, mask, out.depth); break;
    }
    // R14: a baseline's window or history must not carry a too-close pixel farther than the prior
    // (the pull-push bounds its own output and state).
    if (params_.method != Method::kPullPush && out.too_close > 0)
        bound_too_close(out.depth, too_close_, params_.pull_push.too_close_depth_m);
    if (into && params_.method != Method::kPullPush) {
        out.depth.copyTo(depth_out);
        out.depth = depth_out;
    }
    out.filter_ms = ms_since(t0);
    return out;
}

}  // namespace holo::tdf
