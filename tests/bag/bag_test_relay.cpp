// bag_test_relay: a stateful stand-in for a pipeline stage, for the lockstep replay determinism
// test. Colour is inverted; depth is the running mean of all frames so far, so one dropped,
// repeated or reordered frame changes every later output. Not a product node.

#include <chrono>
#include <cstring>
#include <vector>

#include "msgs/camera.hpp"
#include "shared/node/node.hpp"

namespace holo {

class BagTestRelay {
public:
    struct Config {
        static Result<Config> parse(Params& p) { return p.result(Config{}); }
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::RgbdFrame>("in"), output<msgs::RgbdFrame>("out")};
    }
    BagTestRelay(NodeContext& ctx, const Config&)
        : ctx_(ctx), in_(ctx.subscriber<msgs::RgbdFrame>("in")), out_(ctx.publisher<msgs::RgbdFrame>("out")) {}

    void spin_once() {
        auto s = in_.wait(std::chrono::milliseconds(50));
        if (!s) return;
        const msgs::RgbdFrame& f = s->msg();
        if (!msgs::plane_fits(f.color, s->size()) || !msgs::plane_fits(f.depth, s->size()) ||
            f.color.offset == 0 || f.depth.offset == 0 || s->size() > out_.slot_size()) {
            ctx_.count_dropped();
            return;
        }
        msgs::RgbdFrame* o = out_.loan();
        if (!o) return;
        std::byte* base = out_.loaned_bytes().data();
        std::memcpy(base, s->data(), s->size());
        const size_t n = size_t{f.depth.width} * f.depth.height;
        if (sum_.size() != n) sum_.assign(n, 0.0);
        ++frames_;
        for (uint32_t v = 0; v < f.depth.height; ++v) {
            const float* d = msgs::plane_row<float>(s->data(), f.depth, v);
            float* od = msgs::plane_row<float>(base, o->depth, v);
            uint8_t* oc = msgs::plane_row<uint8_t>(base, o->color, v);
            for (uint32_t u = 0; u < f.depth.width; ++u) {
                double& acc = sum_[size_t{v} * f.depth.width + u];
                acc += d[u];
                od[u] = static_cast<float>(acc / double(frames_));
            }
            for (uint32_t k = 0; k < 3 * f.color.width; ++k) oc[k] = uint8_t(255 - oc[k]);
        }
        out_.commit(s->size());
    }

private:
    NodeContext& ctx_;
    Subscriber<msgs::RgbdFrame> in_;
    Publisher<msgs::RgbdFrame> out_;
    std::vector<double> sum_;
    uint64_t frames_ = 0;
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::BagTestRelay>(argc, argv); }
