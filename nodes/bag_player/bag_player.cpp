// bag_player: publishes the raw slots of a bag (docs/bag_format.md) onto rings, byte for byte,
// so a launch file can put it where a camera driver was. Live: at the recorded pace scaled by
// `rate`. Lockstep: as fast as the slowest lockstep reader takes frames and never faster (the
// ring's writer waits for them), which makes a replay through a lockstep graph deterministic.
// Topics come from the bag (types and slot sizes too), so the node declares no typed ports; rings
// the launcher did not create are created here and removed at exit.
//
// A bag that cannot be read to its end (a CRC mismatch, a chunk that does not decompress, a record
// cut short) is never a successful replay: the player stops at the damage, says what it had
// published (per topic, the pass, how far into the bag) and exits with kExitBagDamaged, also when
// looping (every pass would meet the same damage) and whatever `exit_at_end` says.

#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <set>

#include <fmt/ranges.h>

#include "shared/bag/bag.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/ring/ring.hpp"

namespace holo {

/// sysexits EX_DATAERR: the bag is damaged (the replay stopped at a read error).
inline constexpr int kExitBagDamaged = holo::kExitDataError;
/// Set when the replay stopped at a read error; main() turns a clean stop into kExitBagDamaged.
std::atomic<bool> g_bag_damaged{false};

class BagPlayer {
public:
    struct Config {
        std::string input;
        double rate = 1.0;
        bool loop = false;
        double start_s = 0.0;
        /// `lockstep` when given; unset, the node runtime's --lockstep flag (the launch file's
        /// `lockstep: true`, NodeContext::lockstep()) decides.
        std::optional<bool> lockstep;
        std::map<std::string, std::string> remap;
        std::set<std::string> topics;  ///< empty = every recorded topic
        uint32_t slot_count = 0;       ///< for rings the player creates; 0 = recommended
        uint32_t wait_for_readers = 0;
        double wait_for_readers_timeout_s = 10.0;
        double lockstep_timeout_s = 5.0;
        bool exit_at_end = true;
        /// Opened by parse: a missing or unreadable bag is a configuration error.
        std::shared_ptr<bag::mcap::Reader> bag;
        std::map<uint16_t, uint64_t> max_slot;  ///< raw channels without slot size metadata

