#include "nodes/reflection_tracer/reflection_tracer_node.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "shared/core/strings.hpp"

namespace holo {

namespace {
bool plane_ok(const msgs::Plane& p, msgs::Encoding e, uint32_t w, uint32_t h, size_t size) {
    return p.offset != 0 && p.encoding == e && p.width == w && p.height == h && msgs::plane_fits(p, size);
}

glm::mat4 camera_from_world(const msgs::CameraInfo& c) {
    glm::mat4 m;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) m[col][row] = float(c.world_from_camera[col * 4 + row]);
    return glm::inverse(m);
}
}  // namespace

Result<ReflectionTracerNode::Config> ReflectionTracerNode::Config::parse(Params& p) {
    Config c;
    rt::SetupOptions& s = c.setup;
    s.exhibit = p.get<std::string>("exhibit", "");
    if (s.exhibit.empty()) p.add_error("exhibit", "required: path of the exhibit YAML, found nothing");
    s.panorama = p.get<std::string>("panorama", "");
    s.cache_dir = p.get<std::string>("cache_dir", s.cache_dir);
    s.prefilter.levels = p.get("env_levels", s.prefilter.levels, Range<int>{2, 12});
    s.prefilter.base_width = p.get("env_base_width", s.prefilter.base_width, Range<int>{16, 8192});
    s.prefilter.samples = p.get("env_samples", s.prefilter.samples, Range<int>{1, 4096});
    s.lut_size = p.get("lut_size", s.lut_size, Range<int>{4, 256});
    s.view_size = p.get("view_size", s.view_size, Range<int>{0, 8192});
    rt::TraceOptions& t = c.trace;
    std::string method = p.get_choice("method", "ours", {"ours", "ibl", "ssrt", "mcpt"});
    t.method = method == "ibl" ? rt::Method::kIbl : method == "ssrt" ? rt::Method::kSsrt
             : method == "mcpt" ? rt::Method::kMcpt : rt::Method::kOurs;
    t.threads = p.get("threads", t.threads, Range<int>{1, 64});
    s.prefilter.threads = t.threads;
    t.fg_radiance_scale = p.get("fg_radiance_scale", t.fg_radiance_scale, Range<float>{0.0f, 1e6f});
    t.lobe_scale = p.get("lobe_scale", t.lobe_scale, Range<float>{0.0f, 100.0f});
    t.miss_fallback = p.get("miss_fallback", t.miss_fallback);
    c.supersample = p.get("supersample", c.supersample, Range<int>{1, 4});
    c.render_scale = p.get("render_scale", c.render_scale, Range<float>{0.05f, 1.0f});
    c.frame_budget_ms = p.get("frame_budget_ms", c.frame_budget_ms, Range<double>{0.0, 10000.0});
    c.governor_front = p.get<std::string>("governor_front", "");
    if (c.frame_budget_ms > 0) {
        if (c.governor_front.empty()) {
            p.add_error("governor_front", "required with frame_budget_ms > 0: the exhibit's speed-accuracy front "
                                          "(configs/exhibits/fronts/), found nothing");
        } else if (auto f = rt::load_front(c.governor_front); !f) {
            p.add_error("governor_front", f.error().message);
        } else if (f->method != method) {
            p.add_error("governor_front", fmt::format("{} is the front of method {}; this node runs method {}",
                                                      c.governor_front, f->method, method));
        } else {
            c.front = std::move(f).value();
        }
    }
    t.spp = p.get("spp", t.spp, Range<int>{1, 65536});
    t.ibl_env_width = p.get("ibl_env_width", t.ibl_env_width, Range<int>{16, 4096});
    t.ibl_samples = p.get("ibl_samples", t.ibl_samples, Range<int>{1, 4096});
    t.ssrt_width = p.get("ssrt_width", t.ssrt_width, Range<int>{16, 8192});
    t.ssrt_steps = p.get("ssrt_steps", t.ssrt_steps, Range<int>{1, 4096});
    t.ssrt_max_distance_m = p.get("ssrt_max_distance_m", t.ssrt_max_distance_m, Range<float>{0.01f, 100.0f});
    t.ssrt_thickness_m = p.get("ssrt_thickness_m", t.ssrt_thickness_m, Range<float>{0.001f, 10.0f});
    c.levels = p.get("levels", c.levels, Range<int>{1, 12});
    c.grid_points_per_cell = p.get("grid_points_per_cell", c.grid_points_per_cell, Range<float>{0.1f, 100.0f});
    c.eye_tracking = p.get("eye_tracking", c.eye_tracking);
    c.eye_epsilon_m = p.get("eye_epsilon_m", c.eye_epsilon_m, Range<float>{0.0f, 1.0f});
    // The error budget's swaps (truth_swap.hpp; holo eval --budget): off unless `truth` names a stage.
    if (auto stages = rt::parse_truth_stages(p.get<std::string>("truth", "")); !stages)
        p.add_error("truth", stages.error().message);
    else
        c.truth.stages = *stages;
    c.truth.spp = p.get("truth_spp", c.truth.spp, Range<int>{1, 1 << 20});
    c.truth.bounces = p.get("truth_bounces", c.truth.bounces, Range<int>{1, 64});
    c.truth.seed = uint64_t(p.get("truth_seed", int(c.truth.seed), Range<int>{0, 1 << 30}));
    c.truth.start_frame = p.get("truth_start_frame", c.truth.start_frame, Range<int>{0, 1 << 24});
    c.truth.background_frames = p.get("truth_background_frames", c.truth.background_frames, Range<int>{0, 1 << 20});
    for (const std::string& f : strings::split(p.get<std::string>("truth_frames", ""), ',')) {
        char* end = nullptr;
        const long v = std::strtol(f.c_str(), &end, 10);
        if (end == f.c_str() || *end != 0 || v < 0)
            p.add_error("truth_frames", fmt::format("expected exhibit frames as 'a,b,...' (whole numbers >= 0), found '{}'", f));
        else
            c.truth.frames.push_back(int(v));
    }
    if (c.truth.stages.any() && t.method != rt::Method::kOurs)
        p.add_error("truth", fmt::format("swaps stages of method ours only, found method {}", method));
    c.truth.exhibit = s.exhibit;
    c.truth.view_size = s.view_size;
    c.truth.threads = t.threads;
    return p.result(c);
}

