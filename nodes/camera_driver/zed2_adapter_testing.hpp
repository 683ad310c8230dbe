#pragma once
// Test seam of the zed2 adapter (builds with shared/zed2 only): the adapter over an injected rig
// calibration and frame source instead of USB discovery and V4L2, so the camera driver's zed2 path
// (parameters, pose from the calibration file) runs without a camera.

#include "nodes/camera_driver/zed2_adapter.hpp"
#include "shared/zed2/zed2_backend.hpp"

namespace holo::camera_driver {

std::unique_ptr<CameraBackend> make_zed2_backend(const Zed2Config& cfg, zed2::StereoCalibration rig,
                                                 zed2::Zed2Backend::SourceFactory factory);

}  // namespace holo::camera_driver
