#pragma once
// eye_tracker: finds the visitor's head in one camera's RGBD frames (Haar cascade + KCF, paper
// Section 3.3 and [17]), lifts the eye point to the MR world frame with the frame's depth and
// calibration, smooths it (One-Euro) and publishes msgs::EyePosition for the pyramid view on that
// camera's side. One instance per camera. Kernels: head_tracker.hpp, eye_estimator.hpp.

#include <string>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/render.hpp"
#include "nodes/eye_tracker/eye_estimator.hpp"
#include "shared/log/log.hpp"
#include "shared/node/node.hpp"

namespace holo {

class EyeTrackerNode {
public:
    struct Config {
        eye::EyeEstimatorParams estimator;
        int view_index = -1;            ///< -1: the frame's camera_index (camera k drives view k)
        double wait_timeout_s = 0.1;
        static Result<Config> parse(Params& p);
    };

    static std::vector<PortDecl> ports() {
        return {input<msgs::RgbdFrame>("rgbd"), output<msgs::EyePosition>("eye")};
    }

    EyeTrackerNode(NodeContext& ctx, const Config& cfg);
    void spin_once();

private:
    NodeContext& ctx_;
    Config cfg_;
    Subscriber<msgs::RgbdFrame> in_;
    Publisher<msgs::EyePosition> out_;
    eye::EyeEstimator estimator_;
    cv::Mat bgr_, depth_;
    log::Throttle bad_;
    log::Throttle lost_{std::chrono::seconds(10)};
    bool had_head_ = false;
};

}  // namespace holo
