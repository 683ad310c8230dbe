#include "shared/synth/frame_cache.hpp"

#include <fmt/format.h>

#include "shared/core/atomic_file.hpp"
#include "shared/synth/raw_frame.hpp"

namespace holo::synth {
namespace fs = std::filesystem;

fs::path default_frame_cache_dir(const scene::Exhibit& ex) {
    return files::cache_root() / "frames" / scene::camera_frame_cache_name(ex);
}

fs::path cache_marker(const fs::path& dir, int camera, CacheRange range) {
    return dir / fmt::format("cam{}", camera) / fmt::format("complete_{}_{}", range.start, range.frames);
}

bool cache_complete(const fs::path& dir, int camera, CacheRange range) {
    std::error_code ec;
    return fs::exists(cache_marker(dir, camera, range), ec);
}

namespace {

Result<void> write_entry(const fs::path& dir, int camera, int64_t index, const CameraFrame& f,
                         uint64_t* raw_failures) {
    if (auto r = write_cached_frame(dir, camera, index, f.rgb8, f.depth); !r) return r;
    // Both files are lossless, so the rendered planes are what they decode to.
    if (auto r = write_raw_frame(dir, camera, index, f.rgb8, f.depth); !r && raw_failures) ++*raw_failures;
    return ok();
}

}  // namespace

Result<void> fill_camera_cache(SyntheticCamera& camera, const fs::path& dir, CacheRange range,
                               const CacheFillHooks& hooks, uint64_t* raw_failures) {
    const int cam = camera.index();
    if (range.frames <= 0) return make_error("cam{}: a cache range needs frames > 0, got {}", cam, range.frames);
    if (cache_complete(dir, cam, range)) return ok();
    CameraFrame f;
    camera.render_background(f);
    if (auto r = write_entry(dir, cam, kBackgroundIndex, f, raw_failures); !r) return r;
    if (hooks.frame_done) hooks.frame_done();
    for (int k = 0; k < range.frames; ++k) {
        if (hooks.should_stop && hooks.should_stop())
            return make_error("cam{}: cache fill stopped after {} of {} frames", cam, k, range.frames);
        camera.render(static_cast<uint64_t>(range.start + k), f);
        if (auto r = write_entry(dir, cam, range.start + k, f, raw_failures); !r) return r;
        if (hooks.frame_done) hooks.frame_done();
    }
    return files::write_file_atomic(cache_marker(dir, cam, range), "ok\n");
}

}  // namespace holo::synth
