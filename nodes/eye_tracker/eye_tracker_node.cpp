#include "nodes/eye_tracker/eye_tracker_node.hpp"

#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace holo {

Result<EyeTrackerNode::Config> EyeTrackerNode::Config::parse(Params& p) {
    Config c;
    auto& e = c.estimator;
    c.view_index = p.get("view_index", c.view_index, Range<int>{-1, 3});
    c.wait_timeout_s = p.get("wait_timeout_s", c.wait_timeout_s, Range<double>{0.001, 10.0});
    Params d = p.sub("detector");
    e.head.cascade_path = d.get<std::string>("cascade", e.head.cascade_path);
    e.head.detect_scale = d.get("detect_scale", e.head.detect_scale, Range<double>{0.1, 1.0});
    e.head.min_face_px = d.get("min_face_px", e.head.min_face_px, Range<int>{12, 1000});
    e.head.min_neighbors = d.get("min_neighbors", e.head.min_neighbors, Range<int>{1, 20});
    e.head.scale_factor = d.get("scale_factor", e.head.scale_factor, Range<double>{1.01, 2.0});
    e.head.max_face_frac = d.get("max_face_frac", e.head.max_face_frac, Range<double>{0.05, 1.0});
    e.head.verify_every = d.get("verify_every", e.head.verify_every, Range<int>{0, 1000});
    e.head.max_failed_verifies = d.get("max_failed_verifies", e.head.max_failed_verifies, Range<int>{0, 100});
    e.head.search_every = d.get("search_every", e.head.search_every, Range<int>{1, 1000});
    e.head.motion_frac = d.get("motion_frac", e.head.motion_frac, Range<double>{0.0, 1.0});
    Params l = p.sub("lift");
    e.lift.eye_height_frac = l.get("eye_height_frac", e.lift.eye_height_frac, Range<double>{0.0, 1.0});
    e.lift.depth_roi_frac = l.get("depth_roi_frac", e.lift.depth_roi_frac, Range<double>{0.05, 1.0});
    e.lift.depth_percentile = l.get("depth_percentile", e.lift.depth_percentile, Range<double>{0.0, 1.0});
    e.lift.min_valid_depths = l.get("min_valid_depths", e.lift.min_valid_depths, Range<int>{1, 100000});
    e.lift.min_face_width_m = l.get("min_face_width_m", e.lift.min_face_width_m, Range<double>{0.01, 1.0});
    e.lift.max_face_width_m = l.get("max_face_width_m", e.lift.max_face_width_m, Range<double>{0.01, 2.0});
    e.lift.max_distance_m = l.get("max_distance_m", e.lift.max_distance_m, Range<double>{0.2, 20.0});
    if (e.lift.min_face_width_m >= e.lift.max_face_width_m)
        l.add_error("min_face_width_m", fmt::format("must be < max_face_width_m ({} >= {})",
                                                    e.lift.min_face_width_m, e.lift.max_face_width_m));
    Params s = p.sub("smoothing");
    e.smoothing.min_cutoff_hz = s.get("min_cutoff_hz", e.smoothing.min_cutoff_hz, Range<double>{0.01, 100.0});
    e.smoothing.beta = s.get("beta", e.smoothing.beta, Range<double>{0.0, 1000.0});
    e.smoothing.d_cutoff_hz = s.get("d_cutoff_hz", e.smoothing.d_cutoff_hz, Range<double>{0.01, 100.0});
    e.max_jump_m = p.get("max_jump_m", e.max_jump_m, Range<double>{0.01, 10.0});
    e.hold_frames = p.get("hold_frames", e.hold_frames, Range<int>{0, 1000});
    // The cascade is static configuration: a missing file fails at start-up, naming the key.
    if (auto t = eye::HeadTracker::create(e.head); !t) d.add_error("cascade", t.error().message);
    return p.result(c);
}

EyeTrackerNode::EyeTrackerNode(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx), cfg_(cfg), in_(ctx.subscriber<msgs::RgbdFrame>("rgbd")),
      out_(ctx.publisher<msgs::EyePosition>("eye")),
      // parse() already created a tracker from the same parameters, so this cannot fail.
      estimator_(std::move(eye::EyeEstimator::create(cfg.estimator).value())) {}

void EyeTrackerNode::spin_once() {
    auto s = in_.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(cfg_.wait_timeout_s)));
    if (!s) return;
    const msgs::RgbdFrame& f = s->msg();
    const uint32_t w = f.color.width, h = f.color.height;
    if (f.color.encoding != msgs::Encoding::kRgb8 || f.depth.encoding != msgs::Encoding::kDepth32F ||
        f.color.offset == 0 || f.depth.offset == 0 || f.depth.width != w || f.depth.height != h || w == 0 ||
        h == 0 || !msgs::plane_fits(f.color, s->size()) || !msgs::plane_fits(f.depth, s->size()) ||
        !(f.info.fx > 0) || !(f.info.fy > 0)) {
        ctx_.count_dropped();
        log::warn_throttled(bad_, "frame seq {}: colour {} {}x{}, depth {} {}x{}, fx {}: not a registered "
                            "rgb8 + 32FC1 pair inside a {}-byte sample; dropped", f.header.seq,
                            msgs::encoding_name(f.color.encoding), w, h, msgs::encoding_name(f.depth.encoding),
                            f.depth.width, f.depth.height, f.info.fx, s->size());
        return;
    }
    {
        auto t = ctx_.step("convert");
        cv::Mat rgb(static_cast<int>(h), static_cast<int>(w), CV_8UC3,
                    const_cast<uint8_t*>(msgs::plane_row<uint8_t>(s->data(), f.color, 0)), f.color.step);
        cv::cvtColor(rgb, bgr_, cv::COLOR_RGB2BGR);
        cv::Mat depth(static_cast<int>(h), static_cast<int>(w), CV_32F,
                      const_cast<float*>(msgs::plane_row<float>(s->data(), f.depth, 0)), f.depth.step);
        depth.copyTo(depth_);  // release the ring slot before the slow part
    }
    const msgs::CameraInfo info = f.info;
    const uint64_t seq = f.header.seq;
    const int64_t stamp = f.header.stamp_ns;
    const uint32_t camera_index = f.camera_index;
    s.reset();

    std::optional<eye::EyeEstimate> e;
    {
        auto t = ctx_.step("track");
        e = estimator_.update(bgr_, depth_, info, stamp);
    }
    if (!e) {
        if (had_head_) log::info("seq {}: visitor lost", seq);
        had_head_ = false;
        return;
    }
    if (!had_head_) log::info("seq {}: visitor found at ({:.2f}, {:.2f}, {:.2f}) m", seq, e->position_world[0],
                              e->position_world[1], e->position_world[2]);
    had_head_ = true;
    msgs::EyePosition* m = out_.loan();
    if (!m) return;
    m->header.seq = seq;
    m->header.stamp_ns = stamp;
    msgs::set_frame_id(m->header, "world");
    for (int i = 0; i < 3; ++i) m->position_world[i] = static_cast<float>(e->position_world[i]);
    m->confidence = static_cast<float>(e->confidence);
    m->view_index = cfg_.view_index >= 0 ? static_cast<uint32_t>(cfg_.view_index) : camera_index;
    m->tracking = e->tracking ? 1u : 0u;
    out_.commit(sizeof(msgs::EyePosition));
}

}  // namespace holo