        static Result<Config> parse(Params& p) {
            Config c;
            c.input = p.get<std::string>("input", "");
            c.rate = p.get("rate", c.rate, Range<double>{0.01, 1000.0});
            c.loop = p.get("loop", c.loop);
            c.start_s = p.get("start_s", c.start_s, Range<double>{0.0, 1e7});
            const bool lockstep = p.get("lockstep", false);  // read even when absent: the key is known
            if (p.has("lockstep")) c.lockstep = lockstep;
            for (const auto& r : p.get_list<std::string>("remap", {})) {
                size_t at = r.find(":=");
                if (at == std::string::npos || at == 0 || at + 2 == r.size())
                    p.add_error("remap", fmt::format("entries are 'from:=to', found '{}'", r));
                else
                    c.remap[r.substr(0, at)] = r.substr(at + 2);
            }
            for (auto& t : p.get_list<std::string>("topics", {})) c.topics.insert(t);
            c.slot_count = p.get("slot_count", c.slot_count, Range<uint32_t>{0, ring::kMaxSlots});
            c.wait_for_readers = p.get("wait_for_readers", c.wait_for_readers, Range<uint32_t>{0, ring::kMaxReaders});
            c.wait_for_readers_timeout_s = p.get("wait_for_readers_timeout_s", c.wait_for_readers_timeout_s, Range<double>{0.0, 3600.0});
            c.lockstep_timeout_s = p.get("lockstep_timeout_s", c.lockstep_timeout_s, Range<double>{0.001, 3600.0});
            c.exit_at_end = p.get("exit_at_end", c.exit_at_end);
            if (c.slot_count != 0 && c.slot_count < ring::kMinSlots)
                p.add_error("slot_count", fmt::format("must be 0 or {}..{}", ring::kMinSlots, ring::kMaxSlots));
            if (c.input.empty()) p.add_error("input", "is required (the .mcap bag to play)");
            if (auto r = p.finish(); !r) return r.error();
            auto b = bag::mcap::Reader::open(c.input);
            if (!b) return make_error("{}: input: {}", p.location("input").str(), b.error().message);
            c.bag = std::make_shared<bag::mcap::Reader>(std::move(b.value()));
            bool need_sizes = false;
            for (const auto& [id, ch] : c.bag->summary().channels)
                if (bag::slot_type(ch) && bag::slot_bytes(ch) == 0) need_sizes = true;
            if (need_sizes) {
                auto r = bag::read_slots(*c.bag, [&](const bag::SlotMessage& m) {
                    auto& s = c.max_slot[m.channel->id];
                    s = std::max<uint64_t>(s, m.slot.size());
                    return true;
                });
                if (!r) return make_error("{}: input: {}", p.location("input").str(), r.error().message);
            }
            // What the filters leave must be something, or a pass plays nothing (and a loop spins).
            std::set<std::string> recorded;
            for (const auto& [id, ch] : c.bag->summary().channels)
                if (bag::slot_type(ch)) recorded.insert(bag::slot_topic(ch));
            const std::string have = recorded.empty() ? "none" : fmt::format("{}", fmt::join(recorded, ", "));
            if (recorded.empty())
                return make_error("{}: input: {} holds no holo slot channel (encoding {}) to play{}",
                                  p.location("input").str(), c.input, bag::kSlotEncoding,
                                  c.bag->header().profile == "ros2"
                                      ? " (a ros2-profile bag, for ros2 bag play: holo bag play needs "
                                        "an x-holo recording)"
                                      : "");
            for (const auto& t : c.topics)
                if (!recorded.count(t))
                    return make_error("{}: topics: '{}' is not in {} (recorded: {})",
                                      p.location("topics").str(), t, c.input, have);
            if (const auto& st = c.bag->summary().statistics) {
                const double length_s = (st->message_end_time - st->message_start_time) * 1e-9;
                if (c.start_s > length_s)
                    return make_error("{}: start_s: {} s is past the end of {} ({:.3f} s long)",
                                      p.location("start_s").str(), c.start_s, c.input, length_s);
            }
            return c;
        }
    };

    static std::vector<PortDecl> ports() { return {}; }

    BagPlayer(NodeContext& ctx, const Config& cfg)
        : ctx_(ctx), cfg_(cfg), lockstep_(cfg.lockstep.value_or(ctx.lockstep())) {
        const auto& st = cfg_.bag->summary().statistics;
        first_time_ = st ? st->message_start_time : 0;
        start_time_ = first_time_ + static_cast<uint64_t>(cfg_.start_s * 1e9);
        log::info("playing {} ({}, rate {}, from +{} s{})", cfg_.input,
                  lockstep_ ? "lockstep" : "live", cfg_.rate, cfg_.start_s, cfg_.loop ? ", looping" : "");
    }

    ~BagPlayer() {
        if (!done_)  // stopped by SIGTERM/SIGINT (a loop ends only so)
            log::info("stopped in pass {} after {} full pass(es): {} frames published, {} dropped", passes_ + 1,
                      passes_, total_published(), total_dropped());
        for (auto& [id, out] : outputs_)
            if (out.writer)
                log::info("{}: {} published, {} dropped", out.topic, out.published, out.dropped);
        outputs_.clear();  // detach before removing what we created
        for (const auto& t : created_) (void)ring::remove_segment(ctx_.shm_prefix(), t);
    }

