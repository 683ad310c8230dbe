// dds_bridge: ring topics to DDS and DDS to ring topics, in ROS 2's wire conventions (topic
// rt/<name>, sensor_msgs::msg::dds_::Image_ etc., XCDR1, sensor QoS), on Eclipse Cyclone DDS.
// `send` topics are read from their rings and published as the ROS 2 messages a bag mirrors them
// on plus a holo_msgs/SlotMeta (nodes/dds_bridge/slot_codec.hpp); `receive` topics are rebuilt
// from those and written into rings in the project's own layout. The rings come from params, so
// the node declares no ports and opens them itself (the launch file lists them as reads/writes).
// Each bridged topic runs on a thread of its own; with the lockstep QoS the receiver's credits
// (slot_codec.hpp) bound the frames in flight. README.md says why for both.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "nodes/dds_bridge/dds_cdr.hpp"
#include "nodes/dds_bridge/slot_codec.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/ring/ring.hpp"

namespace holo {

namespace {
using Clock = std::chrono::steady_clock;
std::chrono::nanoseconds seconds(double s) { return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9)); }

/// "name" (same on both sides) or "dds_name:=ring_topic".
struct TopicMap {
    std::string dds;   ///< without rt/
    std::string ring;
};

std::vector<TopicMap> parse_topics(Params& p, std::string_view key) {
    std::vector<TopicMap> out;
    const auto items = p.get_list<std::string>(key, {});
    for (size_t i = 0; i < items.size(); ++i) {
        const std::string& s = items[i];
        const size_t at = s.find(":=");
        TopicMap m{s.substr(0, at), at == std::string::npos ? s : s.substr(at + 2)};
        if (auto n = dds::dds_topic_name(m.dds); !n)
            p.add_error(key, fmt::format("item {}: {}", i, n.error().message));
        if (auto n = ring::segment_name("x", m.ring); !n)
            p.add_error(key, fmt::format("item {}: ring topic '{}': {}", i, m.ring, n.error().message));
        out.push_back(std::move(m));
    }
    return out;
}
}  // namespace

class DdsBridge {
public:
    struct Config {
        uint32_t domain_id = 0;
        std::string config = HOLO_SOURCE_DIR "/configs/dds/loopback.xml";
        std::vector<TopicMap> send, receive;
        dds::Qos qos;
        std::string qos_name = "auto";  ///< auto: lockstep QoS when the rings are lockstep, else sensor
        std::optional<bool> lockstep;   ///< unset: the runtime's --lockstep decides
        uint32_t wait_for_readers = 0;
        double match_timeout_s = 10.0;
        double wait_timeout_s = 0.05;
        double lockstep_timeout_s = 10.0;
        /// Created by parse: a configuration Cyclone rejects is a configuration error.
        std::shared_ptr<dds::Participant> participant;

        static Result<Config> parse(Params& p) {
            Config c;
            c.domain_id = p.get("domain_id", c.domain_id, Range<uint32_t>{0, 232});
            c.config = p.get("config", c.config);
            c.send = parse_topics(p, "send");
            c.receive = parse_topics(p, "receive");
            c.qos_name = p.get_choice("qos", c.qos_name, {"auto", "sensor", "lockstep"});
            c.qos.depth = p.get("depth", c.qos.depth, Range<uint32_t>{1, 1000});
            const bool lockstep = p.get("lockstep", false);
            if (p.has("lockstep")) c.lockstep = lockstep;
            c.wait_for_readers = p.get("wait_for_readers", c.wait_for_readers, Range<uint32_t>{0, 64});
            c.match_timeout_s = p.get("match_timeout_s", c.match_timeout_s, Range<double>{0.0, 3600.0});
            c.wait_timeout_s = p.get("wait_timeout_s", c.wait_timeout_s, Range<double>{0.001, 10.0});
            c.lockstep_timeout_s = p.get("lockstep_timeout_s", c.lockstep_timeout_s, Range<double>{0.01, 3600.0});
            c.qos.max_blocking = std::chrono::milliseconds(static_cast<int64_t>(std::min(c.lockstep_timeout_s, 1.0) * 1000));
            if (c.send.empty() && c.receive.empty())
                p.add_error("send", "send and receive are both empty (list the ring topics to bridge)");
            const bool inline_xml = c.config.rfind("<", 0) == 0;
            if (!inline_xml) {
                if (FILE* f = std::fopen(c.config.c_str(), "r")) std::fclose(f);
                else p.add_error("config", fmt::format("cannot read Cyclone configuration '{}'", c.config));
            }
            if (auto r = p.finish(); !r) return r.error();
            auto pp = dds::Participant::create(c.domain_id, inline_xml ? c.config : "file://" + c.config);
            if (!pp) return make_error("{}: config: {}", p.location("config").str(), pp.error().message);
            c.participant = std::make_shared<dds::Participant>(std::move(pp.value()));
            return c;
        }
    };