ReflectionTracerNode::ReflectionTracerNode(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx),
      cfg_(cfg),
      cloud_(ctx.subscriber<msgs::PointCloud>("cloud")),
      fg_{ctx.subscriber<msgs::ForegroundFrame>("fg0"), ctx.subscriber<msgs::ForegroundFrame>("fg1"),
          ctx.subscriber<msgs::ForegroundFrame>("fg2"), ctx.subscriber<msgs::ForegroundFrame>("fg3")},
      eye_{ctx.subscriber<msgs::EyePosition>("eye0"), ctx.subscriber<msgs::EyePosition>("eye1"),
           ctx.subscriber<msgs::EyePosition>("eye2"), ctx.subscriber<msgs::EyePosition>("eye3")},
      out_(ctx.publisher<msgs::HdrViews>("views")) {
    // A missing exhibit or panorama (a file, i.e. a resource) is a start-up failure: the launcher
    // shows it (`failed: ...`) and respawns the node under its policy (a cache being written by
    // another process can be there on the next try).
    auto s = rt::load_setup(cfg.setup);
    if (!s) {
        ctx.fail_start(fmt::format("cannot start rendering: {}", s.error().message));
        return;
    }
    setup_ = std::move(s.value());
    setup_ok_ = true;
    if (cfg.frame_budget_ms > 0) {
        rt::GovernorOptions o;
        o.budget_ms = cfg.frame_budget_ms;
        governor_ = std::make_unique<rt::Governor>(cfg.front, o, int(cfg.front.levels.size()) - 1);
        apply_quality(governor_->front().levels[size_t(governor_->level())].knobs);
        log::info("governor: budget {:.1f} ms, {} levels from {}; starting at level {} ({})", o.budget_ms,
                  cfg.front.levels.size(), cfg.governor_front, governor_->level(),
                  rt::level_label(governor_->front().levels[size_t(governor_->level())]));
    }
    bvh_.build(setup_.mesh);
    views_ = setup_.views;
    cfg_.trace.object_centre = setup_.object_centre;
    if (cfg.truth.stages.any()) {
        auto t = rt::TruthSwap::create(cfg.truth);
        if (!t) {
            ctx.fail_start(fmt::format("truth: {}", t.error().message));
            return;
        }
        truth_ = std::move(t).value();
    }
    log::info("method {}, {} triangles, {} materials, rho_theta {} levels {} ({:.0f} ms), views {}x{}",
              int(cfg.trace.method), setup_.mesh.triangles.size(), setup_.scene.materials.size(),
              setup_.scene.environment.levels.size(),
              setup_.prefilter_from_cache ? "from cache" : "prefiltered", setup_.prefilter_ms,
              views_[0].width, views_[0].height);
}

