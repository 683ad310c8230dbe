#include "nodes/temporal_depth_filter/temporal_depth_filter_node.hpp"

#include <string>

#include "msgs/plane_mat.hpp"
#include "shared/synth/truth_params.hpp"

namespace holo {

namespace {

bool plane_ok(const msgs::Plane& p, msgs::Encoding e, uint32_t w, uint32_t h, size_t size) {
    return p.offset != 0 && p.encoding == e && p.width == w && p.height == h && msgs::plane_fits(p, size);
}

}  // namespace

Result<TemporalDepthFilterNode::Config> TemporalDepthFilterNode::Config::parse(Params& p) {
    Config c;
    tdf::DepthFilterParams& f = c.filter;
    const std::string method = p.get_choice("method", "pull_push",
                                            {"pull_push", "none", "median", "taa", "realsense_temporal"});
    f.method = tdf::parse_method(method).value_or(tdf::Method::kPullPush);
    const std::string preset = p.get_choice("flow_preset", "ultrafast", {"ultrafast", "fast", "medium"});
    f.flow_preset = preset == "medium" ? cv::DISOpticalFlow::PRESET_MEDIUM
                    : preset == "fast" ? cv::DISOpticalFlow::PRESET_FAST
                                       : cv::DISOpticalFlow::PRESET_ULTRAFAST;
    f.flow_scale = p.get("flow_scale", f.flow_scale, Range<float>{0.05f, 1.0f});
    tdf::PullPushParams& pp = f.pull_push;
    pp.levels = p.get("levels", pp.levels, Range<int>{1, 16});
    pp.warmup_frames = p.get("warmup_frames", pp.warmup_frames, Range<int>{1, 100000});
    pp.pdf_bins = p.get("pdf_bins", pp.pdf_bins, Range<int>{2, 65536});
    pp.depth_diff_max_m = p.get("depth_diff_max_m", pp.depth_diff_max_m, Range<float>{0.001f, 20.0f});
    pp.confidence_tolerance = p.get("confidence_tolerance", pp.confidence_tolerance, Range<float>{0.0f, 1.0f});
    pp.recursive = p.get("recursive", pp.recursive);
    pp.hole_from_precursor = p.get("hole_from_precursor", pp.hole_from_precursor);
    pp.max_precursor_weight = p.get("max_precursor_weight", pp.max_precursor_weight, Range<float>{0.0f, 1.0f});
    pp.max_depth_jump_m = p.get("max_depth_jump_m", pp.max_depth_jump_m, Range<float>{0.0f, 20.0f});
    pp.warmup_fill_only = p.get("warmup_fill_only", pp.warmup_fill_only);
    pp.warmup_output_fill = p.get("warmup_output_fill", pp.warmup_output_fill);
    pp.push_keep_within_m = p.get("push_keep_within_m", pp.push_keep_within_m, Range<float>{0.0f, 20.0f});
    const std::string push = p.get_choice("push_mode", "blend", {"fill", "blend"});
    pp.push_mode = push == "blend" ? tdf::PushMode::kBlend : tdf::PushMode::kFill;
    pp.min_depth_m = p.get("min_depth_m", pp.min_depth_m, Range<float>{0.0f, 100.0f});
    pp.max_depth_m = p.get("max_depth_m", pp.max_depth_m, Range<float>{0.0f, 100.0f});
    // Default: min_depth_m, the nearest depth the camera measures (the ZED2's 0.2 m).
    pp.too_close_depth_m = p.get("too_close_depth_m", pp.min_depth_m, Range<float>{0.0f, 100.0f});
    if (pp.min_depth_m >= pp.max_depth_m) {
        p.add_error("max_depth_m", fmt::format("must be greater than min_depth_m ({}), found {}",
                                               pp.min_depth_m, pp.max_depth_m));
    } else if (pp.too_close_depth_m != 0.0f &&
               (pp.too_close_depth_m < pp.min_depth_m || pp.too_close_depth_m > pp.max_depth_m)) {
        // Below min_depth_m the prior would be invalid again (here and in the merger).
        p.add_error("too_close_depth_m", fmt::format("must be 0 (off) or within min_depth_m..max_depth_m "
                                                     "({}..{}), found {}",
                                                     pp.min_depth_m, pp.max_depth_m, pp.too_close_depth_m));
    }
    f.median_kernel = p.get("median_kernel", f.median_kernel, Range<int>{1, 31});
    if (f.median_kernel % 2 == 0) {
        p.add_error("median_kernel", fmt::format("must be odd, found {}", f.median_kernel));
        f.median_kernel = 5;
    }
    f.median_frames = p.get("median_frames", f.median_frames, Range<int>{1, 15});
    f.taa_blend = p.get("taa_blend", f.taa_blend, Range<float>{0.0f, 1.0f});
    f.rs_alpha = p.get("rs_alpha", f.rs_alpha, Range<float>{0.0f, 1.0f});
    f.rs_delta_m = p.get("rs_delta_m", f.rs_delta_m, Range<float>{0.0f, 10.0f});
    f.rs_persistence = p.get("rs_persistence", f.rs_persistence, Range<int>{0, 8});
    f.max_seq_gap = p.get("max_seq_gap", f.max_seq_gap, Range<uint64_t>{1, 1000000});
    // The error budget's swap (shared/synth/truth_frames.hpp; holo eval): off unless `truth` names depth.
    c.truth_depth = synth::parse_truth_params(p, "depth", c.truth);
    return p.result(c);
}

TemporalDepthFilterNode::TemporalDepthFilterNode(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx),
      cfg_(cfg),
      in_(ctx.subscriber<msgs::MaskFrame>("mask")),
      out_(ctx.publisher<msgs::ForegroundFrame>("foreground")),
      kernel_(cfg.filter) {
    log::info("method {}", tdf::method_name(cfg.filter.method));
    if (cfg.truth_depth) {
        auto t = synth::TruthFrames::create(cfg.truth);
        if (!t) {
            ctx.fail_start(fmt::format("truth: {}", t.error().message));
            return;
        }
        truth_ = std::move(t).value();
        log::info("truth: publishing the true depth of {}", cfg.truth.exhibit);
    }
}

void TemporalDepthFilterNode::apply_truth(const msgs::MaskFrame& f, const cv::Mat& mask, cv::Mat& depth) {
    if (!truth_) return;
    auto t = ctx_.step("truth");
    cv::Mat true_mask, true_depth;
    truth_->render(f.header.seq, (f.flags & msgs::kFlagBackground) != 0, f.info, true_mask, true_depth);
    // In place (the filter's output may be the ring slot itself), 0 outside the mask as the filter's.
    depth.setTo(0.0f);
    true_depth.copyTo(depth, mask);
}

void TemporalDepthFilterNode::spin_once() {
    auto s = in_.wait(std::chrono::milliseconds(100));
    if (!s) return;
    const msgs::MaskFrame& f = s->msg();
    const uint64_t seq = f.header.seq;
    const uint32_t w = f.color.width, h = f.color.height;
    if (w == 0 || h == 0 || !plane_ok(f.color, msgs::Encoding::kRgb8, w, h, s->size()) ||
        !plane_ok(f.depth, msgs::Encoding::kDepth32F, w, h, s->size()) ||
        !plane_ok(f.mask, msgs::Encoding::kMono8, w, h, s->size())) {
        return ctx_.drop_frame(drop_throttle_, seq, "planes missing, of the wrong encoding or size, or outside the message");
    }
    const size_t bytes = msgs::foreground_frame_size(w, h);
    if (bytes > out_.slot_size()) return ctx_.drop_frame(drop_throttle_, seq, "output slots are too small for this frame size");

    const cv::Mat color = msgs::plane_mat(s->data(), f.color, CV_8UC3);
    const cv::Mat depth = msgs::plane_mat(s->data(), f.depth, CV_32F);
    const cv::Mat mask = msgs::plane_mat(s->data(), f.mask, CV_8U);
    // The filter writes its depth and confidence straight into the output slot; without a free
    // slot the frame is still filtered (frame i+1 needs it) and the ring counts the drop.
    msgs::ForegroundFrame* m = out_.loan();
    cv::Mat depth_out, confidence_out;
    if (m != nullptr) {
        msgs::foreground_frame_size(w, h, m);
        depth_out = msgs::plane_mat(m, m->depth, CV_32F);
        confidence_out = msgs::plane_mat(m, m->confidence, CV_32F);
    }
    tdf::DepthFilter::Output r = kernel_.process(color, depth, mask, seq, f.flags, depth_out, confidence_out);
    apply_truth(f, mask, r.depth);
    ctx_.record_step("flow", r.flow_ms);
    ctx_.record_step(std::string(tdf::method_name(cfg_.filter.method)), r.filter_ms);
    if (r.reinit == tdf::Reinit::kFirst) {
        log::info("first frame seq {} {}x{}", seq, w, h);
    } else if (r.reinit != tdf::Reinit::kNone) {
        log::info("re-initialised at seq {}: {} ({}x{})", seq, tdf::reinit_name(r.reinit), w, h);
        announced_held_ = false;
    }
    if (r.sanitized > 0) {
        log::warn_throttled(sanitize_throttle_, "seq {}: {} NaN or out-of-range depth values treated as invalid",
                            seq, r.sanitized);
    }
    if (cfg_.filter.method == tdf::Method::kPullPush && !announced_held_ &&
        kernel_.pull_push().distributions_held()) {
        log::info("PDF_alpha and PDF_|d| held after {} frames ({} and {} samples)",
                  kernel_.pull_push().warmup_frames_done(), kernel_.pull_push().pdf_alpha().count(),
                  kernel_.pull_push().pdf_depth_diff().count());
        announced_held_ = true;
    }

    auto t = ctx_.step("publish");
    if (m == nullptr) return;
    m->header = f.header;
    m->info = f.info;
    m->camera_index = f.camera_index;
    m->flags = f.flags;
    if (r.reinit != tdf::Reinit::kNone) m->flags |= msgs::kFlagRestart;
    m->method = uint32_t(cfg_.filter.method);
    msgs::copy_to_plane(color, m, m->color);
    msgs::copy_to_plane(mask, m, m->mask);
    if (r.confidence.empty()) m->confidence = msgs::Plane{};  // absent for baselines without one
    out_.commit(bytes);
}

}  // namespace holo