    static std::vector<PortDecl> ports() { return {}; }

    DdsBridge(NodeContext& ctx, const Config& cfg);
    ~DdsBridge();
    void spin_once();

private:
    // Each bridged topic has a thread of its own: a topic whose reader holds it back (a lockstep
    // ring reader, or reliable DDS back-pressure) then never delays another. One thread sending
    // cam0/fg while it waits for the render side to take cam0's last frame, which the render side
    // cannot do before cam1's arrived, would hold the whole graph up.
    struct Outgoing {  // ring -> DDS
        TopicMap map;
        std::optional<ring::Reader> reader;
        bag::SlotType type;
        std::vector<dds_bridge::Part> parts;
        std::vector<dds::Writer> writers;   ///< one per part
        std::vector<dds::Bytes> encoded;
        bool matched = false;               ///< wait_for_readers reached (or given up)
        Clock::time_point first_try{};
        uint64_t sent = 0;
        std::optional<dds::Reader> credits;  ///< lockstep QoS: the receiver's frames written
        uint64_t credit = 0;                 ///< the latest of those
        uint64_t credit_offset = 0;          ///< frames counted as credited after a credit timeout
        std::atomic<uint64_t> dropped{0};   ///< handed to ctx_.count_dropped by the node's thread
        log::Throttle waiting{std::chrono::seconds(5)};
        log::Throttle bad;
        std::thread thread;
    };
    struct Incoming {  // DDS -> ring
        TopicMap map;
        std::optional<ring::Writer> writer;
        bag::SlotType type;
        std::vector<dds_bridge::Part> parts;
        std::vector<std::optional<dds::Reader>> readers;  ///< one per needed part
        std::optional<dds::WaitSet> waitset;
        std::optional<dds_bridge::Assembler> assembler;
        std::optional<dds::Writer> credits;  ///< lockstep QoS: frames written, for the sender
        std::optional<uint64_t> last_sender_frame;
        uint64_t lost = 0;                   ///< frames DDS lost whole (gaps in sender_frame)
        uint64_t incomplete_at_last = 0;     ///< assembler->incomplete() at the last delivery
        log::Throttle lost_log{std::chrono::seconds(5)};
        uint64_t written = 0;
        uint64_t incomplete_logged = 0;
        std::atomic<uint64_t> dropped{0};
        log::Throttle waiting{std::chrono::seconds(5)};
        log::Throttle bad;
        std::thread thread;
    };

    bool running() const { return !stop_.load(std::memory_order_relaxed) && !ctx_.stop_requested(); }
    void send_loop(Outgoing& o);
    void receive_loop(Incoming& in);
    bool open_outgoing(Outgoing& o);
    bool open_incoming(Incoming& in);
    bool ready_to_send(Outgoing& o);
    bool wait_for_credit(Outgoing& o);
    void forward(Outgoing& o, const ring::Sample& s);
    bool receive_some(Incoming& in);
    void deliver(Incoming& in, std::vector<dds::Bytes>&& parts);
    void count_lost(Incoming& in, const dds::Bytes& meta);
    template <typename T>
    void drop(T& entry, const char* what, const std::string& topic, const std::string& why) {
        entry.dropped.fetch_add(1, std::memory_order_relaxed);
        log::warn_throttled(entry.bad, "{} {}: {}; dropped", what, topic, why);
    }