int ReflectionTracerNode::pyramid_levels() const {
    // ibl and mcpt read the foreground at layer 0 only (the sharp image), ssrt not at all; the
    // blurred layers are ours' alone.
    return cfg_.trace.method == rt::Method::kOurs ? cfg_.levels : 1;
}

rt::ViewCamera ReflectionTracerNode::render_view(int k) const {
    rt::ViewCamera v = views_[size_t(k)];
    if (cfg_.render_scale < 1.0f)
        v = rt::resized_view(v, rt::render_size(v.width, cfg_.render_scale), rt::render_size(v.height, cfg_.render_scale));
    return cfg_.supersample > 1 ? v.supersampled(cfg_.supersample) : v;
}

void ReflectionTracerNode::apply_quality(const rt::QualityKnobs& k) {
    if (k.supersample == cfg_.supersample && k.render_scale == cfg_.render_scale) return;
    cfg_.supersample = k.supersample;
    cfg_.render_scale = k.render_scale;
    hits_dirty_.fill(true);  // psi_r (and with it psi_s) at the new resolution on the next frame
}

void ReflectionTracerNode::govern(double frame_ms) {
    if (!governor_) return;
    const rt::Governor::Decision d = governor_->update(frame_ms);
    if (d.change != rt::Governor::Change::kNone) {
        const rt::FrontLevel& l = governor_->front().levels[size_t(d.level)];
        log::info("governor: {} to level {} ({}): {}", d.change == rt::Governor::Change::kDown ? "down" : "up",
                  d.level, rt::level_label(l), d.why);
        apply_quality(l.knobs);
    }
    ctx_.set_note(governor_->status());
}

void ReflectionTracerNode::drop(const char* what, uint64_t seq, const char* why) {
    ctx_.count_dropped();
    log::warn_throttled(drop_throttle_, "{}: dropped seq {}: {}", what, seq, why);
}

void ReflectionTracerNode::read_foreground_frames() {
    for (int c = 0; c < 4; ++c) {
        auto s = fg_[size_t(c)].wait(std::chrono::nanoseconds(0));
        if (!s) continue;
        const msgs::ForegroundFrame& f = s->msg();
        const uint32_t w = f.color.width, h = f.color.height;
        if (w == 0 || h == 0 || !plane_ok(f.color, msgs::Encoding::kRgb8, w, h, s->size()) ||
            !plane_ok(f.mask, msgs::Encoding::kMono8, w, h, s->size())) {
            drop("fg", f.header.seq, "colour or mask plane missing, of the wrong encoding or size");
            continue;
        }
        auto t = ctx_.step("pyramid_input");
        std::deque<Pyramid>& q = pyramids_[size_t(c)];
        // The oldest kept frame's buffers are reused (no allocation per frame once four are
        // kept), and only the boxes of its mask and this one's are written.
        Pyramid p;
        if (q.size() >= 4) {
            p = std::move(q.front());
            q.pop_front();
        }
        p.seq = f.header.seq;
        p.built = false;
        rt::foreground_input(msgs::plane_row<uint8_t>(s->data(), f.color, 0), f.color.step,
                             msgs::plane_row<uint8_t>(s->data(), f.mask, 0), f.mask.step, int(w), int(h),
                             p.color, p.mask, p.box);
        q.push_back(std::move(p));
        while (q.size() > 4) q.pop_front();
    }
}

