#pragma once
// The pull-push filter without the copy savings of pull_push_filter.cpp, in namespace
// holo::tdf_previous: it returns its output in planes of its own (the node copied them into the
// slot), copies the depth and then resolves the too-close codes and sanitises it in two more
// passes, and keeps frame i-1's colour and depth whole. The same maths: the layers, pull, push,
// distributions and depth checks are pull_push_filter.hpp's; only the frame's orchestration
// (PullPushFilter) is its own. Kept as bench_pull_push's baseline and as the filter
// pull_push_filter_test compares the current one with, frame by frame.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/temporal_depth_filter/pull_push_filter.hpp"

namespace holo::tdf_previous {

using tdf::bound_too_close;
using tdf::color_distance;
using tdf::DiscretePdf;
using tdf::find_precursor;
using tdf::kMaxColorDistance;
using tdf::LayerBox;
using tdf::PairLayer;
using tdf::pull_layer;
using tdf::PullPushParams;
using tdf::push_layer;
using tdf::PushMode;
using tdf::resolve_too_close;
using tdf::reuse_or_detach;
using tdf::sanitize_depth;

/// The filter's state across frames. Thread-safety: one instance per camera stream, one thread
/// at a time; process() itself runs its per-pixel loops through cv::parallel_for_.
class PullPushFilter {
public:
    explicit PullPushFilter(const PullPushParams& params = {});

    /// Forgets frame i-1 and the distributions (the next frame is frame 0 again).
    void reset();

    /// Filters one frame. color CV_8UC3, depth CV_32F (metres, 0 invalid, < 0 too close (R14);
    /// NaN tolerated), mask
    /// CV_8U (non-zero foreground), flow CV_32FC2 predecessor offsets or empty for the first frame.
    /// Writes out_depth (CV_32F, 0 outside the mask) and out_confidence (CV_32F).
    void process(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                 const cv::Mat& flow, cv::Mat& out_depth, cv::Mat& out_confidence);

    /// NaN / infinite / out-of-range depth values the last process() call treated as invalid.
    int last_sanitized() const { return sanitized_; }
    /// Too-close pixels inside the mask the last process() call measured at too_close_depth_m.
    int last_too_close() const { return too_close_; }
    /// Frames processed since reset().
    int64_t frame_index() const { return frame_index_; }
    /// Frames that contributed samples to the distributions (at most C).
    int warmup_frames_done() const { return warmup_done_; }
    bool distributions_held() const { return warmup_done_ >= params_.warmup_frames; }
    const DiscretePdf& pdf_alpha() const { return pdf_alpha_; }
    const DiscretePdf& pdf_depth_diff() const { return pdf_depth_; }
    const PullPushParams& params() const { return params_; }

    /// Per-step wall times of the last process() call, milliseconds.
    struct StepTimes {
        double layer1_ms = 0, pdf_ms = 0, pull_ms = 0, push_ms = 0;
    };
    const StepTimes& last_times() const { return times_; }

private:
    void build_layer1(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                      const cv::Mat& flow, bool gather, bool correct);

    PullPushParams params_;
    DiscretePdf pdf_alpha_;
    DiscretePdf pdf_depth_;
    int64_t frame_index_ = 0;
    int warmup_done_ = 0;
    int sanitized_ = 0;
    int too_close_ = 0;
    cv::Mat prev_color_, prev_depth_, prev_mask_;
    cv::Mat depth_work_;  // this frame's sanitised depth
    cv::Mat out_depth_buf_, out_conf_buf_;  // the last output planes, reused (reuse_or_detach)
    cv::Mat too_close_taken_;  // R14: pixels of this frame measured at the prior
    std::vector<PairLayer> pyramid_;
    std::vector<LayerBox> boxes_;  // per layer: the pairs pulled and pushed this frame
    std::vector<PairLayer> published_;  // R13: the fill-only push of an uncorrected frame
    cv::Mat alpha_samples_, diff_samples_;  // per pixel, -1 = no sample (warm-up only)
    StepTimes times_;
};

}  // namespace holo::tdf_previous