    /// A frame a worker finished, for the node's thread to record as one frame (`holo node list`
    /// then counts bridged frames and shows the time each took).
    void finished(bool send, Clock::time_point since);
    struct Done {
        bool send;
        double ms;
    };

    NodeContext& ctx_;
    Config cfg_;
    bool lockstep_;
    std::mutex done_mu_;
    std::condition_variable done_cv_;
    std::deque<Done> done_;  ///< guarded by done_mu_
    std::shared_ptr<dds::Participant> participant_;
    std::deque<Outgoing> out_;  // deque: entries hold atomics, throttles and threads, which do not move
    std::deque<Incoming> in_;
    std::atomic<bool> stop_{false};
};

DdsBridge::DdsBridge(NodeContext& ctx, const Config& cfg)
    : ctx_(ctx), cfg_(cfg), lockstep_(cfg.lockstep.value_or(ctx.lockstep())), participant_(cfg.participant) {
    if (cfg_.qos_name == "auto")
        cfg_.qos.profile = lockstep_ ? dds::QosProfile::kLockstep : dds::QosProfile::kSensor;
    else
        cfg_.qos.profile = cfg_.qos_name == "lockstep" ? dds::QosProfile::kLockstep : dds::QosProfile::kSensor;
    for (const auto& m : cfg_.send) out_.emplace_back().map = m;
    for (const auto& m : cfg_.receive) in_.emplace_back().map = m;
    log::info("DDS domain {} ({}), {} QoS depth {}, {}: sending {}, receiving {}", cfg_.domain_id, cfg_.config,
              cfg_.qos.profile == dds::QosProfile::kSensor ? "sensor" : "lockstep", cfg_.qos.depth,
              lockstep_ ? "lockstep rings" : "live rings", out_.size(), in_.size());
    for (Outgoing& o : out_) o.thread = std::thread([this, &o] { send_loop(o); });
    for (Incoming& in : in_) in.thread = std::thread([this, &in] { receive_loop(in); });
}

DdsBridge::~DdsBridge() {
    stop_ = true;
    for (Outgoing& o : out_)
        if (o.thread.joinable()) o.thread.join();
    for (Incoming& in : in_)
        if (in.thread.joinable()) in.thread.join();
}

bool DdsBridge::open_outgoing(Outgoing& o) {
    auto st = ring::topic_stats(ctx_.shm_prefix(), o.map.ring);
    if (!st) {
        log::warn_throttled(o.waiting, "waiting for topic {}: {}", o.map.ring, st.error().message);
        return false;
    }
    auto r = ring::Reader::open(ctx_.shm_prefix(), o.map.ring, st->type,
                                lockstep_ ? ring::Mode::kLockstep : ring::Mode::kLive);
    if (!r) {
        log::warn_throttled(o.waiting, "cannot read topic {}: {}", o.map.ring, r.error().message);
        return false;
    }
    o.type = bag::SlotType{st->type.name, st->type.version, st->type.hash};
    o.parts = dds_bridge::parts_of(o.type);
    o.writers.clear();
    for (const auto& part : o.parts) {
        auto topic = dds::dds_topic_name(o.map.dds + part.suffix);
        auto type = dds::dds_type_name(part.ros_type);
        auto w = topic && type ? dds::Writer::create(*participant_, *topic, *type, cfg_.qos)
                               : Result<dds::Writer>(topic ? type.error() : topic.error());
        if (!w) {
            log::warn_throttled(o.waiting, "topic {}: {}", o.map.ring, w.error().message);
            o.writers.clear();
            return false;
        }
        o.writers.push_back(std::move(w.value()));
    }
    if (cfg_.qos.profile == dds::QosProfile::kLockstep) {
        auto c = dds::Reader::create(*participant_, "rt/" + o.map.dds + std::string(dds_bridge::kCreditSuffix),
                                     dds::dds_type_name(dds_bridge::kCreditType).value(), cfg_.qos);
        if (!c) {
            log::warn_throttled(o.waiting, "topic {}: {}", o.map.ring, c.error().message);
            o.writers.clear();
            return false;
        }
        o.credits.emplace(std::move(c.value()));
    }
    o.reader.emplace(std::move(r.value()));
    o.first_try = Clock::now();
    std::vector<std::string> suffixes;
    for (const auto& p : o.parts) suffixes.push_back(p.suffix);
    log::info("sending {} ({}) as rt/{}{{{}}}", o.map.ring, st->type.str(), o.map.dds, fmt::join(suffixes, ","));
    return true;
}

