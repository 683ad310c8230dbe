#pragma once
// The evaluation's metrics (paper Section 4): image error in the dynamic foreground reflection
// region (Table 1), the temporal depth error MSE' of Eq. 2 (Table 2), depth accuracy against
// ground truth, timing statistics (Table 3), the Pareto front of a speed-accuracy sweep and the
// log-log interpolation behind the MCPT comparison.
//
// Conventions. Images are cv::Mat: colour CV_32FC3 (any channel order, both sides the same),
// depth CV_32FC1 in metres with 0 = invalid, masks CV_8UC1 with non-zero = inside. Every metric
// is pure and deterministic (no threads, no I/O); a region with no pixels gives NaN, never 0,
// so "no data" cannot pass for "no error".
//
// Thread-safety: free functions are reentrant; an accumulator is a value type (one thread).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

namespace holo::eval {

/// Default threshold of the dynamic region: the paper's "absolute RGB distance >= 0.2" between the
/// ground truth with and without the dynamic foreground, on display-encoded values in [0, 1].
inline constexpr float kDynamicRegionThreshold = 0.2f;

/// Linear HDR radiance -> display values: clamp to [0, 1] (after `exposure`), then the sRGB
/// transfer curve. Both the metric and the region test use display values, as the paper's images
/// are 8-bit renderings; CV_32FC3 in, CV_32FC3 out.
cv::Mat to_display(const cv::Mat& linear, float exposure = 1.0f);
/// Display CV_32FC3 in [0, 1] -> CV_8UC3 (rounded), for PNGs.
cv::Mat to_8bit(const cv::Mat& display);

/// A sheet for looking at views side by side: one row per entry of `rows`, its cells left to
/// right, each linear HDR radiance (CV_32FC3, shown as to_8bit(to_display(.))) or a mask
/// (CV_8UC1, grey); the cells of a row of one height, the rows of one width. Enlarged `scale`
/// times (nearest neighbour); BGR CV_8UC3, as cv::imwrite takes it.
cv::Mat view_sheet(const std::vector<std::vector<cv::Mat>>& rows, int scale = 3);

/// Pixels where the Euclidean RGB distance between `gt` and `gt_static` (same scene without the
/// dynamic foreground) is >= threshold, restricted to `coverage` (non-zero where the virtual
/// object is) when it is not empty. CV_8UC1, 255 inside.
cv::Mat dynamic_region(const cv::Mat& gt, const cv::Mat& gt_static, const cv::Mat& coverage,
                       float threshold = kDynamicRegionThreshold);

/// Error over a region: the mean over its pixels of the squared Euclidean RGB distance.
struct RegionError {
    double mse = 0.0;        ///< NaN when pixels == 0
    size_t pixels = 0;
    double sum_sq = 0.0;     ///< sum of squared distances (to pool regions: sum / pixels)
};
/// MSE of `image` against `reference` over `mask` (empty mask = every pixel).
RegionError mse_in_region(const cv::Mat& image, const cv::Mat& reference, const cv::Mat& mask);
/// Per-pixel squared RGB distance (CV_32FC1), the paper's error visualisation.
cv::Mat squared_error_image(const cv::Mat& image, const cv::Mat& reference);
/// Pools several regions (views, frames) into one: sum of squares over total pixels.
RegionError pool(std::span<const RegionError> parts);

/// MSE' (paper Eq. 2): the mean over the n-1 pairs of adjacent frames of MSE_{i,i-1}, where
/// MSE_{i,i-1} is the mean squared depth difference over the pixels valid (depth > 0) in both
/// frames and, when masks are given, inside both masks. Reported in cm^2 (the paper's Table 2
/// unit "cm x 10^-2" is this value scaled by 100). A pair with no common pixel is skipped and
/// counted; a skipped pair is not an error-free pair.
class TemporalMse {
public:
    /// Adds the next frame; depth in metres (CV_32FC1), mask CV_8UC1 or empty.
    void add(const cv::Mat& depth_m, const cv::Mat& mask = cv::Mat());
    /// Starts a new sequence (a restart flag or a camera gap): the next frame pairs with nothing.
    void break_sequence();
    double mse_prime_cm2() const;   ///< NaN before the first pair
    size_t pairs() const { return pairs_; }
    size_t skipped_pairs() const { return skipped_; }
    /// MSE_{i,i-1} of the last pair, cm^2 (NaN if it was skipped or there is none).
    double last_pair_cm2() const { return last_; }

private:
    cv::Mat prev_depth_, prev_mask_;
    double sum_ = 0.0;
    double last_ = 0.0;
    size_t pairs_ = 0, skipped_ = 0;
};

/// Depth accuracy of an estimate against ground truth, over `mask` (empty = all pixels) where the
/// ground truth is valid. "Filled" = estimate > 0.
struct DepthAccuracy {
    size_t reference_pixels = 0;  ///< mask and gt > 0
    size_t filled_pixels = 0;     ///< of those, estimate > 0
    double sum_sq_m2 = 0.0;       ///< over filled pixels
    size_t within_1cm = 0, within_2cm = 0, within_5cm = 0;

