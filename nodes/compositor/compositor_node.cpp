#include "nodes/compositor/compositor_node.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "shared/synth/image_io.hpp"

namespace holo {

namespace {
int64_t mono_ns() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
}  // namespace

Result<CompositorNode::Config> CompositorNode::Config::parse(Params& p) {
    Config c;
    c.layout = p.get_choice("layout", c.layout, {"cross", "four_monitor"});
    c.canvas_px = p.get("canvas_px", c.canvas_px, Range<int>{0, 16384});
    c.distance_px = p.get("distance_px", c.distance_px, Range<int>{0, 8192});
    std::vector<int> rot = p.get_list<int>("monitor_rotation_deg", {0, 0, 0, 0}, 4);
    std::vector<bool> mir;
    for (bool b : p.get_list<bool>("monitor_mirror", {true, true, true, true}, 4)) mir.push_back(b);
    for (size_t k = 0; k < 4 && k < rot.size(); ++k) {
        if (rot[k] % 90 != 0) p.add_error("monitor_rotation_deg", fmt::format("must be multiples of 90, found {}", rot[k]));
        c.monitor_transforms[k] = compositor::view_transform(rot[k], k < mir.size() && mir[k]);
    }
    c.exposure = p.get("exposure", c.exposure, Range<float>{1e-6f, 1e6f});
    std::string tone = p.get_choice("tone_map", "aces", {"aces", "reinhard", "clamp"});
    c.tone = tone == "reinhard" ? compositor::ToneOperator::kReinhard
           : tone == "clamp" ? compositor::ToneOperator::kClamp : compositor::ToneOperator::kAces;
    c.display = p.get_choice("display", c.display, {"headless", "window", "fullscreen", "per_monitor"});
    c.monitor = p.get("monitor", c.monitor, Range<int>{0, 16});
    c.output_dir = p.get<std::string>("output_dir", c.output_dir);
    c.write_every = p.get("write_every", c.write_every, Range<int>{1, 1000000});
    c.max_files = p.get("max_files", c.max_files, Range<int>{0, 100000000});
    c.write_exr = p.get("write_exr", c.write_exr);
    c.stale_timeout_ms = p.get("stale_timeout_ms", c.stale_timeout_ms, Range<double>{1.0, 1e6});
    c.overlay = p.get("overlay", c.overlay);
    if (c.display == "per_monitor" && c.layout != "four_monitor")
        p.add_error("display", "per_monitor needs layout: four_monitor, found layout: " + c.layout);
    return p.result(c);
}

CompositorNode::CompositorNode(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx),
      cfg_(cfg),
      in_(ctx.subscriber<msgs::HdrViews>("views")),
      timing_in_{ctx.subscriber<msgs::NodeTiming>("timing0"), ctx.subscriber<msgs::NodeTiming>("timing1"),
                 ctx.subscriber<msgs::NodeTiming>("timing2"), ctx.subscriber<msgs::NodeTiming>("timing3")},
      out_(ctx.publisher<msgs::DisplayFrame>("display")) {
    if (!cfg.output_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(cfg.output_dir, ec);
        if (ec) log::error("output_dir {}: {}", cfg.output_dir, ec.message());
    }
    log::info("layout {}, tone map {}, exposure {}, display {}", cfg.layout, int(cfg.tone), cfg.exposure,
              cfg.display);
}

bool CompositorNode::take(const Received<msgs::HdrViews>& s) {
    const msgs::HdrViews& m = s.msg();
    const uint32_t w = m.views[0].width, h = m.views[0].height;
    bool ok = w > 0 && h > 0 && w <= 8192 && h <= 8192;
    for (int k = 0; ok && k < 4; ++k)
        ok = m.views[k].offset != 0 && m.views[k].encoding == msgs::Encoding::kRgb32F &&
             m.views[k].width == w && m.views[k].height == h && msgs::plane_fits(m.views[k], s.size()) &&
             m.views[k].step == m.views[0].step && m.views[k].step >= w * 12 && m.views[k].step % 4 == 0;
    if (!ok) {
        ctx_.count_dropped();
        log::warn_throttled(drop_throttle_, "dropped views seq {}: planes missing, mismatched (size, encoding, row step) or outside the message",
                            m.header.seq);
        return false;
    }
    if (int(w) != view_w_ || int(h) != view_h_) {
        view_w_ = int(w);
        view_h_ = int(h);
        layout_ = cfg_.layout == "cross" ? compositor::cross_layout(view_w_, view_h_, cfg_.canvas_px, cfg_.distance_px)
                                         : compositor::four_monitor_layout(view_w_, view_h_, cfg_.monitor_transforms);
        canvas_.assign(size_t(layout_.width) * layout_.height * 4, 0);
        clean_.clear();
        spans_.clear();
        shown_ = nullptr;
        window_.reset();
        if (cfg_.display != "headless") {
            compositor::WindowMode mode = cfg_.display == "window" ? compositor::WindowMode::kWindow
                                        : cfg_.display == "fullscreen" ? compositor::WindowMode::kFullscreen
                                                                       : compositor::WindowMode::kPerMonitor;
            auto win = compositor::DisplayWindow::open(mode, cfg_.monitor, layout_.width, layout_.height, 4,
                                                       "HoloPyramid " + ctx_.name());
            if (win) {
                window_ = std::move(win.value());
            } else {
                log::error("no window ({}); continuing headless", win.error().message);
            }
        }
    }
    const int64_t now = mono_ns();
    for (int k = 0; k < 4; ++k) {
        // The views are composed where they lie in the slot; only the overlay, which redraws its
        // text on a clean canvas when a view turns stale, needs a copy to compose again from.
        if (cfg_.overlay) {
            std::vector<glm::vec3>& v = last_[size_t(k)];
            v.resize(size_t(w) * h);
            for (uint32_t y = 0; y < h; ++y)
                std::memcpy(&v[size_t(y) * w], msgs::plane_row<float>(s.data(), m.views[k], y), size_t(w) * 12);
        }
        last_ns_[size_t(k)] = now;
    }
    if (prev_arrival_ns_ != 0) {
        double inst = 1e9 / double(std::max<int64_t>(now - prev_arrival_ns_, 1));
        fps_ = fps_ == 0.0 ? inst : 0.9 * fps_ + 0.1 * inst;
    }
    prev_arrival_ns_ = now;
    latency_ms_ = m.header.stamp_ns > 0 ? double(now - m.header.stamp_ns) * 1e-6 : 0.0;
    last_header_ = m.header;
    have_views_ = true;
    return true;
}

void CompositorNode::draw_overlay(uint8_t* canvas) {
    cv::Mat img(layout_.height, layout_.width, CV_8UC4, canvas);
    std::vector<std::string> lines;
    lines.push_back(fmt::format("{:.1f} fps  capture->display {:.1f} ms  seq {}", fps_, latency_ms_, last_header_.seq));
    for (const msgs::NodeTiming& t : timings_) {
        if (t.node[0] == 0) continue;
        std::string l = fmt::format("{:.16s} {:.1f} ms:", t.node, t.total_ms);
        for (uint32_t i = 0; i < t.step_count && i < uint32_t(msgs::NodeTiming::kMaxSteps); ++i)
            l += fmt::format(" {:.24s} {:.1f}", t.step_name[i], t.step_ms[i]);
        lines.push_back(l);
        // The node's own status line (e.g. the tracer's quality level), as `holo node list` shows it.
        if (std::string note = ctx_.note_of(std::string(t.node, strnlen(t.node, sizeof(t.node)))); !note.empty())
            lines.push_back("  " + note);
    }
    int y = 20;
    for (const std::string& l : lines) {
        cv::putText(img, l, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255, 255), 1, cv::LINE_AA);
        y += 18;
    }
    // Nodes that are not delivering and the ones they starve (graph_health.hpp), in red.
    for (const std::string& l : health_) {
        cv::putText(img, l, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 64, 64, 255), 1, cv::LINE_AA);
        y += 18;
    }
}