bool DdsBridge::open_incoming(Incoming& in) {
    auto st = ring::topic_stats(ctx_.shm_prefix(), in.map.ring);
    if (!st) {
        log::warn_throttled(in.waiting, "waiting for topic {}: {}", in.map.ring, st.error().message);
        return false;
    }
    ring::WriterOptions wo;
    wo.lockstep_timeout = seconds(cfg_.lockstep_timeout_s);
    wo.stop_flag = &stop_;
    auto w = ring::Writer::open(ctx_.shm_prefix(), in.map.ring, st->type, wo);
    if (!w) {
        log::warn_throttled(in.waiting, "cannot write topic {}: {}", in.map.ring, w.error().message);
        return false;
    }
    in.type = bag::SlotType{st->type.name, st->type.version, st->type.hash};
    in.parts = dds_bridge::parts_of(in.type);
    in.readers.clear();
    for (const auto& part : in.parts) {
        if (!part.needed) {
            in.readers.emplace_back();
            continue;
        }
        auto topic = dds::dds_topic_name(in.map.dds + part.suffix);
        auto type = dds::dds_type_name(part.ros_type);
        auto r = topic && type ? dds::Reader::create(*participant_, *topic, *type, cfg_.qos)
                               : Result<dds::Reader>(topic ? type.error() : topic.error());
        if (!r) {
            log::warn_throttled(in.waiting, "topic {}: {}", in.map.ring, r.error().message);
            in.readers.clear();
            return false;
        }
        in.readers.emplace_back(std::move(r.value()));
    }
    std::vector<const dds::Reader*> rs;
    for (const auto& r : in.readers)
        if (r) rs.push_back(&*r);
    auto ws = dds::WaitSet::create(*participant_, rs);
    if (!ws) {
        log::warn_throttled(in.waiting, "topic {}: {}", in.map.ring, ws.error().message);
        in.readers.clear();
        return false;
    }
    if (cfg_.qos.profile == dds::QosProfile::kLockstep) {
        auto c = dds::Writer::create(*participant_, "rt/" + in.map.dds + std::string(dds_bridge::kCreditSuffix),
                                     dds::dds_type_name(dds_bridge::kCreditType).value(), cfg_.qos);
        if (!c) {
            log::warn_throttled(in.waiting, "topic {}: {}", in.map.ring, c.error().message);
            in.readers.clear();
            return false;
        }
        in.credits.emplace(std::move(c.value()));
    }
    in.waitset.emplace(std::move(ws.value()));
    in.assembler.emplace(in.parts);
    in.writer.emplace(std::move(w.value()));
    log::info("receiving rt/{} into {} ({})", in.map.dds, in.map.ring, st->type.str());
    return true;
}

/// wait_for_readers: the first frame waits until that many readers matched each needed part
/// (a volatile topic gives a late reader nothing, and a lockstep run must lose no frame).
bool DdsBridge::ready_to_send(Outgoing& o) {
    if (o.matched || cfg_.wait_for_readers == 0) return o.matched = true;
    bool all = true;
    for (size_t i = 0; i < o.parts.size(); ++i)
        if (o.parts[i].needed && o.writers[i].matched() < cfg_.wait_for_readers) all = false;
    if (all) {
        log::info("{}: {} DDS reader(s) matched", o.map.ring, cfg_.wait_for_readers);
        return o.matched = true;
    }
    if (Clock::now() - o.first_try > seconds(cfg_.match_timeout_s)) {
        log::warn("{}: fewer than {} DDS reader(s) after {} s; sending anyway", o.map.ring, cfg_.wait_for_readers,
                  cfg_.match_timeout_s);
        return o.matched = true;
    }
    return false;
}

