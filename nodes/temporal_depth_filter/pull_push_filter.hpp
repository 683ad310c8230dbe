#pragma once
// The paper's pull-push based temporal depth filter (Section 3.2, Algorithm 1, Eq. 1) as a pure
// kernel: no shared memory, no YAML, no logging. The node shell feeds it one frame at a time.
//
// Per frame i it takes the colour, the raw depth, the foreground mask phi_i and the optical flow
// lambda_i (predecessor offsets from frame i to frame i-1), and keeps frame i-1 (colour, depth,
// mask) itself. The choices made where the paper's pseudo-code is ambiguous are listed and argued
// in README.md ("Reading of Algorithm 1"); the comments below name them by number (R1..R14).

#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace holo::tdf {

/// A discrete probability distribution over [0, max] with `bins` equal bins; samples beyond max
/// land in the last bin. cdf(x) is P(X <= x), interpolated linearly inside a bin.
class DiscretePdf {
public:
    DiscretePdf() = default;
    DiscretePdf(int bins, float max_value);
    void add(float x);
    /// P(X <= x) in [0, 1]; 0 while the distribution holds no samples.
    float cdf(float x) const;
    /// Rebuilds the cumulative table after a batch of add() calls (cdf() reads only the table).
    void finalize();
    void clear();
    uint64_t count() const { return count_; }
    int bins() const { return static_cast<int>(hist_.size()); }
    float max_value() const { return max_; }

private:
    std::vector<uint64_t> hist_;
    std::vector<float> cum_;   // cum_[b] = P(X < upper edge of bin b)
    float max_ = 1.0f;
    float inv_width_ = 1.0f;
    uint64_t count_ = 0;
};

/// How the push treats a pixel that already has a depth (R7).
enum class PushMode : uint8_t {
    kFill = 0,   ///< keep it; only holes take the coarser layer's depth
    kBlend = 1,  ///< blend it with the coarser layer by its confidence: (1-P)*d + P*d_parent
};

struct PullPushParams {
    int levels = 10;                      ///< l_max, layers of the pyramid including layer 1 (capped at 1x1)
    int warmup_frames = 30;               ///< C, frames whose samples build PDF_alpha and PDF_|d|
    int pdf_bins = 256;                   ///< discrete values per distribution
    float depth_diff_max_m = 0.5f;        ///< domain of PDF_|d| (larger |d| land in the last bin)
    float min_depth_m = 0.2f;             ///< nearer depth is invalid
    float max_depth_m = 20.0f;            ///< farther depth is invalid
    /// msgs' too-close code (depth < 0: a surface nearer than the camera's min_depth_m) inside
    /// phi_i is a measurement at this depth (metres, within [min_depth_m, max_depth_m]); outside
    /// phi_i it is invalid. 0 = off: too close is invalid everywhere, as before (R14).
    float too_close_depth_m = 0.2f;
    float confidence_tolerance = 0.02f;   ///< pairs within this of the block's minimum confidence are averaged (R6)
    bool recursive = true;                ///< d_pre comes from the filtered frame i-1, not the raw one (R2)
    bool hole_from_precursor = false;     ///< a hole takes d_pre (|d| = inf) instead of waiting for the push (R4)
    float max_precursor_weight = 1.0f;    ///< cap on P_|d| in line 17 (1 = the paper; < 1 lets depth motion through, R8)
    PushMode push_mode = PushMode::kBlend;
    /// A precursor whose depth differs from the measured depth by more than this (metres) is not
    /// the same surface: the pixel is treated as having no precursor (R10; 0 = off).
    float max_depth_jump_m = 0.0f;
    /// In the blend push a pair without a usable precursor (confidence 1) keeps its own depth when
    /// it lies within this of its parent's (metres), instead of being replaced by the coarse
    /// average; farther (a flying pixel) it takes the parent's (R11; 0 = off, the old reading).
    float push_keep_within_m = 0.0f;
    /// Frames without correction (frame 0 and the C warm-up frames) are a plain pull-push that
    /// only fills gaps; the blend push would flatten them, every pair having confidence 1 (R12).
    bool warmup_fill_only = false;
    /// Frames without correction publish the fill-only push while the state handed to the next
    /// frame stays the configured push's (R13; false = they publish the state, the old reading,
    /// which with the blend push is one flat average of the figure for the first C frames).
    bool warmup_output_fill = true;
    /// Pull and push every layer in full instead of the mask's box and its ancestors only (the
    /// same output, every layer through cv::parallel_for_: the reference the test and
    /// bench_pull_push compare the box with).
    bool whole_layers = false;
};

