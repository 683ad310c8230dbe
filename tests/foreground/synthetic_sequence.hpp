#pragma once
// A small synthetic RGBD sequence with known ground truth, for the foreground evaluation and the
// kernel-level tests of the foreground nodes: a textured figure (torso + head, a curved front
// surface) in front of a textured wall, seen by a ZED2-like pinhole camera. The sensor effects
// are the ones a stereo camera shows: depth noise growing with z^2, holes on the figure that
// drift from frame to frame, edge holes and flying pixels at the silhouette, per-pixel dropout,
// colour noise. The first `background_frames` frames are the empty room (gamma_s).
// Thread-safety: a value type; frame(k) is const and reentrant.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace holo::fgeval {

enum class Motion {
    kStill,   ///< the figure holds still (only the sensor noise changes)
    kMoving,  ///< it walks sideways and sways forward/back (about 0.4 m/s)
};

struct SequenceParams {
    int width = 640;
    int height = 360;
    float hfov_deg = 110.0f;          ///< ZED2
    Motion motion = Motion::kStill;
    int background_frames = 10;
    int frames = 150;                 ///< live frames after the background ones
    double rate_hz = 30.0;
    float wall_m = 3.0f;              ///< wall depth
    float figure_m = 1.5f;            ///< figure depth (its nearest point)
    // ZED2-like stereo noise: sigma_z = z^2 * disparity_sigma_px / (fx * baseline_m).
    float disparity_sigma_px = 0.15f;
    float baseline_m = 0.12f;
    float hole_fraction = 0.06f;      ///< share of the figure covered by drifting holes
    float dropout = 0.01f;            ///< per-pixel, per-frame
    float flying_probability = 0.5f;  ///< at the silhouette
    int edge_hole_px = 2;             ///< wall pixels lost beside the silhouette
    float color_sigma = 2.0f;         ///< 8-bit units
    uint64_t seed = 1;
};

struct Frame {
    cv::Mat color;     ///< CV_8UC3 RGB
    cv::Mat depth;     ///< CV_32F metres, 0 invalid (sensor output)
    cv::Mat gt_depth;  ///< CV_32F ideal depth
    cv::Mat gt_mask;   ///< CV_8U 255 on the figure
    uint64_t seq = 0;
    bool background = false;
};

class SyntheticSequence {
public:
    explicit SyntheticSequence(const SequenceParams& p);
    int frame_count() const { return p_.background_frames + p_.frames; }
    /// Frame k (0 .. frame_count()-1); the first background_frames are the empty room.
    Frame frame(int k) const;
    float fx() const { return fx_; }
    float fy() const { return fy_; }
    const SequenceParams& params() const { return p_; }
    static std::string motion_name(Motion m) { return m == Motion::kStill ? "still" : "moving"; }

private:
    SequenceParams p_;
    float fx_, fy_, cx_, cy_;
    cv::Mat wall_tex_, figure_tex_, hole_noise_;
    float hole_threshold_ = 0.0f;
};

}  // namespace holo::fgeval
