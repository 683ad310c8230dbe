// launch_test_rgbd_sink: reads holo/RgbdFrame on `rgbd` and counts what arrives (a stand-in for
// a pipeline stage behind a camera driver, for the launch tests). Not a product node.

#include <chrono>

#include "msgs/camera.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class RgbdSink {
public:
    struct Config {
        static Result<Config> parse(Params& p) { return p.result(Config{}); }
    };
    static std::vector<PortDecl> ports() { return {input<msgs::RgbdFrame>("rgbd")}; }
    RgbdSink(NodeContext& ctx, const Config&) : in_(ctx.subscriber<msgs::RgbdFrame>("rgbd")) {}
    ~RgbdSink() { log::info("received {} frames", in_.received()); }
    void spin_once() { (void)in_.wait(std::chrono::milliseconds(50)); }

private:
    Subscriber<msgs::RgbdFrame> in_;
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::RgbdSink>(argc, argv); }