/// Eq. 1: Euclidean RGB distance of a pixel and its precursor, 8-bit channels (0 .. 441.67).
inline float color_distance(const uint8_t* a, const uint8_t* b) {
    const float dr = float(a[0]) - float(b[0]);
    const float dg = float(a[1]) - float(b[1]);
    const float db = float(a[2]) - float(b[2]);
    return std::sqrt(dr * dr + dg * dg + db * db);
}
inline constexpr float kMaxColorDistance = 441.67296f;  // sqrt(3) * 255

/// The precursor px_pre of pixel (u, v): (u + dx, v + dy) rounded to the nearest pixel (R1). It
/// exists when the flow is finite, the position lies inside the image and phi_{i-1} marks it
/// foreground. Returns false when there is none.
bool find_precursor(int u, int v, const cv::Mat& flow, const cv::Mat& prev_mask, int* pu, int* pv);

/// One layer of rho_pa: per pixel a pair (depth d, confidence). depth 0 marks an empty pair.
struct PairLayer {
    cv::Mat depth;       ///< CV_32F, metres
    cv::Mat confidence;  ///< CV_32F, P_alpha in [0, 1], smaller = more reliable
};

/// A box of pixels of one layer, bounds inclusive (empty when x1 < x0).
struct LayerBox {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
    int width() const { return empty() ? 0 : x1 - x0 + 1; }
    int height() const { return empty() ? 0 : y1 - y0 + 1; }
    static LayerBox whole(int w, int h);
    /// The box of the mask's non-zero pixels (CV_8U; msgs::mask_box).
    static LayerBox of_mask(const cv::Mat& mask);
    /// The box of the coarser layer's pairs whose 2x2 blocks hold this box's pixels.
    LayerBox parent() const;
};

/// Pull one layer up: each pair of `coarse` is the average of the pairs of its 2x2 block in `fine`
/// whose confidence is within `tolerance` of the block's minimum (empty pairs take no part).
/// coarse gets size ceil(w/2) x ceil(h/2).
void pull_layer(const PairLayer& fine, PairLayer& coarse, float tolerance);
/// The same for the pairs of fine_box.parent() only, when every pair of `fine` outside fine_box is
/// empty: the other pairs of `coarse` are then empty too; the one-pixel ring around the computed
/// box is written empty (what the next pull reads beyond it), the rest is left as it was.
/// small_serial: a box of fewer than 16384 pixels is done on the calling thread (same result).
void pull_layer(const PairLayer& fine, PairLayer& coarse, float tolerance, const LayerBox& fine_box,
                bool small_serial = true);

/// Push one layer down: every pixel of `fine` takes the pair of its parent in `coarse` (each
/// upper pixel divides into its four) when empty; in kBlend mode a valid pixel is blended with
/// its parent by its own confidence. Pixels where `mask` (CV_8U, may be empty) is 0 are left alone.
/// keep_within > 0: a valid pair of confidence 1 within keep_within of its parent is kept (R11).
void push_layer(const PairLayer& coarse, PairLayer& fine, PushMode mode, const cv::Mat& mask,
                float keep_within = 0.0f);
/// The same for the pixels of `box` only.
void push_layer(const PairLayer& coarse, PairLayer& fine, PushMode mode, const cv::Mat& mask,
                float keep_within, const LayerBox& box, bool small_serial = true);

/// Replaces NaN, infinite and out-of-range depth by 0 (invalid). Returns how many were replaced,
/// not counting 0 and msgs' too-close code (any negative value, -inf from the sensors), which are
/// valid codes for "no depth" rather than bad values. Pixels where `keep` (CV_8U, may be empty)
/// is non-zero are left alone (R14: the too-close prior may lie nearer than min_depth_m).
int sanitize_depth(cv::Mat& depth, float min_depth_m, float max_depth_m, const cv::Mat& keep = cv::Mat());

/// R14: every too-close pixel (depth < 0) where `mask` is non-zero becomes `prior_m` (a
/// measurement: something is there, nearer than the sensor resolves); elsewhere, or with
/// prior_m <= 0, it stays as it is (sanitize_depth makes it 0). Returns how many took the prior;
/// `taken` (optional) gets CV_8U 255 at those pixels, 0 elsewhere.
int resolve_too_close(cv::Mat& depth, const cv::Mat& mask, float prior_m, cv::Mat* taken = nullptr);

/// R14: the sensor said "nearer than min_depth_m" at the pixels of `taken`, so no estimate there
/// may lie farther than the prior: depth = min(depth, prior_m) where taken and depth > 0.
void bound_too_close(cv::Mat& depth, const cv::Mat& taken, float prior_m);

