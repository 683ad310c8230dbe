#pragma once
// The zed2 backend: shared/zed2's holo::zed2::Zed2Backend (engineer-owned there) behind the
// CameraBackend seam. Built only when the shared/zed2 unit is part of the build.

#include <array>
#include <memory>

#include "nodes/camera_driver/camera_backend.hpp"

namespace holo::camera_driver {

struct Zed2Config {
    std::string serial;               ///< "" = the only camera present
    std::string resolution = "hd";    ///< 2k | fhd | hd | vga (per eye)
    int fps = 30;
    double depth_scale = 0.5;
    std::string calibration_file;     ///< "" = SN<serial>.conf from the default directories
    uint32_t camera_index = 0;
    std::array<double, 16> world_from_camera{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

/// nullptr when this build has no shared/zed2.
std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config& cfg);
bool zed2_available();

}  // namespace holo::camera_driver
