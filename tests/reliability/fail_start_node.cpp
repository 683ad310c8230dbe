// reliability_fail_start: a node whose start-up fails when told to (NodeContext::fail_start with
// the `reason` param), for the launcher's fault tests; with `fail: false` it idles until stopped.
// Not a product node.

#include <chrono>
#include <string>
#include <thread>

#include "shared/node/node.hpp"

namespace holo {

class FailStart {
public:
    struct Config {
        bool fail = true;
        std::string reason = "the exhibit file is missing";
        static Result<Config> parse(Params& p) {
            Config c;
            c.fail = p.get("fail", c.fail);
            c.reason = p.get<std::string>("reason", c.reason);
            return p.result(c);
        }
    };
    static std::vector<PortDecl> ports() { return {}; }
    FailStart(NodeContext& ctx, const Config& cfg) {
        if (cfg.fail) ctx.fail_start(cfg.reason);
    }
    void spin_once() { std::this_thread::sleep_for(std::chrono::milliseconds(20)); }
};

}  // namespace holo

int main(int argc, char** argv) { return holo::run_node<holo::FailStart>(argc, argv); }
