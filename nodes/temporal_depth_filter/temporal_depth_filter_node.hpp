#pragma once
// temporal_depth_filter: fills and filters the depth of the foreground of each MaskFrame with the
// paper's pull-push based temporal depth filter (Section 3.2, Algorithm 1), or with one of the
// baselines it is compared against (parameter `method`), and publishes a ForegroundFrame: depth
// inside the mask, 0 outside, the mask and the filter's confidence. The maths is in
// pull_push_filter.hpp, baselines.hpp and depth_filter.hpp.

#include <memory>
#include <vector>

#include "msgs/foreground.hpp"
#include "nodes/temporal_depth_filter/depth_filter.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/synth/truth_frames.hpp"

namespace holo {

class TemporalDepthFilterNode {
public:
    struct Config {
        tdf::DepthFilterParams filter;
        bool truth_depth = false;         ///< holo eval's error budget: publish the true depth (off)
        synth::TruthFrames::Options truth;
        static Result<Config> parse(Params& p);
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::MaskFrame>("mask"), output<msgs::ForegroundFrame>("foreground")};
    }
    TemporalDepthFilterNode(NodeContext& ctx, const Config& cfg);
    void spin_once();

private:
    void apply_truth(const msgs::MaskFrame& f, const cv::Mat& mask, cv::Mat& depth);

    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::MaskFrame> in_;
    Publisher<msgs::ForegroundFrame> out_;
    tdf::DepthFilter kernel_;
    std::unique_ptr<synth::TruthFrames> truth_;  // only with `truth: depth`
    bool announced_held_ = false;
    log::Throttle drop_throttle_;
    log::Throttle sanitize_throttle_;
};

}  // namespace holo
