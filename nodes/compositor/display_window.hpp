#pragma once
// The compositor's on-screen output through GLFW 3 (one window, fullscreen on a chosen monitor, or
// one fullscreen window per monitor). Windows never block the node: present() draws the latest
// canvas and polls events; a closed window is reported, not fatal.
// Thread-safety: use from the thread that created it (GLFW's rule).

#include <cstdint>
#include <memory>
#include <string>

#include "shared/core/result.hpp"

namespace holo::compositor {

enum class WindowMode { kWindow, kFullscreen, kPerMonitor };

class DisplayWindow {
public:
    /// Opens the window(s) for a canvas of canvas_w x canvas_h. kPerMonitor splits the canvas into
    /// `regions` equal columns (the four-monitor strip), one per monitor starting at `monitor`.
    static Result<std::unique_ptr<DisplayWindow>> open(WindowMode mode, int monitor, int canvas_w,
                                                       int canvas_h, int regions,
                                                       const std::string& title);
    ~DisplayWindow();
    /// Draws an RGBA8 canvas (rows top to bottom) scaled to fit each window, and polls events.
    void present(const uint8_t* rgba, int width, int height);
    /// True once every window was closed by the user.
    bool closed() const;

private:
    DisplayWindow() = default;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace holo::compositor
