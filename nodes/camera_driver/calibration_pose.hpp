#pragma once
// The camera's pose from a calibration file (configs/calibration/<exhibit>.yaml, written by
// `holo calibrate`, read with holo::calib::read_calibration): when the file has an entry for
// cam<k>, its world_from_camera replaces the configured pose in the CameraInfo the driver
// publishes. Read when the backend opens, so `holo node restart <driver>` applies a new calibration.

#include <array>
#include <optional>
#include <string>

#include "shared/core/result.hpp"

namespace holo::camera_driver {

struct CalibratedPose {
    std::array<double, 16> world_from_camera{};  ///< column-major (msgs::CameraInfo convention)
    std::string file;                            ///< where it came from
};

/// Which file the `calibration` parameter names: "none" = no file, "" = `exhibit_calibration`
/// (the exhibit's `calibration:` key, may be empty), anything else = that path.
std::string calibration_file(const std::string& param, const std::string& exhibit_calibration);

/// The pose of camera `camera_index` in `file`. nullopt when `file` is empty, does not exist or has
/// no entry for cam<k> (not calibrated yet: the configured pose stays); an error when it exists
/// but is malformed or its matrix is not rigid (the message names the file and line).
Result<std::optional<CalibratedPose>> calibrated_pose(const std::string& file, uint32_t camera_index);

/// One phrase for the status line: "pose from FILE" or "pose from the exhibit (FILE has no cam2)".
std::string describe_pose(const std::optional<CalibratedPose>& pose, const std::string& file, uint32_t camera_index,
                          const char* fallback);

}  // namespace holo::camera_driver
