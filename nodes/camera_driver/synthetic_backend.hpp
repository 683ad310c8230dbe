#pragma once
// The synthetic backend: frames of one camera of an exhibit (shared/synth). Two modes:
//   live   renders each frame when grabbed (one Embree scene per process, `threads` threads);
//   cache  plays a pre-rendered frame cache (PNG colour + EXR depth per frame, the layout of
//          `holo scene render`), rendering it first when missing; each frame is played from its
//          raw copy (shared/synth/raw_frame.hpp), made when the cache is filled or on first play. Use it when live rendering
//          cannot keep the rate (docs/perf/scene.md has the numbers).
// The sequence starts with `background_frames` frames of the static background (gamma_s, flag
// msgs::kFlagBackground), then frames start_frame .. start_frame + frames - 1, then loops (the
// first frame after a wrap carries msgs::kFlagRestart) or ends.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "nodes/camera_driver/calibration_pose.hpp"
#include "nodes/camera_driver/camera_backend.hpp"
#include "shared/log/log.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/raw_frame.hpp"
#include "shared/synth/synthetic_camera.hpp"

namespace holo::camera_driver {

struct SyntheticConfig {
    std::string exhibit;              ///< exhibit YAML path
    uint32_t camera_index = 0;
    std::string mode = "cache";       ///< live | cache
    std::string cache_dir;            ///< "" = <cache root>/frames/<exhibit>-<hash>-<sensor>
    int threads = 1;                  ///< render threads (live mode and cache filling)
    int start_frame = 0;
    int frames = 0;                   ///< 0 = the exhibit's timeline
    int background_frames = 1;
    bool loop = true;
    bool sensor = true;               ///< false: ideal colour and depth (sensor model off)
    /// Camera-pose calibration file: "" = the exhibit's `calibration:` key, "none" = the exhibit's
    /// camera pose. An entry for cam<k> there sets CameraInfo.world_from_camera; the frames are
    /// still rendered from the exhibit's pose (where the synthetic camera really is), so a
    /// calibration error shows up downstream as it would with real cameras.
    std::string calibration;
    /// Polled between frames while the cache fills (minutes); true abandons the fill (no marker is
    /// written, so the next start renders it again). The node passes its stop flag.
    std::function<bool()> should_stop;
    /// The header seq of the newest frame on the output ring when this process started (a
    /// respawn), if any: the sequence resumes after it, at the timeline position that seq stands
    /// for, as a real camera's stream continues in time. Unset: from the background frames.
    std::optional<uint64_t> resume_after_seq;
};

class SyntheticBackend final : public CameraBackend {
public:
    explicit SyntheticBackend(SyntheticConfig cfg) : cfg_(std::move(cfg)) {}
    Result<void> open() override;
    msgs::CameraInfo camera_info() const override { return info_; }
    size_t frame_bytes() const override;
    bool self_paced() const override { return false; }
    GrabOutcome grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) override;
    std::string describe() const override;
    const std::filesystem::path& cache_dir() const { return cache_dir_; }

private:
    Result<void> create_camera();
    Result<void> fill_cache();
    SyntheticConfig cfg_;
    scene::Exhibit exhibit_;
    std::unique_ptr<synth::SyntheticCamera> camera_;  ///< live mode and cache filling only
    msgs::CameraInfo info_{};
    std::filesystem::path cache_dir_;
    std::string pose_;        ///< where CameraInfo.world_from_camera came from (describe())
    int frames_ = 0;
    uint64_t emitted_ = 0;    ///< frames written so far (the seq)
    int64_t position_ = 0;    ///< next position in the sequence (negative: background frames)
    bool wrapped_ = false;
    synth::CameraFrame frame_;
    synth::CachePlayStats play_stats_;
    log::Throttle raw_throttle_;
};

}  // namespace holo::camera_driver
