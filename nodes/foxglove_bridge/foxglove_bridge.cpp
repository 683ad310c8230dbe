// foxglove_bridge: a Foxglove WebSocket server (foxglove.websocket.v1) showing ring topics live.
// Each ring topic in `topics` becomes the ROS 2 channels a bag mirrors it on (cdr / ros2msg,
// nodes/foxglove_bridge/channels.hpp), advertised once its ring exists; a NodeTiming topic becomes
// a plottable holo_msgs/msg/NodeTiming channel. The rings are read live (newest wins, the bridge
// never holds a writer back), a frame is encoded only when some client subscribes to one of its
// channels, and a slow client loses frames rather than slowing anything (server.hpp). The rings
// come from params, so the node declares no ports and opens them itself (reads: in the launch file).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "nodes/foxglove_bridge/channels.hpp"
#include "nodes/foxglove_bridge/server.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/ring/ring.hpp"

namespace holo {

namespace {
using Clock = std::chrono::steady_clock;
std::chrono::nanoseconds seconds(double s) { return std::chrono::nanoseconds(static_cast<int64_t>(s * 1e9)); }
uint64_t wall_ns() {
    return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch()).count());
}
}  // namespace

class FoxgloveBridge {
public:
    struct Config {
        std::string host = "127.0.0.1";
        uint32_t port = 8765;
        std::vector<std::string> topics;
        double max_client_buffer_mb = 32.0;
        double max_queued_mb = 64.0;
        double wait_timeout_s = 0.05;
        foxglove::PreviewOptions preview;
        /// Created by parse: an address that does not bind is a configuration error.
        std::shared_ptr<foxglove::Server> server;

        static Result<Config> parse(Params& p) {
            Config c;
            c.host = p.get("host", c.host);
            c.port = p.get("port", c.port, Range<uint32_t>{0, 65535});
            c.topics = p.get_list<std::string>("topics", {});
            c.max_client_buffer_mb = p.get("max_client_buffer_mb", c.max_client_buffer_mb, Range<double>{0.1, 4096.0});
            c.max_queued_mb = p.get("max_queued_mb", c.max_queued_mb, Range<double>{0.1, 4096.0});
            c.wait_timeout_s = p.get("wait_timeout_s", c.wait_timeout_s, Range<double>{0.001, 10.0});
            c.preview.enabled = p.get("preview_rgb8", c.preview.enabled);
            c.preview.exposure = p.get("preview_exposure", c.preview.exposure, Range<float>{1e-6f, 1e6f});
            if (c.topics.empty()) p.add_error("topics", "no topics (list the ring topics to show)");
            for (size_t i = 0; i < c.topics.size(); ++i)
                if (auto n = ring::segment_name("x", c.topics[i]); !n)
                    p.add_error("topics", fmt::format("item {}: ring topic '{}': {}", i, c.topics[i], n.error().message));
            if (auto r = p.finish(); !r) return r.error();
            foxglove::ServerOptions o;
            o.host = c.host;
            o.port = static_cast<uint16_t>(c.port);
            o.max_client_buffer = static_cast<size_t>(c.max_client_buffer_mb * 1024 * 1024);
            o.max_queued = static_cast<size_t>(c.max_queued_mb * 1024 * 1024);
            auto s = foxglove::Server::start(o);
            if (!s) return make_error("{}: {}", p.location(c.host == "127.0.0.1" ? "port" : "host").str(), s.error().message);
            c.server = std::move(s.value());
            return c;
        }
    };

    static std::vector<PortDecl> ports() { return {}; }

    FoxgloveBridge(NodeContext& ctx, const Config& cfg) : ctx_(ctx), cfg_(cfg), server_(cfg.server) {
        log::info("Foxglove WebSocket server listening on ws://{}:{} ({} topics)", cfg_.host, server_->port(),
                  cfg_.topics.size());
        for (const auto& t : cfg_.topics) topics_.emplace_back().ring = t;
        for (Topic& t : topics_) t.thread = std::thread([this, &t] { loop(t); });
    }
    ~FoxgloveBridge() {
        stop_ = true;
        for (Topic& t : topics_)
            if (t.thread.joinable()) t.thread.join();
        const auto st = server_->stats();
        log::info("Foxglove server: {} connection(s), {} messages ({:.1f} MB) sent, {} dropped for slow clients, "
                  "{} while the I/O thread was behind, {} bad client messages", st.connections, st.messages_sent,
                  double(st.bytes_sent) / 1e6, st.dropped_slow, st.dropped_busy, st.bad_client_messages);
        server_.reset();
    }

