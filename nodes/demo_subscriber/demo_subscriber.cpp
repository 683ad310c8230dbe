// demo_subscriber: reads msgs::Blob frames, checks every checksum, and prints once per
// report period the frame rate, the last seq, frames skipped (newest wins) and bad frames. The
// end of the demo graph (launch/demo.yaml), whose output the README shows.

#include <chrono>

#include "msgs/test_pattern.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class DemoSubscriber {
public:
    struct Config {
        double report_period_s = 1.0;
        bool verify = true;

        static Result<Config> parse(Params& p) {
            Config c;
            c.report_period_s = p.get("report_period_s", c.report_period_s, Range<double>{0.05, 3600.0});
            c.verify = p.get("verify", c.verify);
            return p.result(c);
        }
    };

    static std::vector<PortDecl> ports() { return {input<msgs::Blob>("in")}; }

    DemoSubscriber(NodeContext& ctx, const Config& cfg)
        : ctx_(ctx), cfg_(cfg), in_(ctx.subscriber<msgs::Blob>("in")), last_report_(std::chrono::steady_clock::now()) {}

    void spin_once() {
        auto s = in_.wait(std::chrono::milliseconds(50));
        if (s) check(*s);
        const auto now = std::chrono::steady_clock::now();
        const double dt = std::chrono::duration<double>(now - last_report_).count();
        if (dt >= cfg_.report_period_s) {
            log::info("rate {:.1f} Hz, frames {}, last seq {}, skipped {}, bad {}", static_cast<double>(frames_ - frames_at_report_) / dt,
                      frames_, last_seq_, in_.missed(), bad_frames_);
            frames_at_report_ = frames_;
            last_report_ = now;
        }
    }

private:
    void check(const Received<msgs::Blob>& s) {
        auto t = ctx_.step("verify");
        const msgs::Blob& b = s.msg();
        bool good = b.payload_offset >= sizeof(msgs::Blob) && b.payload_offset <= s.size() &&
                    b.size <= s.size() - b.payload_offset;
        if (good && cfg_.verify)
            good = msgs::fnv1a({reinterpret_cast<const char*>(s.data() + b.payload_offset), b.size}) == b.checksum;
        if (!good) {
            ++bad_frames_;
            ctx_.count_dropped();
            log::warn_throttled(bad_, "frame seq {}: bad payload or checksum; dropped", b.header.seq);
            return;
        }
        ++frames_;
        last_seq_ = b.header.seq;
    }

    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::Blob> in_;
    std::chrono::steady_clock::time_point last_report_;
    uint64_t frames_ = 0;
    uint64_t frames_at_report_ = 0;
    uint64_t last_seq_ = 0;
    uint64_t bad_frames_ = 0;
    log::Throttle bad_;
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::DemoSubscriber>(argc, argv); }
