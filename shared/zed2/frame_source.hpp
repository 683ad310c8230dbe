#pragma once
// The seam between capture and stereo processing: a source of side-by-side YUYV stereo frames.
// V4l2Source talks to the camera; FakeStereoSource replays images so the streaming path (and the
// unplug / retry policy above it) is tested without hardware.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "shared/core/result.hpp"

namespace holo::zed2 {

/// Capture mode: the side-by-side frame is 2 * eye width wide.
struct CaptureMode {
    int width = 2560;    ///< side-by-side width, pixels (HD: 2 x 1280)
    int height = 720;
    int fps = 30;
};

/// One grabbed frame. `data` stays valid until the next grab() or stop() of the same source.
struct RawStereoFrame {
    std::span<const std::byte> data;   ///< YUYV 4:2:2, `step` bytes per row
    int width = 0;                     ///< side-by-side width, pixels
    int height = 0;
    int step = 0;
    uint64_t sequence = 0;             ///< driver's frame counter
    int64_t stamp_ns = 0;              ///< CLOCK_MONOTONIC
};

enum class GrabStatus {
    kOk,
    kTimeout,        ///< no frame within the timeout; the device is still there
    kDisconnected,   ///< the device went away (unplugged, ENODEV); the caller may reopen later
    kError,          ///< anything else; `error` says what
};

struct GrabResult {
    GrabStatus status = GrabStatus::kError;
    RawStereoFrame frame;
    std::string error;
};

/// A source of YUYV side-by-side frames. Thread-safety: one thread at a time.
class StereoFrameSource {
public:
    virtual ~StereoFrameSource() = default;
    /// Opens the device and starts streaming at `mode`; the mode actually set is in mode().
    virtual Result<void> start(const CaptureMode& mode) = 0;
    virtual GrabResult grab(std::chrono::milliseconds timeout) = 0;
    /// Stops streaming and closes the device; start() may be called again.
    virtual void stop() = 0;
    virtual CaptureMode mode() const = 0;
    virtual std::string describe() const = 0;
};

}  // namespace holo::zed2