    void spin_once() {
        if (done_) {
            struct timespec ts{0, 50'000'000};
            nanosleep(&ts, nullptr);
            return;
        }
        base_log_ = -1;
        pass_published_ = 0;
        auto r = bag::read_slots(*cfg_.bag, [&](const bag::SlotMessage& m) { return play(m); }, start_time_);
        if (!r) {
            g_bag_damaged = true;
            log::error("{}: read error in pass {} after {} frame(s) of it, {} in all, up to +{:.3f} s into "
                       "the bag: {}; stopping (exit status {}){}", cfg_.input, passes_ + 1, pass_published_,
                       total_published(), last_played_s_, r.error().message, kExitBagDamaged,
                       cfg_.loop ? ", not looping into the same damage" : "");
            finish();
            return;
        }
        if (ctx_.stop_requested()) return;  // cut short: not a full pass
        ++passes_;
        if (cfg_.loop && pass_published_ == 0) {
            // Every frame was dropped (slots too small, lockstep readers gone): looping would spin.
            log::error("{}: pass {} published nothing ({} dropped); stopping the loop", cfg_.input, passes_,
                       total_dropped());
            g_bag_damaged = true;
            finish();
            return;
        }
        if (!cfg_.loop) finish();
    }

private:
    struct Output {
        std::string topic;
        std::optional<ring::Writer> writer;  ///< empty: the topic could not be opened (skipped)
        uint64_t published = 0;
        uint64_t dropped = 0;
    };

