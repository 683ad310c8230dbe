// camera_driver: one process per RGBD camera; publishes msgs::RgbdFrame on port `rgbd` at the
// configured rate from a backend (README.md): synthetic (an exhibit rendered by shared/synth),
// bag (replay of a recorded topic) or zed2 (shared/zed2). The synthetic and zed2 backends take the
// camera's pose from the calibration file (`calibration`, or the exhibit's `calibration:` key) when
// it has one for the camera, read at every open, so `holo calibrate` + a restart applies it.

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <thread>

#include "nodes/camera_driver/bag_backend.hpp"
#include "nodes/camera_driver/synthetic_backend.hpp"
#include "nodes/camera_driver/zed2_adapter.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/ring/ring.hpp"

namespace holo {

class CameraDriver {
public:
    struct Config {
        std::string backend = "synthetic";
        uint32_t camera_index = 0;
        double rate_hz = 30.0;
        /// Live demand pacing (README "Pacing"): "" = off; else a topic of this launch whose
        /// publish counter the driver may lead by at most pace_lead frames (e.g. tracer/views).
        std::string pace_topic;
        int pace_lead = 2;
        double pace_timeout_ms = 1000.0;  ///< publish anyway after this long without progress
        camera_driver::SyntheticConfig synthetic;
        camera_driver::BagConfig bag;
        camera_driver::Zed2Config zed2;

        static Result<Config> parse(Params& p) {
            Config c;
            c.backend = camera_driver::zed2_available()
                            ? p.get_choice("backend", c.backend, {"synthetic", "bag", "zed2"})
                            : p.get_choice("backend", c.backend, {"synthetic", "bag"});
            c.camera_index = p.get("camera_index", c.camera_index, Range<uint32_t>{0, 3});
            c.rate_hz = p.get("rate_hz", c.rate_hz, Range<double>{0.1, 1000.0});
            c.pace_topic = p.get("pace_topic", c.pace_topic);
            c.pace_lead = p.get("pace_lead", c.pace_lead, Range<int>{1, 1000});
            c.pace_timeout_ms = p.get("pace_timeout_ms", c.pace_timeout_ms, Range<double>{1.0, 1e6});
            // Camera-pose calibration (synthetic and zed2; a bag replays its recorded poses).
            const std::string calibration = c.backend == "bag" ? std::string() : p.get("calibration", std::string());
            if (c.backend == "synthetic") {
                Params s = p.sub("synthetic");
                auto& y = c.synthetic;
                y.camera_index = c.camera_index;
                y.exhibit = s.get("exhibit", std::string());
                if (y.exhibit.empty()) s.add_error("exhibit", "required: the exhibit YAML file");
                y.mode = s.get_choice("mode", y.mode, {"live", "cache"});
                y.cache_dir = s.get("cache_dir", y.cache_dir);
                y.threads = s.get("threads", y.threads, Range<int>{0, 64});
                y.start_frame = s.get("start_frame", y.start_frame, Range<int>{0, 1000000});
                y.frames = s.get("frames", y.frames, Range<int>{0, 1000000});
                y.background_frames = s.get("background_frames", y.background_frames, Range<int>{0, 1000});
                y.loop = s.get("loop", y.loop);
                y.sensor = s.get("sensor", y.sensor);
                y.calibration = calibration;
            } else if (c.backend == "bag") {
                Params b = p.sub("bag");
                auto& g = c.bag;
                g.path = b.get("path", std::string());
                if (g.path.empty()) b.add_error("path", "required: the bag (.mcap) to replay");
                g.topic = b.get("topic", fmt::format("cam{}/rgbd", c.camera_index));
                g.loop = b.get("loop", g.loop);
                g.realtime = b.get("realtime", g.realtime);
                g.speed = b.get("speed", g.speed, Range<double>{0.01, 100.0});
            } else {
                Params z = p.sub("zed2");
                auto& d = c.zed2;
                d.camera_index = c.camera_index;
                d.serial = z.get("serial", d.serial);
                d.resolution = z.get_choice("resolution", d.resolution, {"2k", "fhd", "hd", "vga"});
                d.fps = z.get("fps", d.fps, Range<int>{1, 100});
                d.depth_scale = z.get("depth_scale", d.depth_scale, Range<double>{0.1, 1.0});
                d.matcher = z.get_choice("matcher", d.matcher, {"sgbm", "bm"});
                d.num_disparities = z.get("num_disparities", d.num_disparities, Range<int>{0, 512});
                if (d.num_disparities % 16 != 0)
                    z.add_error("num_disparities",
                                fmt::format("must be 0 (derive from near_m) or a multiple of 16 in [16, 512], found {}",
                                            d.num_disparities));
                d.block_size = z.get("block_size", d.block_size, Range<int>{1, 51});
                if (d.block_size % 2 == 0 || (d.matcher == "bm" && d.block_size < 5))
                    z.add_error("block_size", fmt::format("must be odd in [{}, 51] for {}, found {}",
                                                          d.matcher == "bm" ? 5 : 1, d.matcher, d.block_size));
                d.near_m = z.get("near_m", d.near_m, Range<double>{0.05, 20.0});
                d.calibration_file = z.get("calibration_file", d.calibration_file);
                d.calibration_dirs = z.get_list<std::string>("calibration_dirs", d.calibration_dirs);
                d.backoff_initial_ms = z.get("backoff_initial_ms", d.backoff_initial_ms, Range<int>{1, 60000});
                d.backoff_max_ms = z.get("backoff_max_ms", d.backoff_max_ms, Range<int>{1, 600000});
                if (d.backoff_max_ms < d.backoff_initial_ms)
                    z.add_error("backoff_max_ms", fmt::format("must be >= backoff_initial_ms ({}), found {}",
                                                              d.backoff_initial_ms, d.backoff_max_ms));
                d.exhibit = z.get("exhibit", d.exhibit);
                d.calibration = calibration;
                auto m = z.get_list<double>("world_from_camera",
                                            std::vector<double>(d.world_from_camera.begin(), d.world_from_camera.end()),
                                            16, Range<double>{-1e3, 1e3});
                std::copy(m.begin(), m.end(), d.world_from_camera.begin());
            }
            return p.result(c);
        }
    };

