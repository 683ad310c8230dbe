// bag_recorder: records ring topics into an MCAP bag (docs/bag_format.md): every slot byte for
// byte on a raw channel, plus its ROS 2 mirror channels, with calibration and the launch file
// attached. It subscribes to topics of any type (the type comes from the segment header), so it
// declares no typed ports and opens its rings itself, waiting for topics that do not exist yet.
// Nothing is lost silently: in lockstep it reads every frame; in live mode the frames the ring
// skipped are counted per topic, logged (throttled) and stored in the bag's metadata at the end.
// `profile: ros2` writes a bag for ROS 2 tools instead (shared/bag/ros2_bag.hpp): only cdr
// channels, wall-clock stamps, NaN unknown depth, /tf_static and /tf; no raw slots.

#include <time.h>

#include <chrono>
#include <deque>
#include <memory>

#include "shared/bag/bag.hpp"
#include "shared/bag/ros2_bag.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/ring/ring.hpp"

namespace holo {

class BagRecorder {
public:
    struct Config {
        std::string output;
        std::vector<std::string> topics;
        std::string profile = "x-holo";
        std::string compression = "zstd";
        uint64_t chunk_size = 4u << 20;
        /// `lockstep` when given; unset, the node runtime's --lockstep flag (the launch file's
        /// `lockstep: true`, NodeContext::lockstep()) decides.
        std::optional<bool> lockstep;
        bool ros_mirror = true;
        bool background = false;
        std::vector<std::string> attach;
        std::string launch_file;
        double wait_timeout_s = 0.05;
        /// Opened by parse: an output that cannot be created is a configuration error. One of the
        /// two, by `profile`.
        std::shared_ptr<bag::BagWriter> writer;
        std::shared_ptr<bag::Ros2BagWriter> ros2;
        /// CLOCK_REALTIME - CLOCK_MONOTONIC when the output was opened (holo.clock metadata).
        int64_t wall_offset_ns = 0;

        static Result<Config> parse(Params& p) {
            Config c;
            c.output = p.get<std::string>("output", "");
            c.topics = p.get_list<std::string>("topics", {});
            c.profile = p.get_choice("profile", c.profile, {"x-holo", "ros2"});
            c.compression = p.get_choice("compression", c.compression, {"none", "lz4", "zstd"});
            c.chunk_size = p.get_bytes("chunk_size", c.chunk_size, {64u << 10, 1ull << 30});
            const bool lockstep = p.get("lockstep", false);  // read even when absent: the key is known
            if (p.has("lockstep")) c.lockstep = lockstep;
            c.ros_mirror = p.get("ros_mirror", c.ros_mirror);
            c.background = p.get("background", c.background);
            c.attach = p.get_list<std::string>("attach", {});
            c.launch_file = p.get<std::string>("launch_file", "");
            c.wait_timeout_s = p.get("wait_timeout_s", c.wait_timeout_s, Range<double>{0.001, 10.0});
            if (c.profile == "ros2" && !c.ros_mirror)
                p.add_error("ros_mirror", "false: a ros2-profile bag is nothing but the ROS 2 messages");
            if (c.output.empty()) p.add_error("output", "is required (the .mcap file to write)");
            if (c.topics.empty()) p.add_error("topics", "is required (a list of ring topics)");
            if (auto r = p.finish(); !r) return r.error();

            bag::mcap::WriterOptions mo;
            mo.compression = mcap_compression(c.compression);
            mo.chunk_size = c.chunk_size;
            mo.library = "holo bag_recorder";
            mo.background = c.background;
            c.wall_offset_ns = bag::realtime_minus_monotonic_ns();
            if (c.profile == "ros2") {
                auto w = bag::Ros2BagWriter::create(c.output, {mo, c.wall_offset_ns});
                if (!w) return make_error("{}: output: {}", p.location("output").str(), w.error().message);
                c.ros2 = std::move(w.value());
            } else {
                bag::BagWriter::Options opt;
                opt.mcap = mo;
                opt.ros_mirror = c.ros_mirror;
                auto w = bag::BagWriter::create(c.output, opt);
                if (!w) return make_error("{}: output: {}", p.location("output").str(), w.error().message);
                c.writer = std::move(w.value());
            }
            std::vector<std::string> files = c.attach;
            if (!c.launch_file.empty()) files.push_back(c.launch_file);
            for (const auto& f : files)
                if (auto a = c.writer ? c.writer->attach_file(f) : c.ros2->attach_file(f); !a)
                    return make_error("{}: attach: {}", p.location("attach").str(), a.error().message);
            // Written now, not at the end: a killed recording keeps it (holo bag recover), and
            // `holo bag export` needs it to put the monotonic stamps on the wall clock.
            auto clock = bag::clock_metadata(c.wall_offset_ns);
            if (auto m = c.writer ? c.writer->add_metadata(std::string(bag::kClockMetadata), clock)
                                  : c.ros2->add_metadata(std::string(bag::kClockMetadata), clock);
                !m)
                return make_error("{}: output: {}", p.location("output").str(), m.error().message);
            return c;
        }
    };

