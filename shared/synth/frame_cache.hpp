#pragma once
// The synthetic cameras' frame cache: each camera's background frame and frames [start,
// start + frames) rendered once into <cache root>/frames/<camera_frame_cache_name>/cam<k>/ (PNG
// colour, EXR depth and a raw copy for playback, see raw_frame.hpp), then a marker that says the
// camera's range is complete. The camera_driver fills a missing cache itself; `holo scene cache`
// fills all four before a graph starts, so no driver renders while the graph's clock runs.
//
// Every file is written to a unique temporary name and renamed into place, and the marker last:
// processes that fill or play the same cache at once never see a partial file, and a fill that is
// interrupted is redone rather than played with gaps.
// Thread-safety: reentrant; a SyntheticCamera is used by one thread at a time.

#include <cstdint>
#include <filesystem>
#include <functional>

#include "shared/core/result.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/synthetic_camera.hpp"

namespace holo::synth {

/// <cache root>/frames/<scene::camera_frame_cache_name(ex)>: where the drivers look by default.
std::filesystem::path default_frame_cache_dir(const scene::Exhibit& ex);

/// The frames one camera's cache holds.
struct CacheRange {
    int start = 0;   ///< first frame index
    int frames = 0;  ///< frames from start (> 0)
};

/// dir/cam<k>/complete_<start>_<frames>.
std::filesystem::path cache_marker(const std::filesystem::path& dir, int camera, CacheRange range);
bool cache_complete(const std::filesystem::path& dir, int camera, CacheRange range);

struct CacheFillHooks {
    /// Asked before each frame; true stops the fill with an error (a node being stopped).
    std::function<bool()> should_stop;
    /// Called after each frame written (the background counts as one).
    std::function<void()> frame_done;
};

/// Renders `camera`'s background and range into dir and marks it complete; a no-op when it is
/// complete already. A raw copy that cannot be written is not an error (playback decodes the PNG
/// and EXR instead), so `raw_failures` counts them.
Result<void> fill_camera_cache(SyntheticCamera& camera, const std::filesystem::path& dir, CacheRange range,
                               const CacheFillHooks& hooks = {}, uint64_t* raw_failures = nullptr);

}  // namespace holo::synth