void DdsBridge::finished(bool send, Clock::time_point since) {
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - since).count();
    {
        std::lock_guard<std::mutex> lk(done_mu_);
        if (done_.size() >= 1000) done_.pop_front();  // the node's thread fell behind: keep the newest
        done_.push_back({send, ms});
    }
    done_cv_.notify_one();
}

void DdsBridge::forward(Outgoing& o, const ring::Sample& s) {
    const auto start = Clock::now();
    auto bytes = s.data();
    if (auto r = dds_bridge::encode(o.type, {reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, o.encoded,
                                    o.sent);
        !r)
        return drop(o, "frame of", o.map.ring, r.error().message);
    for (size_t i = 0; i < o.encoded.size(); ++i) {
        if (o.encoded[i].empty()) continue;
        const auto deadline = Clock::now() + seconds(cfg_.lockstep_timeout_s);
        // Live rings, or the sensor QoS: one attempt, the buffer moves into DDS (a live frame that
        // waited is stale). Lockstep rings with the lockstep QoS: a write blocks at most
        // max_blocking (DDS then owns and drops that copy); retry with a fresh copy up to the deadline.
        const bool retry = lockstep_ && cfg_.qos.profile == dds::QosProfile::kLockstep;
        for (;;) {
            auto r = o.writers[i].write(retry ? dds::Bytes(o.encoded[i]) : std::move(o.encoded[i]));
            if (r) break;
            if (!retry || !running() || Clock::now() > deadline)
                return drop(o, "frame of", o.map.ring, r.error().message);
        }
    }
    ++o.sent;
    finished(true, start);
}

/// Lockstep QoS: true once fewer than `depth` frames are in flight to the receiving bridge(s) (so
/// the next may be taken from the ring; a lockstep ring then holds the capture chain back as a
/// local reader would, a live one skips to the newest frame).
bool DdsBridge::wait_for_credit(Outgoing& o) {
    // No receiving bridge (only ROS 2 tools, or nobody): nothing to wait for.
    if (!o.credits || o.credits->matched() == 0) return true;
    const auto deadline = Clock::now() + seconds(cfg_.lockstep_timeout_s);
    while (running()) {
        while (auto b = o.credits->take())
            if (auto c = dds_bridge::decode_credit(*b)) o.credit = *c;
        if (o.sent < o.credit + o.credit_offset + cfg_.qos.depth) return true;
        if (Clock::now() > deadline) {
            log::warn_throttled(o.bad, "{}: no credit from the receiver for {} s ({} sent, {} written there); "
                                "counting afresh", o.map.ring, cfg_.lockstep_timeout_s, o.sent, o.credit);
            o.credit_offset = o.sent - o.credit;
            return true;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
}

void DdsBridge::send_loop(Outgoing& o) {
    const auto idle = seconds(cfg_.wait_timeout_s);
    while (running()) {
        if (!o.reader && !open_outgoing(o)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            continue;
        }
        if (!ready_to_send(o)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            continue;
        }
        if (!wait_for_credit(o)) continue;
        auto s = o.reader->wait(idle);
        if (s) forward(o, *s);
    }
}

/// Frames that lost every part never reach the assembler: the sender's frame counter shows them.
void DdsBridge::count_lost(Incoming& in, const dds::Bytes& meta) {
    auto m = dds_bridge::decode_meta(meta);
    if (!m) return;
    // The frames the assembler dropped as incomplete since the last delivery are in the gap too
    // and counted already.
    const uint64_t incomplete = in.assembler->incomplete();
    if (in.last_sender_frame && m->sender_frame > *in.last_sender_frame + 1) {
        const uint64_t gap = m->sender_frame - *in.last_sender_frame - 1;
        const uint64_t counted = incomplete - in.incomplete_at_last;
        if (gap > counted) {
            in.lost += gap - counted;
            in.dropped.fetch_add(gap - counted, std::memory_order_relaxed);
            log::warn_throttled(in.lost_log, "rt/{}: {} frame(s) lost whole in DDS ({} in all)", in.map.dds,
                                gap - counted, in.lost);
        }
    }
    in.last_sender_frame = m->sender_frame;  // a restarted sender counts from 0 again: no gap
    in.incomplete_at_last = incomplete;
}

void DdsBridge::deliver(Incoming& in, std::vector<dds::Bytes>&& parts) {
    const auto start = Clock::now();
    if (!parts.empty()) count_lost(in, parts.back());
    std::vector<const dds::Bytes*> ptrs;
    for (const auto& p : parts) ptrs.push_back(p.empty() ? nullptr : &p);
    // Lockstep rings: waits here (this topic's thread only) until every reader took the last frame.
    std::span<std::byte> slot = in.writer->acquire();
    if (slot.empty()) {
        if (running()) drop(in, "frame for", in.map.ring, "no free ring slot (lockstep readers did not take the last one)");
        return;
    }
    auto size = dds_bridge::decode(in.type, ptrs, slot);
    if (!size) return drop(in, "frame for", in.map.ring, size.error().message);  // the slot stays acquired for the next
    in.writer->commit(*size);
    ++in.written;
    if (in.credits)
        if (auto r = in.credits->write(dds_bridge::encode_credit(in.written)); !r)
            log::warn_throttled(in.bad, "{}: credit: {}", in.map.ring, r.error().message);
    finished(false, start);
}

/// Takes what DDS has for this topic; true when anything arrived.
bool DdsBridge::receive_some(Incoming& in) {
    bool any = false;
    for (size_t i = 0; i < in.readers.size(); ++i) {
        if (!in.readers[i]) continue;
        // Lockstep QoS: leave samples in DDS (whose full history holds the writer back) rather
        // than piling them up here.
        for (int k = 0; k < 64 && in.assembler->holding(i) < 4 && running(); ++k) {
            auto b = in.readers[i]->take();
            if (!b) break;
            any = true;
            if (auto frame = in.assembler->add(i, std::move(*b))) deliver(in, std::move(*frame));
        }
    }
    if (const uint64_t n = in.assembler->incomplete() + in.assembler->malformed(); n > in.incomplete_logged) {
        in.dropped.fetch_add(n - in.incomplete_logged, std::memory_order_relaxed);
        log::warn_throttled(in.bad, "rt/{}: {} frame(s) with parts missing or malformed ({} in all); dropped",
                            in.map.dds, n - in.incomplete_logged, n);
        in.incomplete_logged = n;
    }
    return any;
}

void DdsBridge::receive_loop(Incoming& in) {
    const auto idle = seconds(cfg_.wait_timeout_s);
    while (running()) {
        if (!in.writer && !open_incoming(in)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            continue;
        }
        if (!receive_some(in)) in.waitset->wait(idle);
    }
}

/// The node's own thread: hands the workers' drop counts to the runtime and records each frame a
/// worker finished as one frame of the node ("send" or "receive": encode and DDS writes, or the
/// ring slot wait, decode and commit).
void DdsBridge::spin_once() {
    for (Outgoing& o : out_)
        if (const uint64_t n = o.dropped.exchange(0, std::memory_order_relaxed)) ctx_.count_dropped(n);
    for (Incoming& in : in_)
        if (const uint64_t n = in.dropped.exchange(0, std::memory_order_relaxed)) ctx_.count_dropped(n);
    std::unique_lock<std::mutex> lk(done_mu_);
    done_cv_.wait_for(lk, seconds(cfg_.wait_timeout_s), [&] { return !done_.empty(); });
    if (done_.empty()) return;
    const Done d = done_.front();
    done_.pop_front();
    lk.unlock();
    ctx_.record_step(d.send ? "send" : "receive", d.ms);
}

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::DdsBridge>(argc, argv); }
