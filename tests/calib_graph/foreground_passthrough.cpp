// holo_calib_graph_foreground: a stand-in for background_subtractor + temporal_depth_filter in the
// calibration graph test. RgbdFrame in, ForegroundFrame out with every pixel of valid depth in the
// mask, the colour and depth copied, and the frame's CameraInfo passed on (as the real front end
// does), so the merger lifts the whole depth image with the pose the driver published.

#include <cstring>

#include "msgs/camera.hpp"
#include "msgs/foreground.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class ForegroundPassthrough {
public:
    struct Config {
        static Result<Config> parse(Params& p) { return p.result(Config{}); }
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::RgbdFrame>("rgbd"), output<msgs::ForegroundFrame>("fg")};
    }
    ForegroundPassthrough(NodeContext& ctx, const Config&)
        : ctx_(ctx), in_(ctx.subscriber<msgs::RgbdFrame>("rgbd")), out_(ctx.publisher<msgs::ForegroundFrame>("fg")) {}

    void spin_once() {
        auto s = in_.wait(std::chrono::milliseconds(100));
        if (!s) return;
        const msgs::RgbdFrame& f = s->msg();
        const uint32_t w = f.color.width, h = f.color.height;
        if (w == 0 || h == 0 || f.depth.width != w || f.depth.height != h || !msgs::plane_fits(f.color, s->size()) ||
            !msgs::plane_fits(f.depth, s->size()) || msgs::foreground_frame_size(w, h) > out_.slot_size()) {
            ctx_.count_dropped();
            log::warn_throttled(warn_, "dropped frame seq {}: bad planes or too small output slots", f.header.seq);
            return;
        }
        msgs::ForegroundFrame* m = out_.loan();
        if (!m) return;
        const size_t bytes = msgs::foreground_frame_size(w, h, m);
        m->header = f.header;
        m->info = f.info;
        m->camera_index = f.camera_index;
        m->flags = f.flags;
        m->method = 1;  // none
        m->confidence = msgs::Plane{};
        for (uint32_t v = 0; v < h; ++v) {
            std::memcpy(msgs::plane_row<uint8_t>(m, m->color, v), msgs::plane_row<uint8_t>(s->data(), f.color, v),
                        size_t{w} * 3);
            const float* d = msgs::plane_row<float>(s->data(), f.depth, v);
            std::memcpy(msgs::plane_row<float>(m, m->depth, v), d, size_t{w} * sizeof(float));
            uint8_t* mask = msgs::plane_row<uint8_t>(m, m->mask, v);
            for (uint32_t u = 0; u < w; ++u) mask[u] = d[u] > 0.0f ? 255 : 0;
        }
        out_.commit(bytes);
    }

private:
    NodeContext& ctx_;
    Subscriber<msgs::RgbdFrame> in_;
    Publisher<msgs::ForegroundFrame> out_;
    log::Throttle warn_;
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::ForegroundPassthrough>(argc, argv); }
