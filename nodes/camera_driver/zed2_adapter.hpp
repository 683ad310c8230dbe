#pragma once
// The zed2 backend: shared/zed2's holo::zed2::Zed2Backend (engineer-owned there) behind the
// CameraBackend seam. Built only when the shared/zed2 unit is part of the build.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nodes/camera_driver/camera_backend.hpp"

namespace holo::camera_driver {

struct Zed2Config {
    std::string serial;               ///< "" = the only camera present
    std::string resolution = "hd";    ///< 2k | fhd | hd | vga (per eye)
    int fps = 30;
    double depth_scale = 0.5;
    std::string matcher = "sgbm";     ///< sgbm | bm
    int num_disparities = 0;          ///< 0 = derived from near_m; else a multiple of 16 in [16, 512]
    int block_size = 5;               ///< odd, 1..51 (bm: 5..51)
    double near_m = 0.5;              ///< closest depth searched when num_disparities is 0
    std::string calibration_file;     ///< "" = SN<serial>.conf from calibration_dirs
    std::vector<std::string> calibration_dirs;  ///< empty = shared/zed2's default search path
    int backoff_initial_ms = 250;     ///< reconnect backoff after an unplug, doubling up to max
    int backoff_max_ms = 5000;
    uint32_t camera_index = 0;
    std::array<double, 16> world_from_camera{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    /// Camera-pose calibration: "" = the `exhibit`'s `calibration:` key (none without an exhibit),
    /// "none" = world_from_camera, else a file. An entry for cam<k> there wins over world_from_camera.
    std::string calibration;
    std::string exhibit;              ///< the exhibit this camera belongs to ("" = none)
};

/// nullptr when this build has no shared/zed2.
std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config& cfg);
bool zed2_available();

}  // namespace holo::camera_driver
