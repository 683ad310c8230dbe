// demo_relay: copies msgs::Blob frames from its input to its output, checking each checksum on the
// way (a corrupt frame is dropped, counted and logged with a throttle). The middle of the demo
// graph, and the node the hot-restart test restarts.

#include <chrono>
#include <cstring>

#include "msgs/test_pattern.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class DemoRelay {
public:
    struct Config {
        bool verify = true;          ///< recompute the checksum of every frame
        double wait_timeout_s = 0.1;

        static Result<Config> parse(Params& p) {
            Config c;
            c.verify = p.get("verify", c.verify);
            c.wait_timeout_s = p.get("wait_timeout_s", c.wait_timeout_s, Range<double>{0.001, 10.0});
            return p.result(c);
        }
    };

    static std::vector<PortDecl> ports() { return {input<msgs::Blob>("in"), output<msgs::Blob>("out")}; }

    DemoRelay(NodeContext& ctx, const Config& cfg)
        : ctx_(ctx), cfg_(cfg), in_(ctx.subscriber<msgs::Blob>("in")), out_(ctx.publisher<msgs::Blob>("out")) {}

    void spin_once() {
        auto s = in_.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double>(cfg_.wait_timeout_s)));
        if (!s) return;
        const msgs::Blob& b = s->msg();
        if (b.payload_offset < sizeof(msgs::Blob) || b.payload_offset > s->size() ||
            b.size > s->size() - b.payload_offset) {
            ctx_.count_dropped();
            log::warn_throttled(bad_, "frame seq {}: payload offset {} + size {} outside a {}-byte sample; dropped",
                                b.header.seq, b.payload_offset, b.size, s->size());
            return;
        }
        if (cfg_.verify) {
            auto t = ctx_.step("verify");
            const uint64_t sum = msgs::fnv1a({reinterpret_cast<const char*>(s->data() + b.payload_offset), b.size});
            if (sum != b.checksum) {
                ctx_.count_dropped();
                log::warn_throttled(bad_, "frame seq {}: checksum {:016x}, header says {:016x}; dropped",
                                    b.header.seq, sum, b.checksum);
                return;
            }
        }
        auto t = ctx_.step("copy");
        const size_t bytes = b.payload_offset + b.size;
        if (bytes > out_.slot_size()) {
            ctx_.count_dropped();
            log::warn_throttled(bad_, "frame seq {}: {} bytes do not fit {} ({}-byte slots); dropped", b.header.seq,
                                bytes, out_.topic(), out_.slot_size());
            return;
        }
        if (!out_.loan()) return;
        std::memcpy(out_.loaned_bytes().data(), s->data(), bytes);
        out_.commit(bytes);
    }

private:
    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::Blob> in_;
    Publisher<msgs::Blob> out_;
    log::Throttle bad_;
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::DemoRelay>(argc, argv); }
