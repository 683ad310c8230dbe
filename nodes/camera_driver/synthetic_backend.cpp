#include "nodes/camera_driver/synthetic_backend.hpp"

#include <chrono>
#include <cstdlib>

#include <fmt/format.h>

#include "shared/log/log.hpp"
#include "shared/synth/frame_cache.hpp"
#include "shared/synth/raw_frame.hpp"
#include "shared/synth/rgbd_pack.hpp"

namespace holo::camera_driver {

Result<void> SyntheticBackend::open() {
    auto ex = scene::load_exhibit(cfg_.exhibit);
    if (!ex) return ex.error();
    exhibit_ = std::move(ex.value());
    if (!cfg_.sensor) exhibit_.sensor.enabled = false;
    if (cfg_.camera_index >= uint32_t(scene::kSideCount))
        return make_error("camera index {} out of range [0, 3]", cfg_.camera_index);
    // The renderer (the exhibit's ray scenes) only when frames are rendered here: live mode, or a
    // cache that is not complete. Playing a complete cache needs none, and building it was most
    // of a respawned driver's start-up after the libraries (docs/reliability.md, "Start-up").
    if (cfg_.mode != "cache")
        if (auto r = create_camera(); !r) return r;
    info_ = exhibit_.camera_info(static_cast<int>(cfg_.camera_index));
    const std::string file = calibration_file(cfg_.calibration, exhibit_.calibration.string());
    auto pose = calibrated_pose(file, cfg_.camera_index);
    if (!pose) return pose.error();
    if (*pose) std::copy(pose->value().world_from_camera.begin(), pose->value().world_from_camera.end(),
                         info_.world_from_camera);
    pose_ = describe_pose(*pose, file, cfg_.camera_index, "the exhibit");
    frames_ = cfg_.frames > 0 ? cfg_.frames : exhibit_.timeline.frame_count();
    if (frames_ <= 0) return make_error("{}: the timeline has no frames (duration_s 0)", cfg_.exhibit);
    position_ = -cfg_.background_frames;
    if (cfg_.resume_after_seq) {
        // Seqs 0 .. background_frames - 1 were the background frames, then seq background_frames + k
        // is sequence position k (mod frames when looping).
        const int64_t next = int64_t(*cfg_.resume_after_seq) + 1 - cfg_.background_frames;
        if (next >= 0) {
            position_ = cfg_.loop ? next % frames_ : std::min<int64_t>(next, frames_);
            wrapped_ = next >= frames_;
            emitted_ = *cfg_.resume_after_seq + 1;
        }
    }
    if (cfg_.mode == "cache") {
        cache_dir_ = cfg_.cache_dir.empty() ? synth::default_frame_cache_dir(exhibit_)
                                            : std::filesystem::path(cfg_.cache_dir);
        return fill_cache();
    }
    return ok();
}

Result<void> SyntheticBackend::create_camera() {
    auto cam = synth::SyntheticCamera::create(exhibit_, static_cast<int>(cfg_.camera_index), cfg_.threads);
    if (!cam) return cam.error();
    camera_ = std::move(cam.value());
    return ok();
}

Result<void> SyntheticBackend::fill_cache() {
    // `holo scene cache` fills all four cameras before a graph starts (scripts/run_exhibit.sh);
    // a driver that finds its range incomplete renders it here, before it reports ready.
    const synth::CacheRange range{cfg_.start_frame, frames_};
    if (synth::cache_complete(cache_dir_, int(cfg_.camera_index), range)) return ok();
    log::info("cam{}: rendering {} frames into the cache {} (once; `holo scene cache` does it before a launch)",
              cfg_.camera_index, frames_, cache_dir_.string());
    if (auto r = create_camera(); !r) return r;
    auto t0 = std::chrono::steady_clock::now();
    uint64_t raw_failures = 0;
    if (auto r = synth::fill_camera_cache(*camera_, cache_dir_, range, {.should_stop = cfg_.should_stop},
                                          &raw_failures);
        !r)
        return r;
    if (raw_failures > 0)
        log::warn("cam{}: {} frames have no raw copy (the first play decodes them)", cfg_.camera_index, raw_failures);
    log::info("cam{}: cache filled in {:.1f} s", cfg_.camera_index,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return ok();
}

size_t SyntheticBackend::frame_bytes() const { return msgs::rgbd_frame_size(info_.width, info_.height); }

GrabOutcome SyntheticBackend::grab(std::span<std::byte> slot, std::chrono::milliseconds) {
    GrabOutcome out;
    if (position_ >= frames_) {
        if (!cfg_.loop) {
            out.status = GrabStatus::kEnd;
            return out;
        }
        position_ = 0;
        wrapped_ = true;
    }
    uint32_t flags = 0;
    const bool background = position_ < 0;
    if (background) flags |= msgs::kFlagBackground;
    if (wrapped_ && position_ == 0) flags |= msgs::kFlagRestart;
    const int64_t index = background ? synth::kBackgroundIndex : cfg_.start_frame + position_;
    // The planes to fill: the slot's own when it holds a frame of info_'s size, so that a raw copy
    // is read straight into the ring and pack_rgbd_frame() below copies nothing.
    cv::Mat* rgb8 = &frame_.rgb8;
    cv::Mat* depth = &frame_.depth;
    cv::Mat slot_rgb8, slot_depth;
    if (cfg_.mode == "cache" && slot.size() >= frame_bytes()) {
        msgs::RgbdFrame layout{};
        msgs::rgbd_frame_size(info_.width, info_.height, &layout);
        slot_rgb8 = cv::Mat(int(info_.height), int(info_.width), CV_8UC3, slot.data() + layout.color.offset,
                            layout.color.step);
        slot_depth = cv::Mat(int(info_.height), int(info_.width), CV_32FC1, slot.data() + layout.depth.offset,
                             layout.depth.step);
        rgb8 = &slot_rgb8;
        depth = &slot_depth;
    }
    if (cfg_.mode == "cache") {
        // The raw copy beside the PNG and EXR when there is one (made on the first play): decoding
        // both was the driver's whole CPU budget (docs/perf/graph.md).
        const uint64_t failures = play_stats_.raw_failures;
        auto r = synth::play_cached_frame(cache_dir_, static_cast<int>(cfg_.camera_index), index, *rgb8, *depth,
                                          play_stats_);
        if (play_stats_.raw_failures != failures)
            log::warn_throttled(raw_throttle_, "cam{}: playing the PNG and EXR instead of a raw copy ({} times): {}",
                                cfg_.camera_index, play_stats_.raw_failures, play_stats_.last_failure);
        if (!r) {
            ++position_;
            out.status = GrabStatus::kDropped;
            out.message = r.error().message;
            return out;
        }
    } else if (background) {
        camera_->render_background(frame_, emitted_);
    } else {
        camera_->render(static_cast<uint64_t>(index), frame_);
    }
    if (slot.size() < frame_bytes()) {
        out.status = GrabStatus::kDropped;
        out.message = fmt::format("ring slot of {} bytes is smaller than a {}x{} RgbdFrame ({} bytes)", slot.size(),
                                  info_.width, info_.height, frame_bytes());
        ++position_;
        return out;
    }
    const int64_t now_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
    out.bytes = synth::pack_rgbd_frame(slot, info_, *rgb8, *depth, emitted_, now_ns, cfg_.camera_index, flags);
    out.status = GrabStatus::kFrame;
    ++emitted_;
    ++position_;
    return out;
}

std::string SyntheticBackend::describe() const {
    // The exposure steps this camera takes, e.g. ", exposure 1.8x at 2 s, 1x at 3.5 s".
    std::string exposure;
    for (const scene::ExposureStep& s : exhibit_.sensor.exposure_steps)
        if (s.applies_to(static_cast<int>(cfg_.camera_index)))
            exposure += fmt::format("{} {}x at {} s", exposure.empty() ? ", exposure" : ",", s.gain, s.at_s);
    return fmt::format("synthetic {} cam{} {} {} frames{}, {}{}", exhibit_.name, cfg_.camera_index, cfg_.mode, frames_,
                       cfg_.mode == "cache" ? " from " + cache_dir_.string() : "", pose_, exposure);
}

}  // namespace holo::camera_driver
