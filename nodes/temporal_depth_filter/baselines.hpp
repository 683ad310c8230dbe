#pragma once
// The baselines the paper compares against (Section 4.1.3, Table 2), as pure kernels beside the
// pull-push filter so the node can switch by a parameter and the evaluation runs them all on the
// same frames. Each takes the frame's raw depth (CV_32F metres, 0 invalid, already sanitised) and
// the foreground mask (CV_8U) and writes depth inside the mask, 0 outside.
// Thread-safety: one instance per stream, one thread at a time.

#include <cstdint>
#include <deque>

#include <opencv2/core.hpp>

namespace holo::tdf {

/// FPCG_mf: a median over a kernel x kernel window of the valid foreground depths of the last
/// `frames` frames (frames = 1 is the plain spatial median). A hole with any valid neighbour in
/// the window is filled by their median.
class MedianFilter {
public:
    MedianFilter(int kernel = 5, int frames = 1);
    void reset() { history_.clear(); }
    void process(const cv::Mat& depth, const cv::Mat& mask, cv::Mat& out);

private:
    int kernel_;
    int frames_;
    std::deque<cv::Mat> history_;  // masked depth, newest first
};

/// FPCG_taa: temporal accumulation as in real-time renderers (TAA / SVGF's temporal pass): the
/// filtered depth of frame i-1 is fetched at each pixel's precursor (optical flow), clamped to
/// the min/max of the valid depths in the current 3x3 neighbourhood, and blended with the current
/// depth by `blend` (weight of the current frame). A hole takes the mean of its valid neighbours
/// as the current value, or the unclamped history when it has none.
class TaaFilter {
public:
    explicit TaaFilter(float blend = 0.1f) : blend_(blend) {}
    void reset() { history_.release(); prev_mask_.release(); }
    /// flow: predecessor offsets (CV_32FC2) or empty for the first frame.
    void process(const cv::Mat& depth, const cv::Mat& mask, const cv::Mat& flow, cv::Mat& out);

private:
    float blend_;
    cv::Mat history_, prev_mask_;
};

/// librealsense's temporal filter rebuilt from its documented behaviour: per pixel an
/// exponential moving average out = alpha*cur + (1-alpha)*prev, applied only when |cur - prev|
/// < delta (edges are kept); a missing pixel takes the last value when the pixel was valid often
/// enough lately (persistence mode 0..8 over an 8-frame validity history, as librealsense's
/// "valid in 2/last 4" etc.). It runs on the masked depth so it only ever recalls foreground.
class RealsenseTemporalFilter {
public:
    RealsenseTemporalFilter(float alpha = 0.4f, float delta_m = 0.02f, int persistence = 3);
    void reset() { last_.release(); history_.release(); }
    void process(const cv::Mat& depth, const cv::Mat& mask, cv::Mat& out);
    /// True when an 8-bit validity history (bit 0 = newest frame) is credible under `mode`.
    static bool credible(uint8_t history, int mode);

private:
    float alpha_;
    float delta_m_;
    int persistence_;
    cv::Mat last_;     // CV_32F, last value per pixel
    cv::Mat history_;  // CV_8U, validity bits, bit 0 newest
};

}  // namespace holo::tdf