void CompositorNode::refresh_health() {
    const int64_t now = mono_ns();
    if (!cfg_.overlay || now - health_at_ns_ < 500'000'000) return;
    health_at_ns_ = now;
    std::vector<std::string> lines = compositor::health_lines(compositor::read_graph_health(ctx_.shm_prefix(), now));
    if (lines == health_) return;
    for (const std::string& l : lines)
        if (std::find(health_.begin(), health_.end(), l) == health_.end()) log::info("overlay: {}", l);
    health_ = std::move(lines);
    health_changed_ = true;  // redrawn without new views: a stalled tracer sends none
}

void CompositorNode::write_files(uint64_t seq, const uint8_t* canvas, const Received<msgs::HdrViews>& views) {
    if (cfg_.output_dir.empty() || frames_ % uint64_t(cfg_.write_every) != 0) return;
    if (cfg_.max_files > 0 && files_ >= uint64_t(cfg_.max_files)) return;
    cv::Mat rgba(layout_.height, layout_.width, CV_8UC4, const_cast<uint8_t*>(canvas));
    cv::Mat rgb;
    cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
    auto r = synth::write_png(fmt::format("{}/display_{:06d}.png", cfg_.output_dir, seq), rgb);
    if (r && cfg_.write_exr) {
        for (int k = 0; k < 4 && r; ++k) {
            const msgs::Plane& p = views.msg().views[k];
            cv::Mat v(view_h_, view_w_, CV_32FC3, const_cast<float*>(msgs::plane_row<float>(views.data(), p, 0)),
                      p.step);
            r = synth::write_exr(fmt::format("{}/view{}_{:06d}.exr", cfg_.output_dir, k, seq), v);
        }
    }
    if (!r) {
        log::warn_throttled(file_throttle_, "cannot write display files: {}", r.error().message);
        return;
    }
    ++files_;
}