    double rmse_m() const;        ///< over filled pixels; NaN if none
    double fill_rate() const;     ///< filled / reference; NaN if no reference pixel
    double frac_within_1cm() const;  ///< of filled pixels
    double frac_within_2cm() const;
    double frac_within_5cm() const;
    DepthAccuracy& operator+=(const DepthAccuracy& o);
};
DepthAccuracy depth_accuracy(const cv::Mat& estimate_m, const cv::Mat& gt_m, const cv::Mat& mask);

/// Summary of a list of durations (milliseconds).
struct TimingStats {
    size_t count = 0;
    double mean_ms = 0.0, median_ms = 0.0, p95_ms = 0.0, max_ms = 0.0;
    double fps() const { return mean_ms > 0.0 ? 1000.0 / mean_ms : 0.0; }
};
TimingStats timing_stats(std::span<const double> ms);

/// A point of a speed-accuracy sweep: cost (frame time) and error (MSE), both to be minimised.
struct TradeoffPoint {
    double time_ms = 0.0;
    double error = 0.0;
};
/// Indices of the non-dominated points (no other point is <= in both and < in one), ordered by
/// increasing time. Points with a NaN coordinate never enter the front; exact duplicates keep the
/// first index.
std::vector<size_t> pareto_front(std::span<const TradeoffPoint> points);

/// Interpolates y(x) piecewise linearly in log-log space through (xs, ys) sorted by increasing x
/// (all > 0). Outside [xs.front(), xs.back()] returns nullopt: no extrapolation is reported as a
/// measurement.
std::optional<double> interpolate_loglog(std::span<const double> xs, std::span<const double> ys,
                                         double x);

/// The paper's MCPT comparison: where the MCPT sweep (frame time, MSE over spp) meets ours.
struct McptComparison {
    std::optional<double> mcpt_time_at_our_mse_ms;  ///< MCPT_q: its time at the MSE ours reaches
    std::optional<double> mcpt_mse_at_our_time;     ///< MCPT_t: its MSE at the time ours takes
    std::optional<double> speedup() const;          ///< mcpt_time_at_our_mse / our time
    std::optional<double> mse_ratio() const;        ///< mcpt_mse_at_our_time / our mse
    double our_time_ms = 0.0;
    double our_mse = 0.0;
};
/// `mcpt` points in any order; the MSE curve is made monotone (running minimum over increasing
/// time) before inverting it, as more samples never make the converged estimate worse.
McptComparison compare_to_mcpt(double our_time_ms, double our_mse,
                               std::span<const TradeoffPoint> mcpt);

/// Stability summaries of an error-over-time series (one value per frame; NaN = no data).
struct SeriesSummary {
    double mean = 0.0;        ///< over finite values
    double max = 0.0;
    size_t finite = 0;
};
SeriesSummary summarize(std::span<const double> series);
/// Frames after `from` until the series stays at or below `threshold` for `hold` frames in a row
/// (the recovery or ghost-linger time); nullopt if it never does before the end.
std::optional<size_t> frames_until_settled(std::span<const double> series, size_t from,
                                           double threshold, size_t hold = 3);

}  // namespace holo::eval
