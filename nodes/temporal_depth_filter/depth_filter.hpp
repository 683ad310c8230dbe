#pragma once
// The temporal_depth_filter node's kernel: optical flow (OpenCV DIS) plus the method chosen by
// the `method` parameter (the paper's pull-push filter or one of its baselines), and the
// re-initialisation rules. Pure: no shm, no YAML, no logging; the shell logs what it reports.

#include <cstdint>
#include <optional>
#include <string_view>

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include "nodes/temporal_depth_filter/baselines.hpp"
#include "nodes/temporal_depth_filter/pull_push_filter.hpp"
#include "shared/seq/sequence_guard.hpp"

namespace holo::tdf {

// The re-initialisation detector lives in shared/seq (one copy for every node).
using seq::Reinit;
using seq::reinit_name;
using seq::SequenceGuard;

/// Values match msgs::ForegroundFrame::method.
enum class Method : uint32_t {
    kPullPush = 0,
    kNone = 1,
    kMedian = 2,
    kTaa = 3,
    kRealsenseTemporal = 4,
};
std::string_view method_name(Method m);
std::optional<Method> parse_method(std::string_view name);
inline constexpr std::string_view kMethodNames = "pull_push, none, median, taa, realsense_temporal";

/// Dense optical flow lambda_i with OpenCV's DIS, as predecessor offsets: the content at (u, v)
/// in frame i was at (u + dx, v + dy) in frame i-1 (msgs::Encoding::kFlow32F).
class FlowEstimator {
public:
    /// preset: cv::DISOpticalFlow::PRESET_ULTRAFAST/FAST/MEDIUM. scale: the flow is computed on
    /// images scaled by this (0 < scale <= 1) and scaled back, vectors included.
    explicit FlowEstimator(int preset = cv::DISOpticalFlow::PRESET_ULTRAFAST, float scale = 0.5f);
    void reset() { prev_gray_.release(); }
    /// Returns false (flow left empty) on the first frame after reset or a size change.
    bool compute(const cv::Mat& color, cv::Mat& flow);

private:
    cv::Ptr<cv::DISOpticalFlow> dis_;
    float scale_;
    cv::Mat prev_gray_, gray_, full_gray_, small_flow_, scaled_flow_;
};

struct DepthFilterParams {
    Method method = Method::kPullPush;
    int flow_preset = cv::DISOpticalFlow::PRESET_ULTRAFAST;
    float flow_scale = 0.5f;
    PullPushParams pull_push;
    int median_kernel = 5;
    int median_frames = 1;
    float taa_blend = 0.1f;
    float rs_alpha = 0.4f;
    float rs_delta_m = 0.02f;
    int rs_persistence = 3;
    uint64_t max_seq_gap = 30;
};

/// One camera stream through flow + the chosen method. Thread-safety: one thread at a time.
class DepthFilter {
public:
    explicit DepthFilter(const DepthFilterParams& params);

    struct Output {
        cv::Mat depth;       ///< CV_32F, 0 outside the mask
        cv::Mat confidence;  ///< CV_32F, pull_push only (empty otherwise)
        cv::Mat flow;        ///< CV_32FC2 when the method used flow this frame
        Reinit reinit = Reinit::kNone;  ///< why the state was reset before this frame, if it was
        int sanitized = 0;   ///< NaN / out-of-range depth values replaced by 0
        int too_close = 0;   ///< too-close pixels inside the mask measured at too_close_depth_m (R14)
        double flow_ms = 0;  ///< wall time of the flow step
        double filter_ms = 0;
    };
    /// flags: msgs kFlagRestart etc. of the incoming frame. depth_out and confidence_out, when
    /// given (CV_32F, the frame's size, e.g. views of a ring slot), receive the output depth and
    /// the pull-push's confidence (left as they are by the baselines, which have none), and
    /// Output::depth / confidence are those planes.
    Output process(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask, uint64_t seq,
                   uint32_t flags, const cv::Mat& depth_out = cv::Mat(), const cv::Mat& confidence_out = cv::Mat());
    void reset();
    const PullPushFilter& pull_push() const { return pull_push_; }
    const DepthFilterParams& params() const { return params_; }

private:
    DepthFilterParams params_;
    SequenceGuard guard_;
    FlowEstimator flow_;
    cv::Mat flow_buf_;  // the last flow, reused (reuse_or_detach)
    PullPushFilter pull_push_;
    MedianFilter median_;
    TaaFilter taa_;
    RealsenseTemporalFilter realsense_;
    cv::Mat too_close_;  // R14: the baselines' too-close pixels of this frame
};

}  // namespace holo::tdf
