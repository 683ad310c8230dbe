#include "nodes/point_cloud_merger/point_cloud_merger_node.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "shared/core/strings.hpp"

namespace holo {

namespace {

int64_t now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool plane_ok(const msgs::Plane& p, msgs::Encoding e, uint32_t w, uint32_t h, size_t size) {
    return p.offset != 0 && p.encoding == e && p.width == w && p.height == h && msgs::plane_fits(p, size);
}

}  // namespace

Result<PointCloudMergerNode::Config> PointCloudMergerNode::Config::parse(Params& p) {
    Config c;
    c.cameras = p.get_list<int>("cameras", c.cameras, std::nullopt, Range<int>{0, 3});
    if (c.cameras.empty()) p.add_error("cameras", "must list at least one camera index 0..3, found []");
    c.sync = p.get_choice("sync", c.sync, {"seq", "stamp"});
    c.stamp_tolerance_ms = p.get("stamp_tolerance_ms", c.stamp_tolerance_ms, Range<double>{0.0, 1000.0});
    c.deadline_ms = p.get("deadline_ms", c.deadline_ms, Range<double>{0.0, 60000.0});
    c.dead_after_ms = p.get("dead_after_ms", c.dead_after_ms, Range<double>{1.0, 600000.0});
    merger::MergeOptions& m = c.merge;
    m.voxel_leaf_m = p.get("voxel_leaf_m", m.voxel_leaf_m, Range<float>{0.0f, 0.5f});
    std::string outlier = p.get_choice("outlier", "statistical", {"none", "statistical", "radius"});
    m.outlier = outlier == "none" ? merger::OutlierFilter::kNone
              : outlier == "radius" ? merger::OutlierFilter::kRadius
                                    : merger::OutlierFilter::kStatistical;
    m.sor_mean_k = p.get("sor_mean_k", m.sor_mean_k, Range<int>{1, 100});
    m.sor_stddev_mul = p.get("sor_stddev_mul", m.sor_stddev_mul, Range<float>{0.01f, 100.0f});
    m.ror_radius_m = p.get("ror_radius_m", m.ror_radius_m, Range<float>{0.001f, 1.0f});
    m.ror_min_neighbors = p.get("ror_min_neighbors", m.ror_min_neighbors, Range<int>{1, 1000});
    m.max_points = p.get("max_points", m.max_points, Range<uint32_t>{1, 2000000});
    m.pixel_stride = p.get("pixel_stride", m.pixel_stride, Range<int>{1, 16});
    m.expand = p.get("expand", m.expand);
    m.expand_levels = p.get("levels", m.expand_levels, Range<int>{1, 12});
    m.expand_stride = p.get("expand_stride", m.expand_stride, Range<int>{1, 16});
    m.radius_scale = p.get("radius_scale", m.radius_scale, Range<float>{0.1f, 10.0f});
    // The error budget's swap (holo eval, shared/eval/budget.hpp): with `truth` naming cloud the
    // cloud is the exact lift of every masked pixel (no voxel thinning, outlier removal, d_bor
    // expansion or point budget; the slot still caps it). Off by default.
    for (const std::string& name : strings::split(p.get<std::string>("truth", ""), ',')) {
        static const std::vector<std::string> kStages = {"mask", "depth", "cloud", "radiance", "static", "psi_r"};
        if (std::find(kStages.begin(), kStages.end(), name) == kStages.end())
            p.add_error("truth", fmt::format("unknown stage '{}' (allowed: mask, depth, cloud, radiance, static, psi_r)", name));
        if (name != "cloud") continue;
        m.voxel_leaf_m = 0.0f;
        m.outlier = merger::OutlierFilter::kNone;
        m.expand = false;
        m.pixel_stride = 1;
        m.max_points = 2000000;
    }
    return p.result(c);
}

PointCloudMergerNode::PointCloudMergerNode(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx),
      cfg_(cfg),
      in_{ctx.subscriber<msgs::ForegroundFrame>("fg0"), ctx.subscriber<msgs::ForegroundFrame>("fg1"),
          ctx.subscriber<msgs::ForegroundFrame>("fg2"), ctx.subscriber<msgs::ForegroundFrame>("fg3")},
      out_(ctx.publisher<msgs::PointCloud>("cloud")),
      sync_(
          [&] {
              merger::StampSyncOptions o;
              o.expected = {};
              for (int c : cfg.cameras) o.expected[size_t(c)] = true;
              o.deadline_ns = int64_t(cfg.deadline_ms * 1e6);
              o.tolerance_ns = int64_t(cfg.stamp_tolerance_ms * 1e6);
              o.dead_after_ns = int64_t(cfg.dead_after_ms * 1e6);
              return o;
          }(),
          now_ns()) {
    for (int c : cfg.cameras) expected_[size_t(c)] = true;
    log::info("cameras {} deadline {} ms, voxel {} m, budget {} points, expansion {}",
              fmt::join(cfg.cameras, ","), cfg.deadline_ms, cfg.merge.voxel_leaf_m,
              cfg.merge.max_points, cfg.merge.expand ? "on" : "off");
}

PointCloudMergerNode::~PointCloudMergerNode() {
    if (cfg_.sync != "stamp") return;
    const uint64_t sets = sync_.complete_sets() + sync_.partial_sets();
    log::info("capture sets: {} complete, {} partial, {:.2f} cameras per cloud; sets without fg0..fg3: {} {} {} "
              "{}; {} stale frames dropped", sync_.complete_sets(), sync_.partial_sets(),
              sets ? double(members_) / double(sets) : 0.0, sync_.missing_count(0), sync_.missing_count(1),
              sync_.missing_count(2), sync_.missing_count(3), sync_.stale_count());
}

void PointCloudMergerNode::drop(int camera, uint64_t seq, const char* why) {
    ctx_.count_dropped();
    log::warn_throttled(drop_throttle_, "fg{}: dropped frame seq {}: {}", camera, seq, why);
}

bool PointCloudMergerNode::take(int camera, const Received<msgs::ForegroundFrame>& s) {
    const msgs::ForegroundFrame& f = s.msg();
    const uint32_t w = f.color.width, h = f.color.height;
    if (w == 0 || h == 0 || w > 65535 || h > 65535 ||
        !plane_ok(f.color, msgs::Encoding::kRgb8, w, h, s.size()) ||
        !plane_ok(f.depth, msgs::Encoding::kDepth32F, w, h, s.size()) ||
        !plane_ok(f.mask, msgs::Encoding::kMono8, w, h, s.size())) {
        drop(camera, f.header.seq, "planes missing, of the wrong encoding or size, or outside the message");
        return false;
    }
    if (f.info.fx <= 0.0 || f.info.fy <= 0.0) {
        drop(camera, f.header.seq, "camera info has no focal length");
        return false;
    }
    Stored& st = stored_[size_t(camera)];
    st.sample = s;  // pinned, not copied (the planes are read where they lie in the slot)
    st.seq = f.header.seq;
    st.stamp_ns = f.header.stamp_ns;
    st.arrived_ns = now_ns();
    st.valid = true;
    return true;
}

void PointCloudMergerNode::spin_once() {
    if (cfg_.sync == "stamp") return spin_stamp();
    bool got = false;
    for (int c = 0; c < 4; ++c) {
        if (!expected_[size_t(c)]) continue;
        // A camera that already holds the pending capture waits for the others: not reading on
        // keeps its frame, and in lockstep runs holds its writer back, so the cameras stay aligned.
        const Stored& held = stored_[size_t(c)];
        if (pending_ && held.valid && held.seq == pending_seq_) continue;
        auto s = in_[size_t(c)].wait(std::chrono::nanoseconds(0));
        if (!s) continue;
        if (!take(c, *s)) continue;
        got = true;
        if (absent_[size_t(c)]) {
            log::info("fg{}: delivering again (seq {}): waited for from now on", c, stored_[size_t(c)].seq);
            absent_[size_t(c)] = false;
        }
        uint64_t seq = stored_[size_t(c)].seq;
        // A camera that restarted its sequence (bag loop, driver restart) starts a new epoch.
        if (merged_any_ && seq + 30 < last_merged_) {
            log::info("fg{}: seq went back from {} to {}: sequence restarted", c, last_merged_, seq);
            merged_any_ = false;
            pending_ = false;
        }
        if ((!merged_any_ || seq > last_merged_) && (!pending_ || seq > pending_seq_)) {
            pending_seq_ = seq;
            pending_since_ns_ = stored_[size_t(c)].arrived_ns;
            pending_ = true;
        }
    }
    if (!pending_) {
        if (!got) std::this_thread::sleep_for(std::chrono::microseconds(500));
        return;
    }
    std::array<bool, 4> chosen{};
    bool complete = true;
    for (int c = 0; c < 4; ++c) {
        if (!expected_[size_t(c)]) continue;
        chosen[size_t(c)] = stored_[size_t(c)].valid && stored_[size_t(c)].seq == pending_seq_;
        complete = complete && (chosen[size_t(c)] || absent_[size_t(c)]);
    }
    const bool expired = double(now_ns() - pending_since_ns_) * 1e-6 >= cfg_.deadline_ms;
    if (complete || expired) {
        if (expired && !complete) {
            for (int c = 0; c < 4; ++c) {
                if (!expected_[size_t(c)] || chosen[size_t(c)] || absent_[size_t(c)]) continue;
                absent_[size_t(c)] = true;
                log::warn("fg{}: no frame of seq {} within {} ms: not waited for until it delivers again", c,
                          pending_seq_, cfg_.deadline_ms);
            }
        }
        pending_ = false;
        last_merged_ = pending_seq_;
        merged_any_ = true;
        merge_and_publish(chosen, pending_seq_);
        return;
    }
    if (!got) std::this_thread::sleep_for(std::chrono::microseconds(300));
}

bool PointCloudMergerNode::offer_stamp(int camera, const Received<msgs::ForegroundFrame>& s) {
    const int64_t stamp = s.msg().header.stamp_ns;
    const int64_t arrived = now_ns();
    // Decide before copying: a stale frame (captured before the open set) is not kept.
    last_arrival_[size_t(camera)] = arrived;
    if (sync_.stale(stamp)) {
        // Normal under load (the cameras' pipelines lag by different amounts): counted in the
        // capture-set summary and the node's drop counter, not logged one by one.
        sync_.offer(camera, stamp, arrived);
        ctx_.count_dropped();
        return false;
    }
    if (!take(camera, s)) return false;
    sync_.offer(camera, stamp, arrived);
    return true;
}

void PointCloudMergerNode::spin_stamp() {
    // Live cameras count their own seq from their own start, so a capture set is assembled by
    // stamp (policy in stamp_sync.hpp: deadline from the set's first frame, merged as soon as
    // every live camera has a frame of it). Take what is there without blocking...
    for (int c = 0; c < 4; ++c) {
        if (!expected_[size_t(c)]) continue;
        if (auto s = in_[size_t(c)].wait(std::chrono::nanoseconds(0))) offer_stamp(c, *s);
    }
    if (try_merge_stamp()) return;
    // ...then block on one ring. With a set open: a live camera it still lacks, until the set's
    // deadline (the set cannot complete before that camera delivers; the others are read when
    // it does). With none open: the camera that delivered least recently (at similar rates the
    // next one due), for a slice of the deadline, so that the arrival of a frame on another
    // camera, which starts a set's deadline, is noticed within that slice.
    const int64_t now = now_ns();
    int camera = -1;
    int64_t timeout_ns = 0;
    if (sync_.open()) {
        camera = sync_.first_missing(now);
        timeout_ns = std::max<int64_t>(0, sync_.deadline_at_ns() - now);
    } else {
        int64_t oldest = INT64_MAX;
        for (int c = 0; c < 4; ++c) {
            if (!expected_[size_t(c)]) continue;
            if (last_arrival_[size_t(c)] < oldest) oldest = last_arrival_[size_t(c)], camera = c;
        }
        timeout_ns = std::clamp<int64_t>(int64_t(cfg_.deadline_ms * 0.25e6), 1'000'000, 20'000'000);
    }
    if (camera < 0) return;
    if (auto s = in_[size_t(camera)].wait(std::chrono::nanoseconds(timeout_ns))) offer_stamp(camera, *s);
    try_merge_stamp();
}

bool PointCloudMergerNode::try_merge_stamp() {
    const merger::StampSync::Decision d = sync_.poll(now_ns());
    if (!d.merge) return false;
    uint64_t seq = 0;
    for (int c = 0; c < 4; ++c)
        if (d.chosen[size_t(c)]) seq = std::max(seq, stored_[size_t(c)].seq), ++members_;
    merge_and_publish(d.chosen, seq);  // counts and logs the missing cameras
    for (int c = 0; c < 4; ++c)
        if (d.chosen[size_t(c)]) stored_[size_t(c)].valid = false;  // used: never merged twice
    if ((sync_.complete_sets() + sync_.partial_sets()) % 300 == 1)
        log::info("capture sets: {} complete, {} partial; sets without fg0..fg3: {} {} {} {}; {} stale "
                  "frames dropped", sync_.complete_sets(), sync_.partial_sets(), sync_.missing_count(0),
                  sync_.missing_count(1), sync_.missing_count(2), sync_.missing_count(3), sync_.stale_count());
    return true;
}

void PointCloudMergerNode::merge_and_publish(const std::array<bool, 4>& chosen, uint64_t seq) {
    std::vector<merger::CameraFrame> frames;
    uint32_t mask = 0;
    int64_t stamp = 0;
    int missing = 0;
    std::array<uint64_t, 4> source_seq{};
    for (int c = 0; c < 4; ++c) {
        if (!expected_[size_t(c)]) continue;
        const Stored& st = stored_[size_t(c)];
        if (!chosen[size_t(c)]) {
            ++missing;
            continue;
        }
        const auto* f = reinterpret_cast<const msgs::ForegroundFrame*>(st.data());
        merger::CameraFrame cf;
        cf.info = f->info;
        cf.camera_index = uint8_t(c);
        cf.width = int(f->color.width);
        cf.height = int(f->color.height);
        cf.color = msgs::plane_row<uint8_t>(st.data(), f->color, 0);
        cf.color_step = f->color.step;
        cf.depth = msgs::plane_row<float>(st.data(), f->depth, 0);
        cf.depth_step = f->depth.step;
        cf.mask = msgs::plane_row<uint8_t>(st.data(), f->mask, 0);
        cf.mask_step = f->mask.step;
        frames.push_back(cf);
        mask |= 1u << c;
        stamp = std::max(stamp, st.stamp_ns);
        source_seq[size_t(c)] = st.seq;
    }
    if (missing > 0) {
        late_or_missing_ += uint64_t(missing);
        log::warn_throttled(late_throttle_, "seq {}: {} camera(s) late or missing after {} ms ({} so far)",
                            seq, missing, cfg_.deadline_ms, late_or_missing_);
    }
    merger::MergeStats stats;
    merger::merge(frames, cfg_.merge, points_, stats);
    // The frames are used (a capture is merged once): their ring slots are released.
    for (int c = 0; c < 4; ++c)
        if (chosen[size_t(c)] && expected_[size_t(c)]) {
            stored_[size_t(c)].sample.reset();
            stored_[size_t(c)].valid = false;
        }
    ctx_.record_step("lift", stats.lift_ms);
    ctx_.record_step("voxel_grid", stats.voxel_ms);
    ctx_.record_step("outliers", stats.outlier_ms);
    ctx_.record_step("expand", stats.expand_ms);

    auto t = ctx_.step("publish");
    msgs::PointCloud* m = out_.loan();
    if (m == nullptr) return;
    const size_t fixed = msgs::point_cloud_size(0);
    size_t fits = (out_.slot_size() - std::min(out_.slot_size(), fixed)) / sizeof(msgs::CloudPoint);
    if (points_.size() > fits) {
        log::warn_throttled(drop_throttle_, "seq {}: {} points do not fit the {}-byte slot; kept {}",
                            seq, points_.size(), out_.slot_size(), fits);
        points_.resize(fits);
    }
    m->header.seq = seq;
    m->header.stamp_ns = stamp;
    msgs::set_frame_id(m->header, "world");
    for (int c = 0; c < 4; ++c) m->source_seq[c] = UINT64_MAX;
    for (const merger::CameraFrame& f : frames) {
        m->cameras[f.camera_index] = f.info;
        m->source_seq[f.camera_index] = source_seq[f.camera_index];
    }
    m->camera_mask = mask;
    m->count = uint32_t(points_.size());
    m->points_offset = fixed;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (const msgs::CloudPoint& p : points_) {
        lo[0] = std::min(lo[0], p.x); lo[1] = std::min(lo[1], p.y); lo[2] = std::min(lo[2], p.z);
        hi[0] = std::max(hi[0], p.x); hi[1] = std::max(hi[1], p.y); hi[2] = std::max(hi[2], p.z);
    }
    std::memcpy(m->bounds_min, lo, sizeof(lo));
    std::memcpy(m->bounds_max, hi, sizeof(hi));
    if (!points_.empty())
        std::memcpy(msgs::cloud_points(m, *m), points_.data(), points_.size() * sizeof(msgs::CloudPoint));
    out_.commit(msgs::point_cloud_size(m->count));
    ++clouds_;
    if (clouds_ == 1 || clouds_ % 300 == 0)
        log::info("cloud {} seq {}: {} points ({} lifted, {} after voxel, {} after outliers, {} expanded)",
                  clouds_, seq, stats.output, stats.lifted, stats.after_voxel, stats.after_outlier,
                  stats.expanded);
}

}  // namespace holo