    static int64_t now_ns() {
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
    }
    static std::chrono::nanoseconds seconds(double s) {
        return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9));
    }

    bool play(const bag::SlotMessage& m) {
        if (ctx_.stop_requested()) return false;
        if (!cfg_.topics.empty() && !cfg_.topics.count(std::string(m.topic))) return true;
        Output& out = output_for(m);
        if (!out.writer) return true;
        if (!lockstep_ && !pace(m.log_time)) return false;
        auto step = ctx_.step("publish");
        if (m.slot.size() > out.writer->slot_size()) {
            ++out.dropped;
            ctx_.count_dropped();
            log::warn_throttled(drop_log_, "{}: a {}-byte slot does not fit {}-byte ring slots; dropped",
                                out.topic, m.slot.size(), out.writer->slot_size());
            return true;
        }
        std::span<std::byte> slot = out.writer->acquire(seconds(cfg_.lockstep_timeout_s));
        if (slot.empty()) {
            if (ctx_.stop_requested()) return false;
            ++out.dropped;
            ctx_.count_dropped();
            log::warn_throttled(drop_log_, "{}: no free slot ({}); frame dropped", out.topic,
                                lockstep_ ? "lockstep readers timed out" : "all slots pinned");
            return true;
        }
        std::memcpy(slot.data(), m.slot.data(), m.slot.size());
        out.writer->commit(m.slot.size());
        ++out.published;
        ++pass_published_;
        last_played_s_ = (static_cast<double>(m.log_time) - static_cast<double>(first_time_)) * 1e-9;
        return true;
    }

    /// Sleeps until the recorded gap (scaled by rate) has passed; false when stopped meanwhile.
    bool pace(uint64_t log_time) {
        int64_t now = now_ns();
        if (base_log_ < 0) {
            base_log_ = static_cast<int64_t>(log_time);
            base_wall_ = now;
            return true;
        }
        int64_t gap = static_cast<int64_t>(log_time) - base_log_;
        int64_t target = base_wall_ + static_cast<int64_t>(std::max<int64_t>(gap, 0) / cfg_.rate);
        while (now < target) {
            if (ctx_.stop_requested()) return false;
            int64_t step = std::min<int64_t>(target - now, 50'000'000);
            struct timespec ts{0, static_cast<long>(step)};
            nanosleep(&ts, nullptr);
            now = now_ns();
        }
        return true;
    }

    Output& output_for(const bag::SlotMessage& m) {
        auto it = outputs_.find(m.channel->id);
        if (it != outputs_.end()) return it->second;
        Output& out = outputs_[m.channel->id];
        std::string topic(m.topic);
        if (auto r = cfg_.remap.find(topic); r != cfg_.remap.end()) topic = r->second;
        out.topic = topic;
        ring::TypeId type{m.type.name, m.type.version, m.type.hash};
        const std::string& prefix = ctx_.shm_prefix();
        if (!ring::topic_stats(prefix, topic)) {
            uint64_t size = bag::slot_bytes(*m.channel);
            if (size == 0) size = cfg_.max_slot.count(m.channel->id) ? cfg_.max_slot.at(m.channel->id) : m.slot.size();
            ring::TopicSpec spec{topic, type, size,
                                 cfg_.slot_count ? cfg_.slot_count : ring::recommended_slot_count(4)};
            if (auto c = ring::create_segment(prefix, spec); !c) {
                log::error("{}: cannot create the ring: {}; its frames are skipped", topic, c.error().message);
                return out;
            }
            created_.push_back(topic);
        }
        ring::WriterOptions wopt;
        // A lockstep publish can wait on a stalled reader for lockstep_timeout_s; the ring polls
        // the runtime's stop flag while it waits, so SIGTERM still stops the node at once.
        wopt.stop_flag = ctx_.stop_flag();
        auto w = ring::Writer::open(prefix, topic, type, wopt);
        if (!w) {
            log::error("{}: {}; its frames are skipped", topic, w.error().message);
            return out;
        }
        out.writer.emplace(std::move(w.value()));
        if (cfg_.wait_for_readers > 0) {
            int64_t deadline = now_ns() + static_cast<int64_t>(cfg_.wait_for_readers_timeout_s * 1e9);
            while (out.writer->lockstep_readers() < cfg_.wait_for_readers && now_ns() < deadline &&
                   !ctx_.stop_requested()) {
                struct timespec ts{0, 5'000'000};
                nanosleep(&ts, nullptr);
            }
            if (out.writer->lockstep_readers() < cfg_.wait_for_readers)
                log::warn("{}: {} of {} lockstep readers attached; playing anyway", topic,
                          out.writer->lockstep_readers(), cfg_.wait_for_readers);
        }
        log::info("publishing {} on {}", m.type.name, topic);
        return out;
    }

    uint64_t total_published() const {
        uint64_t n = 0;
        for (const auto& [id, out] : outputs_) n += out.published;
        return n;
    }
    uint64_t total_dropped() const {
        uint64_t n = 0;
        for (const auto& [id, out] : outputs_) n += out.dropped;
        return n;
    }

    /// End of the bag (or of the replay, at a read error): in lockstep, hand the last frames over
    /// before leaving; then stop. A damaged bag always stops the node (main() exits non-zero).
    void finish() {
        done_ = true;
        if (lockstep_)
            for (auto& [id, out] : outputs_)
                if (out.writer && out.published > 0 && out.writer->lockstep_readers() > 0)
                    (void)out.writer->acquire(seconds(cfg_.lockstep_timeout_s));
        if (g_bag_damaged)
            log::error("replay incomplete after {} full pass(es): {} frames published, {} dropped",
                       passes_, total_published(), total_dropped());
        else
            log::info("end of bag after {} pass(es), {} frames published, {} dropped", passes_,
                      total_published(), total_dropped());
        if (cfg_.exit_at_end || g_bag_damaged) ::raise(SIGTERM);  // the node runtime's clean stop
    }

    NodeContext& ctx_;
    Config cfg_;
    bool lockstep_;
    uint64_t first_time_ = 0;  ///< log time of the bag's first message (statistics; 0 without)
    uint64_t start_time_ = 0;
    uint64_t pass_published_ = 0;
    double last_played_s_ = 0;  ///< log time of the last published frame, s after first_time_
    int64_t base_log_ = -1;
    int64_t base_wall_ = 0;
    std::map<uint16_t, Output> outputs_;
    std::vector<std::string> created_;
    uint64_t passes_ = 0;
    bool done_ = false;
    log::Throttle drop_log_;
};

}  // namespace holo

int main(int argc, char** argv) {
    const int code = holo::run_node<holo::BagPlayer>(argc, argv);
    return code == 0 && holo::g_bag_damaged ? holo::kExitBagDamaged : code;
}
