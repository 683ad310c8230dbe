#pragma once
// Ground truth of the evaluation: `holo scene gt` (H4's path tracer, cached by the exhibit's
// content hash) renders each view with and without the dynamic foreground; this reads the folder
// it writes (view<k>.exr, view<k>_static.exr, view<k>_coverage.png, gt.yaml) and derives the
// dynamic foreground reflection region of Table 1.
//
// Thread-safety: reentrant.

#include <array>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace holo::eval {

struct GtRequest {
    std::filesystem::path exhibit;   ///< exhibit (variant) file
    int frame = 0;
    int spp = 256;
    int size = 0;                    ///< view width = height; 0 = the exhibit's
    int bounces = 5;
    uint64_t seed = 1;
    int threads = 0;
};

struct GtFrame {
    std::array<cv::Mat, 4> radiance;         ///< CV_32FC3 linear, RGB, with the foreground
    std::array<cv::Mat, 4> radiance_static;  ///< CV_32FC3, same paths without actors
    std::array<cv::Mat, 4> coverage;         ///< CV_8UC1, 255 = object
    std::array<cv::Mat, 4> region;           ///< CV_8UC1, dynamic region (display space, 0.2)
    int spp = 0;
};

/// Runs `holo_scene gt` for the request into `dir` (the verb's cache makes a repeat free),
/// logging to `log`, then loads the result.
Result<GtFrame> ensure_gt(const std::filesystem::path& holo_scene, const GtRequest& r,
                          const std::filesystem::path& dir, const std::filesystem::path& log);
/// Fills the four synthetic cameras' frame caches for frames [start, start + frames) of `exhibit`
/// (plus the gamma_s background frame) with `holo scene cache` (shared/synth/frame_cache.hpp), so
/// all four drivers of a graph run start publishing at once instead of each rendering first (which
/// skews the cameras by seconds). No-op when already complete.
Result<void> prefill_camera_cache(const std::filesystem::path& holo_scene, const std::filesystem::path& exhibit,
                                  int start, int frames, const std::filesystem::path& log);

/// Loads a folder written by `holo scene gt`.
Result<GtFrame> load_gt(const std::filesystem::path& dir);

}  // namespace holo::eval
