#include "nodes/background_subtractor/background_subtractor_node.hpp"

#include <cstring>

#include "msgs/plane_mat.hpp"
#include "shared/synth/truth_params.hpp"

namespace holo {

Result<BackgroundSubtractorNode::Config> BackgroundSubtractorNode::Config::parse(Params& p) {
    Config c;
    bgs::MaskParams& m = c.mask;
    m.history = p.get("history", m.history, Range<int>{1, 100000});
    m.var_threshold = p.get("var_threshold", m.var_threshold, Range<double>{0.1, 10000.0});
    m.detect_shadows = p.get("detect_shadows", m.detect_shadows);
    m.learning_rate = p.get("learning_rate", m.learning_rate, Range<double>{0.0, 1.0});
    m.learn_background_only = p.get("learn_background_only", m.learn_background_only);
    m.use_depth = p.get("use_depth", m.use_depth);
    m.depth_margin_m = p.get("depth_margin_m", m.depth_margin_m, Range<float>{0.0f, 5.0f});
    m.depth_margin_per_m2 = p.get("depth_margin_per_m2", m.depth_margin_per_m2, Range<float>{0.0f, 1.0f});
    m.min_depth_m = p.get("min_depth_m", m.min_depth_m, Range<float>{0.0f, 100.0f});
    m.max_depth_m = p.get("max_depth_m", m.max_depth_m, Range<float>{0.0f, 100.0f});
    m.open_px = p.get("open_px", m.open_px, Range<int>{0, 51});
    m.close_px = p.get("close_px", m.close_px, Range<int>{0, 51});
    m.min_blob_px = p.get("min_blob_px", m.min_blob_px, Range<int>{0, 10000000});
    m.process_scale = p.get("process_scale", m.process_scale, Range<float>{0.05f, 1.0f});
    m.compensate_gain = p.get("compensate_gain", m.compensate_gain);
    m.gain_threshold = p.get("gain_threshold", m.gain_threshold, Range<double>{0.0, 1.0});
    m.gain_step_px = p.get("gain_step_px", m.gain_step_px, Range<int>{1, 64});
    m.clipped_from_background = p.get("clipped_from_background", m.clipped_from_background);
    c.max_seq_gap = p.get("max_seq_gap", c.max_seq_gap, Range<uint64_t>{1, 1000000});
    if (m.min_depth_m >= m.max_depth_m) {
        p.add_error("max_depth_m", fmt::format("must be greater than min_depth_m ({}), found {}",
                                               m.min_depth_m, m.max_depth_m));
    }
    // The error budget's swap (shared/synth/truth_frames.hpp; holo eval): off unless `truth` names mask.
    c.truth_mask = synth::parse_truth_params(p, "mask", c.truth);
    return p.result(c);
}

BackgroundSubtractorNode::BackgroundSubtractorNode(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx),
      cfg_(cfg),
      in_(ctx.subscriber<msgs::RgbdFrame>("rgbd")),
      out_(ctx.publisher<msgs::MaskFrame>("mask")),
      kernel_(cfg.mask, cfg.max_seq_gap) {
    if (cfg.truth_mask) {
        auto t = synth::TruthFrames::create(cfg.truth);
        if (!t) {
            ctx.fail_start(fmt::format("truth: {}", t.error().message));
            return;
        }
        truth_ = std::move(t).value();
        log::info("truth: publishing the true foreground mask of {}", cfg.truth.exhibit);
    }
}

void BackgroundSubtractorNode::apply_truth(const msgs::RgbdFrame& f, bgs::BackgroundSubtractor::Output& r) {
    if (!truth_) return;
    auto t = ctx_.step("truth");
    cv::Mat depth;
    truth_->render(f.header.seq, (f.flags & msgs::kFlagBackground) != 0, f.info, mask_, depth);
    r.foreground_pixels = cv::countNonZero(mask_);
}

void BackgroundSubtractorNode::spin_once() {
    auto s = in_.wait(std::chrono::milliseconds(100));
    if (!s) return;
    const msgs::RgbdFrame& f = s->msg();
    const uint64_t seq = f.header.seq;
    if (f.color.encoding != msgs::Encoding::kRgb8 || f.depth.encoding != msgs::Encoding::kDepth32F) {
        return ctx_.drop_frame(drop_throttle_, seq, "color must be rgb8 and depth depth32f");
    }
    if (f.color.offset == 0 || f.depth.offset == 0 || !msgs::plane_fits(f.color, s->size()) ||
        !msgs::plane_fits(f.depth, s->size())) {
        return ctx_.drop_frame(drop_throttle_, seq, "a plane is missing or lies outside the message");
    }
    if (f.color.width != f.depth.width || f.color.height != f.depth.height || f.color.width == 0 ||
        f.color.height == 0) {
        return ctx_.drop_frame(drop_throttle_, seq, "color and depth sizes differ or are empty");
    }
    const uint32_t w = f.color.width, h = f.color.height;
    const size_t bytes = msgs::mask_frame_size(w, h);
    if (bytes > out_.slot_size()) return ctx_.drop_frame(drop_throttle_, seq, "output slots are too small for this frame size");

    const cv::Mat color = msgs::plane_mat(s->data(), f.color, CV_8UC3);
    const cv::Mat depth = msgs::plane_mat(s->data(), f.depth, CV_32F);
    bgs::BackgroundSubtractor::Output r;
    {
        auto t = ctx_.step("mask");
        r = kernel_.process(color, depth, seq, f.flags, mask_);
    }
    apply_truth(f, r);
    const auto& times = kernel_.masker().last_times();
    if (!r.background_frame) {
        if (cfg_.mask.compensate_gain) ctx_.record_step("gain", times.gain_ms);
        ctx_.record_step("mog2", times.mog2_ms);
        ctx_.record_step("morphology", times.morph_ms + times.blobs_ms);
    }
    if (r.reinit == bgs::Reinit::kFirst) {
        log::info("first frame seq {} {}x{}", seq, w, h);
    } else if (r.reinit != bgs::Reinit::kNone) {
        log::info("re-initialised at seq {}: {} ({}x{})", seq, bgs::reinit_name(r.reinit), w, h);
    }
    if (!r.background_frame && kernel_.masker().gain_applied() != gain_applied_) {
        gain_applied_ = kernel_.masker().gain_applied();
        log::info("seq {}: exposure gain {:.3f} to the background: compensation {}", seq,
                  kernel_.masker().last_gain(), gain_applied_ ? "on" : "off");
    }
    if (r.background_frame && kernel_.masker().background_frames() == 1) {
        log::info("training on static background frames from seq {}", seq);
    }

    auto t = ctx_.step("publish");
    msgs::MaskFrame* m = out_.loan();
    if (m == nullptr) return;  // no free slot: the ring counted the drop
    msgs::mask_frame_size(w, h, m);
    m->header = f.header;
    m->info = f.info;
    m->camera_index = f.camera_index;
    m->flags = f.flags & msgs::kFlagBackground;
    if (r.reinit != bgs::Reinit::kNone || (f.flags & msgs::kFlagRestart) != 0) {
        m->flags |= msgs::kFlagRestart;
    }
    m->foreground_pixels = uint32_t(r.foreground_pixels);
    msgs::copy_to_plane(color, m, m->color);
    msgs::copy_to_plane(depth, m, m->depth);
    msgs::copy_to_plane(mask_, m, m->mask);
    out_.commit(bytes);
    ++frames_;
}

}  // namespace holo