void ReflectionTracerNode::read_eyes() {
    if (!cfg_.eye_tracking) return;
    for (int k = 0; k < 4; ++k) {
        auto s = eye_[size_t(k)].wait(std::chrono::nanoseconds(0));
        if (!s) continue;
        const msgs::EyePosition& e = s->msg();
        glm::vec3 p(e.position_world[0], e.position_world[1], e.position_world[2]);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || e.view_index > 3) {
            drop("eye", e.header.seq, "non-finite position or view index > 3");
            continue;
        }
        rt::ViewCamera& v = views_[e.view_index];
        if (glm::length(p - v.eye) < cfg_.eye_epsilon_m) continue;
        v = setup_.views[e.view_index].moved_to(p, setup_.object_centre);
        hits_dirty_[e.view_index] = true;
    }
}

bool ReflectionTracerNode::build_foreground(const Received<msgs::PointCloud>& s) {
    const msgs::PointCloud& m = s.msg();
    if (m.points_offset < sizeof(msgs::PointCloud) ||
        m.points_offset + uint64_t(m.count) * sizeof(msgs::CloudPoint) > s.size()) {
        drop("cloud", m.header.seq, "points lie outside the message");
        return false;
    }
    rt::Foreground& fg = fg_now_;
    fg.discs.clear();
    fg.sources.clear();
    for (int c = 0; c < 4; ++c) {
        rt::FgCamera& cam = fg.cameras[size_t(c)];
        cam.present = false;
        if (!(m.camera_mask & (1u << c)) || m.cameras[c].width == 0) continue;
        std::deque<Pyramid>& q = pyramids_[size_t(c)];
        if (q.empty()) continue;
        auto it = std::find_if(q.begin(), q.end(), [&](const Pyramid& p) { return p.seq == m.source_seq[c]; });
        if (it == q.end()) {
            ++pyramid_mismatch_;
            log::warn_throttled(mismatch_throttle_,
                                "cloud seq {}: no fg{} frame of seq {}; using seq {} ({} so far)",
                                m.header.seq, c, m.source_seq[c], q.back().seq, pyramid_mismatch_);
            it = std::prev(q.end());
        }
        if (!it->built) {
            auto tp = ctx_.step("pyramids");
            rt::build_foreground_pyramid(it->color, it->mask, pyramid_levels(), it->pyramid);
            it->built = true;
        }
        const msgs::CameraInfo& info = m.cameras[c];
        cam.present = true;
        cam.camera_from_world = camera_from_world(info);
        cam.fx = float(info.fx); cam.fy = float(info.fy);
        cam.cx = float(info.cx); cam.cy = float(info.cy);
        cam.width = int(info.width); cam.height = int(info.height);
        // Swapped, not copied (a camera's pyramids are ~5 MB): the frame gets the previous
        // cloud's buffers back and is marked unbuilt, so a later cloud that takes the same frame
        // again rebuilds it into them.
        std::swap(cam.pyramid, it->pyramid);
        it->built = false;
    }
    auto t = ctx_.step("grid");
    const msgs::CloudPoint* pts = msgs::cloud_points(s.data(), m);
    fg.discs.reserve(m.count);
    fg.sources.reserve(m.count);
    for (uint32_t i = 0; i < m.count; ++i) {
        const msgs::CloudPoint& p = pts[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !(p.radius > 0.0f) ||
            p.camera > 3 || !fg.cameras[p.camera].present)
            continue;
        fg.discs.push_back({{p.x, p.y, p.z}, p.radius});
        fg.sources.push_back({p.camera, glm::vec3(rt::srgb_to_linear(p.r), rt::srgb_to_linear(p.g),
                                                  rt::srgb_to_linear(p.b))});
    }
    fg.grid.build(fg.discs, cfg_.grid_points_per_cell);
    return true;
}

