// demo_publisher: publishes msgs::Blob test-pattern frames at a fixed rate, for the runtime's own
// demo and tests (README.md). The payload depends on the seq and carries an FNV-1a checksum, so
// every reader downstream can tell a torn or corrupted frame from a good one.

#include <chrono>
#include <thread>

#include "nodes/demo_publisher/blob_pattern.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class DemoPublisher {
public:
    struct Config {
        double rate_hz = 30.0;
        uint64_t payload_bytes = 64 * 1024;
        std::string frame_id = "demo";
        int64_t crash_after_frames = 0;  ///< fault injection for the respawn tests: abort() after N frames (0 = never)

        static Result<Config> parse(Params& p) {
            Config c;
            c.rate_hz = p.get("rate_hz", c.rate_hz, Range<double>{0.1, 10000.0});
            c.payload_bytes = p.get_bytes("payload_bytes", c.payload_bytes, {0, uint64_t{1} << 30});
            c.frame_id = p.get("frame_id", c.frame_id);
            if (c.frame_id.size() >= sizeof(msgs::Header::frame_id))
                p.add_error("frame_id", fmt::format("expected at most {} characters, found {}",
                                                    sizeof(msgs::Header::frame_id) - 1, c.frame_id.size()));
            c.crash_after_frames = p.get("crash_after_frames", c.crash_after_frames, Range<int64_t>{0, INT64_MAX});
            return p.result(c);
        }
    };

    static std::vector<PortDecl> ports() { return {output<msgs::Blob>("out")}; }

    DemoPublisher(NodeContext& ctx, const Config& cfg)
        : ctx_(ctx), cfg_(cfg), out_(ctx.publisher<msgs::Blob>("out")),
          period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>(1.0 / cfg.rate_hz))),
          next_(std::chrono::steady_clock::now()) {
        const size_t need = payload_offset() + cfg_.payload_bytes;
        if (need > out_.slot_size()) {
            log::warn("payload_bytes {} does not fit topic {} ({}-byte slots); sending {} bytes", cfg_.payload_bytes,
                      out_.topic(), out_.slot_size(), out_.slot_size() - payload_offset());
            cfg_.payload_bytes = out_.slot_size() - payload_offset();
        }
    }

    void spin_once() {
        // Sleep in short pieces so SIGTERM is seen within ~50 ms even at low rates.
        const auto now = std::chrono::steady_clock::now();
        if (now < next_) {
            std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(next_ - now, std::chrono::milliseconds(50)));
            return;
        }
        next_ += period_;
        if (next_ < now) next_ = now + period_;  // fell behind: skip, do not burst
        if (cfg_.crash_after_frames > 0 && seq_ >= static_cast<uint64_t>(cfg_.crash_after_frames)) {
            log::error("crash_after_frames {} reached: aborting (fault injection)", cfg_.crash_after_frames);
            std::abort();
        }
        msgs::Blob* m = out_.loan();
        if (!m) return;  // no free slot: the ring counted the drop
        std::span<std::byte> slot = out_.loaned_bytes();
        m->header.seq = seq_;
        m->header.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now().time_since_epoch()).count();
        msgs::set_frame_id(m->header, cfg_.frame_id);
        m->payload_offset = payload_offset();
        m->size = cfg_.payload_bytes;
        std::span<std::byte> payload = slot.subspan(m->payload_offset, m->size);
        {
            auto t = ctx_.step("fill");
            demo::fill_pattern(payload, seq_);
        }
        {
            auto t = ctx_.step("checksum");
            m->checksum = demo::checksum(payload);
        }
        out_.commit(m->payload_offset + m->size);
        ++seq_;
    }

private:
    static size_t payload_offset() { return (sizeof(msgs::Blob) + 63) & ~size_t{63}; }

    NodeContext& ctx_;
    Config cfg_;
    Publisher<msgs::Blob> out_;
    std::chrono::steady_clock::duration period_;
    std::chrono::steady_clock::time_point next_;
    uint64_t seq_ = 0;
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::DemoPublisher>(argc, argv); }