void CompositorNode::compose_and_emit(const Received<msgs::HdrViews>* views) {
    const bool fresh = views != nullptr;
    const int64_t now = mono_ns();
    uint32_t stale = 0;
    for (int k = 0; k < 4; ++k)
        if (double(now - last_ns_[size_t(k)]) * 1e-6 > cfg_.stale_timeout_ms) stale |= 1u << k;
    if (!fresh && stale == stale_mask_ && !health_changed_) {
        // Nothing changed: keep the window alive without recomposing.
        if (window_ && shown_ && double(now - last_present_ns_) * 1e-6 > 30.0) {
            window_->present(shown_, layout_.width, layout_.height);
            last_present_ns_ = now;
        }
        return;
    }
    stale_mask_ = stale;
    health_changed_ = false;
    // The canvas is composed straight into the display ring's slot (publishing copies nothing);
    // canvas_ stands in when the canvas does not fit a slot or no slot is free.
    const size_t stride = size_t(layout_.width) * 4;
    const size_t bytes = ((sizeof(msgs::DisplayFrame) + 63) & ~size_t{63}) + stride * size_t(layout_.height);
    msgs::DisplayFrame* m = bytes <= out_.slot_size() ? out_.loan() : nullptr;
    uint8_t* canvas = canvas_.data();
    if (m) {
        m->image = msgs::Plane{uint32_t(layout_.width), uint32_t(layout_.height), 0, msgs::Encoding::kRgba8, 0};
        msgs::Plane* ps[] = {&m->image};
        msgs::layout_planes<msgs::DisplayFrame>(ps);
        canvas = msgs::plane_row<uint8_t>(m, m->image, 0);
    }
    {
        auto t = ctx_.step("tone_map_layout");
        // The background between the views is cleared once per canvas (each ring slot and canvas_)
        // and layout; the overlay's text lies outside the views, so with the overlay on it is
        // cleared every frame.
        const bool clean =
            !cfg_.overlay && std::find(clean_.begin(), clean_.end(), canvas) != clean_.end();
        // Without the overlay, each canvas remembers what its last compose wrote (the pixels the
        // object does not cover stay 0 from frame to frame and are not rewritten).
        compositor::CanvasSpans* spans = nullptr;
        if (!cfg_.overlay) {
            auto it = std::find_if(spans_.begin(), spans_.end(), [&](const auto& e) { return e.first == canvas; });
            if (it == spans_.end()) it = spans_.insert(spans_.end(), {canvas, compositor::CanvasSpans{}});
            spans = &it->second;
        }
        if (fresh) {
            const msgs::HdrViews& hv = views->msg();
            const glm::vec3* ptrs[4];
            for (int k = 0; k < 4; ++k) ptrs[k] = msgs::plane_row<glm::vec3>(views->data(), hv.views[k], 0);
            compositor::compose(layout_, ptrs, hv.views[0].step, cfg_.exposure, cfg_.tone, canvas, stride, !clean,
                                spans);
        } else if (cfg_.overlay) {
            const glm::vec3* ptrs[4];
            for (int k = 0; k < 4; ++k) ptrs[k] = last_[size_t(k)].data();
            compositor::compose(layout_, ptrs, cfg_.exposure, cfg_.tone, canvas, stride, true);
        } else if (shown_ != canvas) {
            // No new views, a view turned stale: the last canvas, framed below. Its background is
            // clean, so this one's is too. (Views turn fresh again only with new views.)
            std::memcpy(canvas, shown_, stride * size_t(layout_.height));
            if (spans) spans->invalidate();  // it holds another canvas's pixels now
        }
        if (!cfg_.overlay && !clean) clean_.push_back(canvas);
        // A stale view gets a red frame around its region so the exhibit shows it is frozen.
        if (stale && spans) spans->invalidate();  // the red frames lie in the views' regions
        for (int k = 0; k < 4; ++k) {
            if (!(stale & (1u << k))) continue;
            for (int y = 0; y < view_h_; ++y)
                for (int x = 0; x < view_w_; ++x) {
                    if (x > 2 && y > 2 && x < view_w_ - 3 && y < view_h_ - 3) continue;
                    glm::ivec2 c = compositor::canvas_pixel(layout_, k, x, y);
                    if (c.x < 0 || c.y < 0 || c.x >= layout_.width || c.y >= layout_.height) continue;
                    uint8_t* p = &canvas[size_t(c.y) * stride + size_t(c.x) * 4];
                    p[0] = 255; p[1] = 0; p[2] = 0;
                }
        }
        if (cfg_.overlay) draw_overlay(canvas);
    }
    shown_ = canvas;
    if (window_) {
        auto t = ctx_.step("present");
        window_->present(canvas, layout_.width, layout_.height);
        last_present_ns_ = now;
    }
    {
        auto t = ctx_.step("publish");
        if (m) {
            m->header = last_header_;
            msgs::set_frame_id(m->header, "display");
            m->layout = cfg_.layout == "cross" ? 0 : 1;
            m->stale_mask = stale;
            out_.commit(bytes);
        } else if (bytes > out_.slot_size()) {
            log::warn_throttled(drop_throttle_, "display frame of {} bytes does not fit {}-byte slots", bytes,
                                out_.slot_size());
        }
    }
    if (fresh) {
        // PNG encoding of the whole canvas is the compositor's largest cost when output_dir is set
        // (docs/perf/graph.md): timed, so it shows in the NodeTiming steps.
        if (!cfg_.output_dir.empty()) {
            auto t = ctx_.step("write_files");
            write_files(last_header_.seq, canvas, *views);
        }
        ++frames_;
    }
}

void CompositorNode::spin_once() {
    for (int i = 0; i < 4; ++i)
        if (auto t = timing_in_[size_t(i)].wait(std::chrono::nanoseconds(0))) timings_[size_t(i)] = t->msg();
    auto s = in_.wait(std::chrono::milliseconds(10));
    const bool fresh = s && take(*s);
    refresh_health();
    if (!have_views_) return;
    compose_and_emit(fresh ? &*s : nullptr);
    s.reset();
    if (window_ && window_->closed()) {
        log::info("window closed; continuing headless");
        window_.reset();
    }
}

}  // namespace holo