    static std::vector<PortDecl> ports() { return {output<msgs::RgbdFrame>("rgbd")}; }

    CameraDriver(NodeContext& ctx, const Config& cfg)
        : ctx_(ctx), cfg_(cfg), out_(ctx.publisher<msgs::RgbdFrame>("rgbd")),
          period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>(1.0 / cfg.rate_hz))),
          next_(std::chrono::steady_clock::now()) {
        if (cfg_.backend == "synthetic") {
            camera_driver::SyntheticConfig sc = cfg_.synthetic;
            sc.should_stop = [this] { return ctx_.stop_requested(); };
            sc.resume_after_seq = resume_after_seq();
            backend_ = std::make_unique<camera_driver::SyntheticBackend>(std::move(sc));
        }
        else if (cfg_.backend == "bag")
            backend_ = std::make_unique<camera_driver::BagBackend>(cfg_.bag);
        else
            backend_ = camera_driver::make_zed2_backend(cfg_.zed2);
    }

    void spin_once() {
        if (!opened_) {
            open_backend();
            return;
        }
        if (ended_) {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            return;
        }
        if (!backend_->self_paced() && paced()) return;
        if (!backend_->self_paced()) {
            // Sleep in short pieces so SIGTERM is seen within ~50 ms at any rate.
            const auto now = std::chrono::steady_clock::now();
            if (now < next_) {
                std::this_thread::sleep_for(
                    std::min<std::chrono::steady_clock::duration>(next_ - now, std::chrono::milliseconds(50)));
                return;
            }
            next_ += period_;
            if (next_ < now) next_ = now + period_;  // fell behind: skip, do not burst
        }
        msgs::RgbdFrame* m = out_.loan();
        if (!m) return;  // no free slot: counted by the ring
        camera_driver::GrabOutcome o;
        {
            auto t = ctx_.step("grab");
            o = backend_->grab(out_.loaned_bytes(), std::chrono::milliseconds(100));
        }
        switch (o.status) {
            case camera_driver::GrabStatus::kFrame: {
                const int64_t stamp = m->header.stamp_ns;  // the slot is the ring's after commit
                out_.commit(o.bytes);
                sent(stamp);
                break;
            }
            case camera_driver::GrabStatus::kNoFrame:
                if (!o.message.empty()) log::warn_throttled(warn_, "{}", o.message);
                break;
            case camera_driver::GrabStatus::kDropped:
                ctx_.count_dropped();
                log::warn_throttled(warn_, "dropped a frame: {}", o.message);
                break;
            case camera_driver::GrabStatus::kEnd:
                ended_ = true;
                log::info("{}: source ended{}{}; idle until stopped", backend_->describe(),
                          o.message.empty() ? "" : ": ", o.message);
                break;
        }
    }

