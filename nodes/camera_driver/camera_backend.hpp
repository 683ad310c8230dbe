#pragma once
// The seam between the camera_driver node and where its frames come from. A backend writes one
// msgs::RgbdFrame straight into a ring slot per grab(). Backends: synthetic (shared/synth render
// of an exhibit, live or from a pre-rendered cache), bag (replay of a recorded topic) and zed2
// (shared/zed2's holo::zed2::RgbdBackend behind an adapter; same shape, so the adapter is thin).
// Thread-safety: one thread uses a backend at a time.

#include <chrono>
#include <cstddef>
#include <span>
#include <string>

#include "msgs/camera.hpp"
#include "shared/core/result.hpp"

namespace holo::camera_driver {

enum class GrabStatus {
    kFrame,    ///< a frame was written into the slot: commit `bytes`
    kNoFrame,  ///< nothing this time (timeout, reconnecting); try again
    kDropped,  ///< a frame was unusable (counted); try again
    kEnd,      ///< the source is exhausted (a bag or sequence without loop)
};

struct GrabOutcome {
    GrabStatus status = GrabStatus::kNoFrame;
    size_t bytes = 0;
    std::string message;  ///< for a throttled log line; empty when there is nothing to say
};

class CameraBackend {
public:
    virtual ~CameraBackend() = default;
    /// Prepares the source (renders a cache, opens a bag or a device). Errors are final for this
    /// configuration and say what to fix.
    virtual Result<void> open() = 0;
    /// Calibration of the frames grab() writes (valid after open()).
    virtual msgs::CameraInfo camera_info() const = 0;
    /// Bytes of one RgbdFrame (valid after open()); the ring's slots must be at least this big.
    virtual size_t frame_bytes() const = 0;
    /// True when grab() itself waits for the next frame's time (a device, a real-time bag
    /// replay); false when the node paces grab() at its rate_hz.
    virtual bool self_paced() const = 0;
    /// Writes the next frame into `slot` (>= frame_bytes()), waiting at most `timeout`.
    virtual GrabOutcome grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) = 0;
    /// One line for the status log ("synthetic living_room cam0 cache 240 frames").
    virtual std::string describe() const = 0;
};

}  // namespace holo::camera_driver
