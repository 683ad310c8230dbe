#pragma once
// The foreground mask phi_i (paper Section 3.2): OpenCV's MOG2 trained on the static background
// frames gamma_s, plus depth as a second cue, morphological clean-up and a minimum blob size.
// Pure kernel: no shm, no YAML, no logging.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "shared/seq/sequence_guard.hpp"

namespace holo::bgs {

// The re-initialisation detector lives in shared/seq (one copy for every node).
using seq::Reinit;
using seq::reinit_name;
using seq::SequenceGuard;

struct MaskParams {
    int history = 200;                ///< MOG2 history (frames)
    double var_threshold = 16.0;      ///< MOG2 squared Mahalanobis threshold
    bool detect_shadows = true;       ///< MOG2 marks shadows, which count as background
    double learning_rate = 0.0;       ///< after training; 0 = the model is frozen
    bool learn_background_only = true;  ///< with learning_rate > 0: learn only where phi_i is 0
    bool use_depth = true;            ///< depth as a second cue
    float depth_margin_m = 0.05f;     ///< |d - d_bg| within margin = background
    float depth_margin_per_m2 = 0.01f;  ///< margin grows with d_bg^2 (stereo noise ~ z^2)
    float min_depth_m = 0.2f;         ///< nearer depth is invalid
    float max_depth_m = 20.0f;        ///< farther depth is invalid
    int open_px = 3;                  ///< opening kernel (removes specks), 0 = off
    int close_px = 7;                 ///< closing kernel (closes gaps), 0 = off
    int min_blob_px = 400;            ///< connected components smaller than this are dropped
    float process_scale = 0.5f;       ///< the model runs at this fraction of the frame size; the
                                      ///< mask is scaled back (kernel sizes and min_blob_px stay
                                      ///< in full-resolution pixels)
    bool compensate_gain = true;      ///< divide a frame by its global gain to the background
    double gain_threshold = 0.08;     ///< |g - 1| at or below this leaves the frame untouched
    int gain_step_px = 4;             ///< the gain's sample grid, in working-resolution pixels
    bool clipped_from_background = true;  ///< compensating: a channel clipped at 255 where the
                                          ///< background would clip too takes its value
};

/// MOG2 + depth cue + clean-up for one camera. Thread-safety: one thread at a time.
class ForegroundMasker {
public:
    explicit ForegroundMasker(const MaskParams& params = {});

    /// Forgets the trained model (MOG2 and the background depth).
    void reset();
    /// Learns one static background frame gamma_s (colour CV_8UC3, depth CV_32F metres).
    void train(const cv::Mat& color, const cv::Mat& depth);
    int background_frames() const { return background_frames_; }
    bool trained() const { return background_frames_ > 0; }
    cv::Size size() const { return size_; }

    /// phi_i of a live frame into `mask` (CV_8U, 255 foreground). Untrained, MOG2 learns from the
    /// live frames as it goes (its automatic rate) and depth decides nothing.
    /// Returns the number of foreground pixels.
    int segment(const cv::Mat& color, const cv::Mat& depth, cv::Mat& mask);

    /// The mean depth of the background frames per pixel of the working resolution
    /// (process_scale x the frame size; 0 where none was valid).
    const cv::Mat& background_depth() const { return bg_depth_; }

    /// The global gain g of the last segmented frame to MOG2's background image (1 when there
    /// was no estimate) and whether the frame was divided by it (|g - 1| > gain_threshold).
    double last_gain() const { return last_gain_; }
    bool gain_applied() const { return gain_applied_; }

    struct StepTimes {
        double resize_ms = 0, gain_ms = 0, mog2_ms = 0, depth_ms = 0, morph_ms = 0, blobs_ms = 0, learn_ms = 0;
    };
    const StepTimes& last_times() const { return times_; }

private:
    void depth_cue(const cv::Mat& depth, cv::Mat& mask) const;
    void learn(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& mask);
    double estimate_gain(const cv::Mat& color);
    void compensate_gain();

    MaskParams params_;
    cv::Ptr<cv::BackgroundSubtractorMOG2> mog2_;
    cv::Size size_;
    int background_frames_ = 0;
    cv::Mat bg_sum_, bg_count_, bg_depth_;
    void to_work(const cv::Mat& color, const cv::Mat& depth);

    cv::Mat work_color_, work_depth_, work_mask_;
    cv::Mat bg_image_;                 // MOG2's background image, refreshed when the model changes
    bool bg_image_stale_ = true;
    bool prev_mask_valid_ = false;     // work_mask_ holds the last live frame's phi_i
    std::vector<float> ratios_;
    double last_gain_ = 1.0;
    bool gain_applied_ = false;
    cv::Mat labels_, stats_, centroids_, open_kernel_, close_kernel_;
    cv::Size work_size_;
    int min_blob_work_px_ = 0;
    StepTimes times_;
};

/// Mask-making for a stream: background frames train, live frames are segmented, and the model
/// is re-initialised when the frame size changes, the camera restarts or the sequence jumps.
class BackgroundSubtractor {
public:
    explicit BackgroundSubtractor(const MaskParams& params = {}, uint64_t max_seq_gap = 30);

    struct Output {
        Reinit reinit = Reinit::kNone;
        bool background_frame = false;  ///< the frame was gamma_s: trained on, mask empty
        int foreground_pixels = 0;
    };
    /// flags: msgs kFlagBackground / kFlagRestart of the RgbdFrame.
    Output process(const cv::Mat& color, const cv::Mat& depth, uint64_t seq, uint32_t flags,
                   cv::Mat& mask);
    const ForegroundMasker& masker() const { return masker_; }

private:
    ForegroundMasker masker_;
    SequenceGuard guard_;
    bool retrain_ = false;  // the next background frame starts a fresh model
};

}  // namespace holo::bgs