private:
    // Demand pacing: a synthetic or bag camera that plays faster than the back end consumes makes
    // every node between them process frames no view uses (docs/perf/graph.md). With a pace
    // topic the driver holds its next frame while pace_lead of its frames are in flight: published,
    // and newer than the capture stamp of the newest pace-topic message (the views' header stamp
    // is the newest camera stamp of the capture set they were rendered from). A frame that a node
    // dropped or that died with a node is covered by the next message built from a later frame, so
    // no loss narrows the lead for good. After pace_timeout_ms without progress the oldest frame
    // in flight counts as lost and the next goes out, so a back end that is still starting cannot
    // stall the camera. The driver attaches to the pace topic as a live reader and sleeps on it
    // (futex) while it holds a frame; each message it is woken for is released once its header is
    // read, so the slot stays pinned for microseconds. True when the frame must wait.
    bool paced() {
        if (cfg_.pace_topic.empty() || pace_off_) return false;
        if (!pace_in_) {
            auto st = ring::topic_stats(ctx_.shm_prefix(), cfg_.pace_topic);
            auto r = st ? ring::Reader::open(ctx_.shm_prefix(), cfg_.pace_topic, st->type, ring::Mode::kLive)
                        : Result<ring::Reader>(st.error());
            if (!r) {
                log::warn("pace_topic {}: {}; publishing at rate_hz without pacing", cfg_.pace_topic,
                          r.error().message);
                pace_off_ = true;
                return false;
            }
            pace_in_ = std::make_unique<ring::Reader>(std::move(r.value()));
            if (auto s = pace_in_->latest()) see_pace_message(*s);
            pace_writer_ = pace_writer();
        }
        drop_covered();
        if (in_flight_.size() < static_cast<size_t>(cfg_.pace_lead)) return false;
        const auto start = std::chrono::steady_clock::now();
        const auto limit = std::chrono::duration<double, std::milli>(cfg_.pace_timeout_ms);
        while (in_flight_.size() >= static_cast<size_t>(cfg_.pace_lead)) {
            const auto waited = std::chrono::steady_clock::now() - start;
            if (waited >= limit) {
                ++pace_timeouts_;
                in_flight_.pop_front();
                log::warn_throttled(pace_warn_, "{}: nothing new for {} ms, publishing anyway ({} times)",
                                    cfg_.pace_topic, cfg_.pace_timeout_ms, pace_timeouts_);
                return false;
            }
            if (ctx_.stop_requested()) return true;
            // At most 50 ms per wait, so a stop request is seen promptly.
            const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(limit - waited);
            if (auto s = pace_in_->wait(std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(50)))) {
                see_pace_message(*s);
                drop_covered();
                continue;
            }
            // No message for a 50 ms slice: a respawned writer (the tracer) has no frame to work
            // on, and the frames in flight went to the process that died. The look-up maps only
            // the ring's header (ring::topic_stats, docs/perf/ring.md), so it runs every 100 ms.
            const auto now = std::chrono::steady_clock::now();
            if (now - pace_writer_checked_ < std::chrono::milliseconds(100)) continue;
            pace_writer_checked_ = now;
            if (const int32_t w = pace_writer(); w != 0 && w != pace_writer_) {
                pace_writer_ = w;
                in_flight_.clear();
                log::info("{}: new writer (pid {}); pacing from here", cfg_.pace_topic, w);
                return false;
            }
        }
        return false;
    }

    /// Takes the capture stamp of a pace-topic message (its Header, the first field of every
    /// message). A stamp more than kPaceStampSlackNs past this driver's newest frame belongs to a
    /// timeline the source has left (a bag that looped) and covers nothing.
    void see_pace_message(const ring::Sample& s) {
        if (s.data().size() < sizeof(msgs::Header)) return;
        msgs::Header h;
        std::memcpy(&h, s.data().data(), sizeof(h));
        if (!in_flight_.empty() && h.stamp_ns > in_flight_.back() + kPaceStampSlackNs) return;
        pace_stamp_ = std::max(pace_stamp_, h.stamp_ns);
    }

    void drop_covered() {
        while (!in_flight_.empty() && in_flight_.front() <= pace_stamp_) in_flight_.pop_front();
    }

    /// A frame went out with this capture stamp: it is in flight until a pace-topic message covers
    /// it. A stamp that goes back (a bag that looped) starts the count afresh.
    void sent(int64_t stamp_ns) {
        if (cfg_.pace_topic.empty() || pace_off_ || backend_->self_paced()) return;
        if (!in_flight_.empty() && stamp_ns <= in_flight_.back()) in_flight_.clear();
        if (stamp_ns <= pace_stamp_) pace_stamp_ = std::numeric_limits<int64_t>::min();
        in_flight_.push_back(stamp_ns);
    }

    /// The header (the first field of every message) of the newest message on `topic` of this
    /// launch, if any.
    std::optional<msgs::Header> newest_header(const std::string& topic) const {
        auto st = ring::topic_stats(ctx_.shm_prefix(), topic);
        if (!st) return std::nullopt;
        auto r = ring::Reader::open(ctx_.shm_prefix(), topic, st->type, ring::Mode::kLive);
        if (!r) return std::nullopt;
        auto s = r->latest();
        if (!s || s->data().size() < sizeof(msgs::Header)) return std::nullopt;
        msgs::Header h;
        std::memcpy(&h, s->data().data(), sizeof(h));
        return h;
    }

    /// Where a synthetic driver's timeline resumes (nothing: from its start). After the newest
    /// frame on its own ring (a previous process of this node published it before it died: a
    /// respawn continues the sequence), or, when the pace topic's newest message carries a later
    /// seq, after that: the views' header seq is the newest camera seq of the capture set they
    /// were rendered from, so a driver that was down while the other cameras went on joins them at
    /// their timeline position (a real camera also resumes at "now") instead of showing the
    /// visitor as they were when it died.
    std::optional<uint64_t> resume_after_seq() const {
        std::optional<uint64_t> after;
        if (auto own = newest_header(ctx_.topic_of("rgbd"))) after = own->seq;
        if (cfg_.pace_topic.empty()) return after;
        if (auto pace = newest_header(cfg_.pace_topic); pace && (!after || pace->seq > *after)) after = pace->seq;
        return after;
    }

    /// The pid of the pace topic's writer (0: none, or the topic cannot be read).
    int32_t pace_writer() const {
        auto st = ring::topic_stats(ctx_.shm_prefix(), cfg_.pace_topic);
        return st ? st->writer_pid : 0;
    }

    void open_backend() {
        // Opening may render a frame cache (minutes); it runs in spin_once so the node is already
        // ready and stoppable, and a failure is logged and retried slowly instead of respawning.
        auto r = backend_->open();
        if (!r && ctx_.stop_requested()) return;
        if (!r) {
            log::warn_throttled(open_warn_, "cannot open the {} backend: {}", cfg_.backend, r.error().message);
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            return;
        }
        if (backend_->frame_bytes() > out_.slot_size()) {
            log::error("topic {} has {}-byte slots; a {}x{} RgbdFrame needs {} (set the topic's slot_size)",
                       out_.topic(), out_.slot_size(), backend_->camera_info().width,
                       backend_->camera_info().height, backend_->frame_bytes());
        }
        opened_ = true;
        next_ = std::chrono::steady_clock::now();
        log::info("{} -> {} at {} Hz{}{}", backend_->describe(), out_.topic(), cfg_.rate_hz,
                  backend_->self_paced() ? " (paced by the source)" : "",
                  cfg_.pace_topic.empty() || backend_->self_paced()
                      ? std::string()
                      : fmt::format(", at most {} frames ahead of {}", cfg_.pace_lead, cfg_.pace_topic));
    }

    NodeContext& ctx_;
    Config cfg_;
    Publisher<msgs::RgbdFrame> out_;
    std::unique_ptr<camera_driver::CameraBackend> backend_;
    std::chrono::steady_clock::duration period_;
    std::chrono::steady_clock::time_point next_;
    bool opened_ = false;
    bool ended_ = false;
    std::unique_ptr<ring::Reader> pace_in_;  ///< the pace topic, attached on first use
    /// A pace-topic stamp this far past the newest frame in flight is from an older timeline.
    static constexpr int64_t kPaceStampSlackNs = 500'000'000;
    std::deque<int64_t> in_flight_;   ///< capture stamps of frames sent and not yet covered
    int64_t pace_stamp_ = std::numeric_limits<int64_t>::min();  ///< newest pace-topic stamp taken
    uint64_t pace_timeouts_ = 0;      ///< frames let through without progress
    int32_t pace_writer_ = 0;         ///< the pace topic's writer when last looked at
    std::chrono::steady_clock::time_point pace_writer_checked_{};  ///< when pace_writer() last ran
    bool pace_off_ = false;           ///< the pace topic could not be attached
    log::Throttle warn_, open_warn_{std::chrono::seconds(10)}, pace_warn_{std::chrono::seconds(10)};
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::CameraDriver>(argc, argv); }