    static std::vector<PortDecl> ports() { return {}; }

    BagRecorder(NodeContext& ctx, const Config& cfg)
        : ctx_(ctx), cfg_(cfg), lockstep_(cfg.lockstep.value_or(ctx.lockstep())), bag_(cfg.writer),
          ros2_(cfg.ros2) {
        for (const auto& t : cfg_.topics) topics_.emplace_back().name = t;  // deque: Topic holds throttles, which do not move
        start_ns_ = now_ns();
        log::info("recording {} topic(s) to {} (profile {}, {}, {})", topics_.size(), cfg_.output,
                  cfg_.profile, cfg_.compression, lockstep_ ? "lockstep" : "live");
    }

    ~BagRecorder() {
        bag::mcap::StringMap m{{"node", ctx_.name()},
                          {"mode", lockstep_ ? "lockstep" : "live"},
                          {"profile", cfg_.profile},
                          {"start_ns", std::to_string(start_ns_)},
                          {"end_ns", std::to_string(now_ns())}};
        uint64_t missed = 0;
        for (const Topic& t : topics_) {
            uint64_t miss = t.reader ? t.reader->missed() : 0;
            missed += miss;
            m[t.name + ".recorded"] = std::to_string(t.recorded);
            m[t.name + ".missed"] = std::to_string(miss);
            m[t.name + ".malformed"] = std::to_string(malformed(t));
            if (ros2_ && t.handle) {
                const auto& st = ros2_->stats(*t.handle);
                m[t.name + ".no_ros_type"] = std::to_string(st.no_ros_type);
                m[t.name + ".nan_pixels"] = std::to_string(st.nan_pixels);
            }
            log::info("{}: {} recorded, {} missed by the ring", t.name, t.recorded, miss);
        }
        if (auto r = bag_ ? bag_->add_metadata("holo.recording", std::move(m))
                          : ros2_->add_metadata("holo.recording", std::move(m));
            !r)
            log::error("metadata: {}", r.error().message);
        if (auto r = bag_ ? bag_->close() : ros2_->close(); !r)
            log::error("closing {}: {}", cfg_.output, r.error().message);
        else log::info("wrote {} ({} frames missed)", cfg_.output, missed);
    }

    void spin_once() {
        bool any = false;
        for (Topic& t : topics_) {
            if (!t.reader && !open(t)) continue;
            // Drain without blocking so one busy topic cannot starve the others.
            for (int k = 0; k < 64; ++k) {
                auto s = t.reader->wait(std::chrono::nanoseconds(0));
                if (!s) break;
                record(t, *s);
                any = true;
            }
            report_misses(t);
        }
        if (any) return;
        // Nothing new anywhere: sleep on one ring (rotating) so an idle recorder costs nothing.
        for (size_t k = 0; k < topics_.size(); ++k) {
            Topic& t = topics_[(next_wait_ + k) % topics_.size()];
            if (!t.reader) continue;
            next_wait_ = (next_wait_ + k + 1) % topics_.size();
            if (auto s = t.reader->wait(timeout())) record(t, *s);
            return;
        }
        struct timespec ts{0, static_cast<long>(cfg_.wait_timeout_s * 1e9)};
        nanosleep(&ts, nullptr);
    }

private:
    struct Topic {
        std::string name;
        std::optional<ring::Reader> reader;
        std::optional<size_t> handle;
        uint64_t recorded = 0;
        uint64_t missed_reported = 0;
        log::Throttle waiting{std::chrono::seconds(5)};
        log::Throttle miss_log{std::chrono::seconds(2)};
    };
    using mcap_compression_t = bag::mcap::Compression;
    static mcap_compression_t mcap_compression(const std::string& s) {
        return bag::mcap::parse_compression(s).value();
    }
    static int64_t now_ns() {
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
    }
    std::chrono::nanoseconds timeout() const {
        return std::chrono::nanoseconds(static_cast<int64_t>(cfg_.wait_timeout_s * 1e9));
    }