void ReflectionTracerNode::render() {
    {
        auto t = ctx_.step("trace_hit_points");
        for (int k = 0; k < 4; ++k) {
            if (!hits_dirty_[size_t(k)]) continue;
            bvh_.hit_points(render_view(k), hits_[size_t(k)], cfg_.trace.threads);
            hits_dirty_[size_t(k)] = false;
            static_dirty_[size_t(k)] = true;
        }
    }
    rt::TraceOptions opt = cfg_.trace;
    opt.frame = uint32_t(frames_);
    const rt::StaticScene& sc = setup_.scene;
    switch (opt.method) {
        case rt::Method::kOurs: {
            {
                auto t = ctx_.step("trace_fg");  // paper step 3
                for (int k = 0; k < 4; ++k) rt::trace_foreground(hits_[size_t(k)], sc, fg_now_, opt, buffers_[size_t(k)]);
            }
            {
                // psi_s depends on psi_r only (the background is static), so it is recomputed
                // with psi_r, i.e. when an eye moves.
                auto t = ctx_.step("static_ibl");  // step 4
                for (int k = 0; k < 4; ++k) {
                    if (!static_dirty_[size_t(k)]) continue;
                    rt::shade_static(hits_[size_t(k)], sc, opt, buffers_[size_t(k)]);
                    static_dirty_[size_t(k)] = false;
                }
            }
            auto t = ctx_.step("composite");  // step 5
            for (int k = 0; k < 4; ++k) rt::composite_view(hits_[size_t(k)], sc, opt, buffers_[size_t(k)]);
            break;
        }
        case rt::Method::kIbl: {
            {
                auto t = ctx_.step("env_map");
                rt::build_dynamic_environment(sc, fg_now_, opt, baseline_);
            }
            auto t = ctx_.step("ibl_all");
            for (int k = 0; k < 4; ++k) {
                if (static_dirty_[size_t(k)]) {  // the per-pixel inputs that follow psi_r
                    rt::prepare_ibl(hits_[size_t(k)], sc, baseline_, opt, buffers_[size_t(k)]);
                    static_dirty_[size_t(k)] = false;
                }
                rt::shade_ibl(hits_[size_t(k)], sc, baseline_, opt, buffers_[size_t(k)]);
            }
            break;
        }
        case rt::Method::kSsrt: {
            {
                auto t = ctx_.step("reproject");
                rt::build_ssrt_image(fg_now_, opt, baseline_);
            }
            auto t = ctx_.step("ssrt");
            for (int k = 0; k < 4; ++k) rt::shade_ssrt(hits_[size_t(k)], sc, baseline_, opt, buffers_[size_t(k)]);
            break;
        }
        case rt::Method::kMcpt: {
            auto t = ctx_.step("mcpt");
            for (int k = 0; k < 4; ++k) rt::shade_mcpt(hits_[size_t(k)], sc, fg_now_, opt, buffers_[size_t(k)]);
            break;
        }
    }
}

void ReflectionTracerNode::apply_truth(uint64_t seq) {
    if (!truth_ || !truth_->begin_frame(seq)) return;
    auto t = ctx_.step("truth");
    const int n = cfg_.supersample;
    for (int k = 0; k < 4; ++k) {
        truth_->apply(k, seq, n > 1 ? views_[size_t(k)].supersampled(n) : views_[size_t(k)], hits_[size_t(k)],
                      setup_.scene, n, buffers_[size_t(k)], [this] { ctx_.heartbeat(); });
        // The swap may write psi_f outside psi_r's coverage: composite_view clears it again.
        buffers_[size_t(k)].composite_cleared = 0;
    }
}

