#pragma once
// The synthetic cameras' ground truth for `holo eval`'s error budget (shared/eval/budget.hpp):
// the true foreground mask and the true depth of a camera frame, rendered from the exhibit at the
// frame's time with the frame's own CameraInfo (one ray per pixel centre, no sensor model). The
// `truth` parameters of background_subtractor (mask) and temporal_depth_filter (depth) use it.
//
// Thread-safety: one TruthFrames per thread (render() moves the actors of its RayScene).

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "msgs/camera.hpp"
#include "shared/core/result.hpp"

namespace holo::scene {
class Exhibit;
class RayScene;
}  // namespace holo::scene

namespace holo::synth {

/// True when the comma-separated stage list `list` names `stage`; an unknown name is an error
/// naming it and the allowed ones (mask, depth, cloud, radiance, static, psi_r).
Result<bool> truth_names(const std::string& list, const std::string& stage);

class TruthFrames {
public:
    struct Options {
        std::string exhibit;        ///< the exhibit file the camera drivers play
        int start_frame = 0;        ///< the drivers' start_frame: exhibit frame of the first non-background seq
        int background_frames = 0;  ///< the drivers' background_frames: gamma_s seqs before it
        int threads = 1;
    };
    static Result<std::unique_ptr<TruthFrames>> create(const Options& opt);
    ~TruthFrames();

    /// Renders what camera `info` saw at capture `seq` (a gamma_s frame when `background`, or when
    /// seq < background_frames: the room without actors): mask CV_8UC1, 255 where the pixel
    /// centre's ray first meets an actor; depth CV_32FC1, z-depth in metres of the first surface
    /// (0 where nothing is hit).
    void render(uint64_t seq, bool background, const msgs::CameraInfo& info, cv::Mat& mask, cv::Mat& depth);

    /// Exhibit frame of capture `seq` (-1 for a gamma_s seq).
    int frame_of(uint64_t seq) const;

private:
    TruthFrames() = default;
    Options opt_;
    std::unique_ptr<scene::Exhibit> exhibit_;
    std::unique_ptr<scene::RayScene> live_, static_;
};

}  // namespace holo::synth