    bool open(Topic& t) {
        auto st = ring::topic_stats(ctx_.shm_prefix(), t.name);
        if (!st) {
            log::warn_throttled(t.waiting, "waiting for topic {}: {}", t.name, st.error().message);
            return false;
        }
        auto r = ring::Reader::open(ctx_.shm_prefix(), t.name, st->type,
                                    lockstep_ ? ring::Mode::kLockstep : ring::Mode::kLive);
        if (!r) {
            log::warn_throttled(t.waiting, "cannot read topic {}: {}", t.name, r.error().message);
            return false;
        }
        if (!t.handle) {
            bag::SlotType type{st->type.name, st->type.version, st->type.hash};
            auto h = bag_ ? bag_->add_topic(t.name, type, st->slot_size) : ros2_->add_topic(t.name, type);
            if (!h) {
                log::warn_throttled(t.waiting, "topic {}: {}", t.name, h.error().message);
                return false;
            }
            t.handle = h.value();
            if (ros2_ && !ros2_->has_ros_type(*t.handle))
                log::warn("{}: {} has no ROS 2 message type; a ros2-profile bag leaves it out "
                          "(record the x-holo profile to keep it)", t.name, st->type.str());
        }
        t.reader.emplace(std::move(r.value()));
        log::info("recording {} ({}, {}-byte slots)", t.name, st->type.str(), st->slot_size);
        return true;
    }

    void record(Topic& t, const ring::Sample& s) {
        auto step = ctx_.step("write");
        auto bytes = s.data();
        bag::mcap::ByteSpan slot(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
        // log_time = the ring's commit time: one clock for every topic, taken by the writer.
        const uint64_t log_time = static_cast<uint64_t>(s.publish_ns());
        if (auto r = bag_ ? bag_->write_slot(*t.handle, log_time, slot) : ros2_->write_slot(*t.handle, log_time, slot);
            !r) {
            ctx_.count_dropped();
            log::warn_throttled(write_fail_, "{}: frame {} not recorded: {}", t.name, s.seq(),
                                r.error().message);
            return;
        }
        ++t.recorded;
    }

    uint64_t malformed(const Topic& t) const {
        if (!t.handle) return 0;
        return bag_ ? bag_->stats(*t.handle).malformed : ros2_->stats(*t.handle).malformed;
    }

    void report_misses(Topic& t) {
        uint64_t missed = t.reader->missed();
        if (missed == t.missed_reported) return;
        if (t.miss_log.allow()) {
            log::warn("{}: the ring skipped {} frame(s) the recorder did not keep up with ({} in all)",
                      t.name, missed - t.missed_reported, missed);
            t.missed_reported = missed;
        }
    }

    NodeContext& ctx_;
    Config cfg_;
    bool lockstep_;
    std::shared_ptr<bag::BagWriter> bag_;      ///< profile x-holo
    std::shared_ptr<bag::Ros2BagWriter> ros2_;  ///< profile ros2
    std::deque<Topic> topics_;
    size_t next_wait_ = 0;
    int64_t start_ns_ = 0;
    log::Throttle write_fail_;
};

}  // namespace holo

int main(int argc, char** argv) {
    return holo::run_node<holo::BagRecorder>(argc, argv);
}