void ReflectionTracerNode::publish(const msgs::Header& header) {
    auto t = ctx_.step("publish");
    const int w = views_[0].width, h = views_[0].height;
    const size_t bytes = msgs::hdr_views_size(uint32_t(w), uint32_t(h));
    if (bytes > out_.slot_size()) {
        drop("views", header.seq, "output slots are smaller than four views");
        return;
    }
    msgs::HdrViews* m = out_.loan();
    if (m == nullptr) return;
    msgs::hdr_views_size(uint32_t(w), uint32_t(h), m);
    m->header = header;
    msgs::set_frame_id(m->header, "views");
    m->method = uint32_t(cfg_.trace.method);
    m->source_seq = uint32_t(header.seq);
    auto rec = std::find_if(slot_views_.begin(), slot_views_.end(), [&](const SlotViews& e) { return e.slot == m; });
    if (rec == slot_views_.end()) rec = slot_views_.insert(slot_views_.end(), SlotViews{m, {}});
    for (int k = 0; k < 4; ++k) {
        const rt::ViewBuffers& b = buffers_[size_t(k)];
        m->eye_world[k][0] = views_[size_t(k)].eye.x;
        m->eye_world[k][1] = views_[size_t(k)].eye.y;
        m->eye_world[k][2] = views_[size_t(k)].eye.z;
        uint8_t* rad = reinterpret_cast<uint8_t*>(msgs::plane_row<float>(m, m->views[k], 0));
        uint8_t* cov = msgs::plane_row<uint8_t>(m, m->coverage[k], 0);
        if (cfg_.supersample == 1 && b.psi_f.width == w && b.psi_f.height == h) {
            // psi_f as composite_view left it: a slot that holds this generation's zeros and
            // coverage (an earlier frame of the same psi_r in it) gets the covered rows only.
            const uint64_t g = b.composite_cleared;
            const bool holds = g != 0 && rec->generation[size_t(k)] == g;
            rt::write_view(b, rad, m->views[k].step, cov, m->coverage[k].step,
                           holds ? &rt::covered_rows(b, covered_rows_[size_t(k)]) : nullptr);
            rec->generation[size_t(k)] = g;
            continue;
        }
        rec->generation[size_t(k)] = 0;
        const rt::Image3* radiance = &b.psi_f;
        const std::vector<uint8_t>* coverage = &b.coverage;
        if (cfg_.supersample > 1) {
            rt::downsample_view(b, cfg_.supersample, down_radiance_, down_coverage_);
            radiance = &down_radiance_;
            coverage = &down_coverage_;
        }
        if (radiance->width != w || radiance->height != h) {  // render_scale < 1: to the published size
            rt::resample_view(*radiance, *coverage, w, h, up_radiance_, up_coverage_);
            radiance = &up_radiance_;
            coverage = &up_coverage_;
        }
        for (int y = 0; y < h; ++y) {
            std::memcpy(msgs::plane_row<float>(m, m->views[k], uint32_t(y)), &radiance->px[size_t(y) * w],
                        size_t(w) * sizeof(glm::vec3));
            std::memcpy(msgs::plane_row<uint8_t>(m, m->coverage[k], uint32_t(y)), &(*coverage)[size_t(y) * w],
                        size_t(w));
        }
    }
    out_.commit(bytes);
}

void ReflectionTracerNode::spin_once() {
    read_foreground_frames();
    auto s = cloud_.wait(std::chrono::milliseconds(5));
    if (!s) return;
    const auto work_start = std::chrono::steady_clock::now();
    if (!setup_ok_) {
        drop("cloud", s->msg().header.seq, "no scene (see the start-up error)");
        return;
    }
    read_foreground_frames();  // the cloud's own frames may have landed while waiting
    read_eyes();
    msgs::Header header = s->msg().header;
    if (!build_foreground(*s)) return;
    s.reset();  // release the cloud's slot before the long part
    render();
    apply_truth(header.seq);
    publish(header);
    govern(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - work_start).count());
    ++frames_;
    if (frames_ == 1 || frames_ % 300 == 0)
        log::info("frame {} seq {}: {} points, grid {}x{}x{}{}", frames_, header.seq, fg_now_.discs.size(),
                  fg_now_.grid.dims().x, fg_now_.grid.dims().y, fg_now_.grid.dims().z,
                  cfg_.trace.method == rt::Method::kIbl
                      ? fmt::format("; ibl environment: {:.0f} % of a whole prefilter's taps",
                                    100.0 * baseline_.ibl.recomputed_share())
                      : std::string());
}

}  // namespace holo
