#pragma once
// background_subtractor: the foreground mask phi_i of each RGBD frame (paper Section 3.2).
// Static background frames gamma_s (kFlagBackground) train the model; live frames are segmented
// by MOG2 with depth as a second cue, cleaned up, and published with their colour and depth so
// temporal_depth_filter needs a single input. The maths is in mask_kernel.hpp.

#include <memory>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/foreground.hpp"
#include "nodes/background_subtractor/mask_kernel.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"
#include "shared/synth/truth_frames.hpp"

namespace holo {

class BackgroundSubtractorNode {
public:
    struct Config {
        bgs::MaskParams mask;
        uint64_t max_seq_gap = 30;
        bool truth_mask = false;          ///< holo eval's error budget: publish the true mask (off)
        synth::TruthFrames::Options truth;
        static Result<Config> parse(Params& p);
    };
    static std::vector<PortDecl> ports() {
        return {input<msgs::RgbdFrame>("rgbd"), output<msgs::MaskFrame>("mask")};
    }
    BackgroundSubtractorNode(NodeContext& ctx, const Config& cfg);
    void spin_once();

private:
    void apply_truth(const msgs::RgbdFrame& f, bgs::BackgroundSubtractor::Output& r);

    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::RgbdFrame> in_;
    Publisher<msgs::MaskFrame> out_;
    bgs::BackgroundSubtractor kernel_;
    cv::Mat mask_;
    std::unique_ptr<synth::TruthFrames> truth_;  // only with `truth: mask`
    uint64_t frames_ = 0;
    bool gain_applied_ = false;  // last logged state of the gain compensation
    log::Throttle drop_throttle_;
};

}  // namespace holo