    /// The node's own thread: hands drop counts to the runtime and records each encoded frame.
    void spin_once() {
        uint64_t dropped = server_->take_dropped();
        for (Topic& t : topics_) dropped += t.dropped.exchange(0, std::memory_order_relaxed);
        if (dropped) ctx_.count_dropped(dropped);
        std::unique_lock<std::mutex> lk(done_mu_);
        done_cv_.wait_for(lk, seconds(cfg_.wait_timeout_s), [&] { return !done_.empty(); });
        if (done_.empty()) return;
        const double ms = done_.front();
        done_.pop_front();
        lk.unlock();
        ctx_.record_step("encode", ms);
    }

private:
    struct Topic {
        std::string ring;
        std::optional<ring::Reader> reader;
        bag::SlotType type;
        std::vector<uint32_t> channels;  ///< server channel id per part
        std::vector<foxglove::Bytes> encoded;
        bool unsupported = false;
        std::atomic<uint64_t> dropped{0};
        log::Throttle waiting{std::chrono::seconds(5)};
        log::Throttle bad;
        std::thread thread;
    };

    bool running() const { return !stop_.load(std::memory_order_relaxed) && !ctx_.stop_requested(); }

    bool open(Topic& t) {
        auto st = ring::topic_stats(ctx_.shm_prefix(), t.ring);
        if (!st) {
            log::warn_throttled(t.waiting, "waiting for topic {}: {}", t.ring, st.error().message);
            return false;
        }
        t.type = bag::SlotType{st->type.name, st->type.version, st->type.hash};
        const auto specs = foxglove::channels_of(t.type, t.ring, cfg_.preview);
        if (specs.empty()) {
            log::warn("topic {} ({}) has no ROS 2 message this bridge can show; not advertised", t.ring, st->type.str());
            t.unsupported = true;
            return false;
        }
        auto r = ring::Reader::open(ctx_.shm_prefix(), t.ring, st->type, ring::Mode::kLive);
        if (!r) {
            log::warn_throttled(t.waiting, "cannot read topic {}: {}", t.ring, r.error().message);
            return false;
        }
        t.reader.emplace(std::move(r.value()));
        std::vector<std::string> names;
        for (const auto& s : specs) {
            const uint32_t id = server_->add_channel(
                foxglove::Channel{0, s.topic, "cdr", s.schema_name, s.schema, "ros2msg"});
            if (id == 0) log::warn("topic {}: no channel id left for {}", t.ring, s.topic);
            t.channels.push_back(id);
            names.push_back(fmt::format("{} ({})", s.topic, s.schema_name));
        }
        log::info("advertising {} ({}) as {}", t.ring, st->type.str(), fmt::join(names, ", "));
        return true;
    }

    void forward(Topic& t, const ring::Sample& s) {
        uint64_t wanted = 0;
        for (size_t i = 0; i < t.channels.size(); ++i)
            if (server_->subscribed(t.channels[i])) wanted |= i < 64 ? uint64_t{1} << i : 0;
        if (!wanted) return;  // nobody looks: no encode work
        const auto start = Clock::now();
        const uint64_t ts = wall_ns();
        auto bytes = s.data();
        if (auto r = foxglove::encode(t.type, {reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, t.encoded, cfg_.preview, wanted);
            !r) {
            t.dropped.fetch_add(1, std::memory_order_relaxed);
            log::warn_throttled(t.bad, "frame of {}: {}; dropped", t.ring, r.error().message);
            return;
        }
        for (size_t i = 0; i < t.encoded.size() && i < t.channels.size(); ++i) {
            if (t.encoded[i].empty() || !server_->subscribed(t.channels[i])) continue;
            server_->publish(t.channels[i], ts, std::make_shared<const foxglove::Bytes>(std::move(t.encoded[i])));
            t.encoded[i] = {};
        }
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
        {
            std::lock_guard<std::mutex> lk(done_mu_);
            if (done_.size() >= 1000) done_.pop_front();
            done_.push_back(ms);
        }
        done_cv_.notify_one();
    }

    void loop(Topic& t) {
        const auto idle = seconds(cfg_.wait_timeout_s);
        while (running()) {
            if (t.unsupported) {
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
                continue;
            }
            if (!t.reader && !open(t)) {
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
                continue;
            }
            if (auto s = t.reader->wait(idle)) forward(t, *s);
        }
    }

    NodeContext& ctx_;
    Config cfg_;
    std::shared_ptr<foxglove::Server> server_;
    std::deque<Topic> topics_;  // deque: entries hold atomics and threads, which do not move
    std::mutex done_mu_;
    std::condition_variable done_cv_;
    std::deque<double> done_;  ///< ms per encoded frame, guarded by done_mu_
    std::atomic<bool> stop_{false};
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::FoxgloveBridge>(argc, argv); }