/// copy, resolve_too_close and sanitize_depth in one pass: out = depth with the too-close codes
/// inside the mask measured at prior_m (marked 255 in `taken`, 0 elsewhere) and every other value
/// outside [min_depth_m, max_depth_m] set to 0. The same values and counts as the three calls.
void prepare_depth(const cv::Mat& depth, const cv::Mat& mask, float prior_m, float min_depth_m,
                   float max_depth_m, cv::Mat& out, cv::Mat& taken, int* too_close, int* sanitized);
/// The same where `box` holds every non-zero pixel of the mask: `out` is written inside the box
/// only (outside it keeps what it held), `taken` and the counts are those of the whole frame.
void prepare_depth(const cv::Mat& depth, const cv::Mat& mask, float prior_m, float min_depth_m,
                   float max_depth_m, const LayerBox& box, cv::Mat& out, cv::Mat& taken, int* too_close,
                   int* sanitized);

/// Releases `buffer` when another cv::Mat shares its data, so that writing into it next cannot
/// change what that other holder sees; a buffer held only here is left for reuse.
void reuse_or_detach(cv::Mat& buffer);

/// The filter's state across frames. Thread-safety: one instance per camera stream, one thread
/// at a time; process() itself runs its per-pixel loops through cv::parallel_for_.
class PullPushFilter {
public:
    explicit PullPushFilter(const PullPushParams& params = {});

    /// Forgets frame i-1 and the distributions (the next frame is frame 0 again).
    void reset();

    /// Filters one frame. color CV_8UC3, depth CV_32F (metres, 0 invalid, < 0 too close (R14);
    /// NaN tolerated), mask
    /// CV_8U (non-zero foreground), flow CV_32FC2 predecessor offsets or empty for the first frame.
    /// Writes out_depth (CV_32F, 0 outside the mask) and out_confidence (CV_32F).
    void process(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                 const cv::Mat& flow, cv::Mat& out_depth, cv::Mat& out_confidence);
    /// The same, writing every pixel of the caller's planes out_depth and out_confidence (CV_32F,
    /// the depth's size; views of memory the caller owns, e.g. a ring slot, so nothing is copied
    /// afterwards). The filter keeps no reference to them.
    void process_into(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                      const cv::Mat& flow, const cv::Mat& out_depth, const cv::Mat& out_confidence);

    /// NaN / infinite / out-of-range depth values the last process() call treated as invalid.
    int last_sanitized() const { return sanitized_; }
    /// Too-close pixels inside the mask the last process() call measured at too_close_depth_m.
    int last_too_close() const { return too_close_; }
    /// Frames processed since reset().
    int64_t frame_index() const { return frame_index_; }
    /// Frames that contributed samples to the distributions (at most C).
    int warmup_frames_done() const { return warmup_done_; }
    bool distributions_held() const { return warmup_done_ >= params_.warmup_frames; }
    const DiscretePdf& pdf_alpha() const { return pdf_alpha_; }
    const DiscretePdf& pdf_depth_diff() const { return pdf_depth_; }
    const PullPushParams& params() const { return params_; }

    /// Per-step wall times of the last process() call, milliseconds.
    struct StepTimes {
        double layer1_ms = 0, pdf_ms = 0, pull_ms = 0, push_ms = 0;
    };
    const StepTimes& last_times() const { return times_; }

private:
    void build_layer1(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask,
                      const cv::Mat& flow, bool gather, bool correct, const LayerBox& region);

    PullPushParams params_;
    DiscretePdf pdf_alpha_;
    DiscretePdf pdf_depth_;
    int64_t frame_index_ = 0;
    int warmup_done_ = 0;
    int sanitized_ = 0;
    int too_close_ = 0;
    // Frame i-1. Colour and depth are read only where prev_mask_ is set, so they are copied
    // over the mask's box only (outside it they hold older frames).
    cv::Mat prev_color_, prev_depth_, prev_mask_;
    cv::Mat depth_work_;  // this frame's sanitised depth
    cv::Mat out_depth_buf_, out_conf_buf_;  // the last output planes, reused (reuse_or_detach)
    cv::Mat too_close_taken_;  // R14: pixels of this frame measured at the prior
    std::vector<PairLayer> pyramid_;
    std::vector<LayerBox> boxes_;  // per layer: the pairs pulled and pushed this frame
    std::vector<PairLayer> published_;  // R13: the fill-only push of an uncorrected frame
    cv::Mat alpha_samples_, diff_samples_;  // per pixel, -1 = no sample (warm-up only)
    StepTimes times_;
};

}  // namespace holo::tdf
