#include "nodes/camera_driver/calibration_pose.hpp"

#include <fmt/format.h>

#include "shared/calib/board_pose.hpp"

namespace holo::camera_driver {

std::string calibration_file(const std::string& param, const std::string& exhibit_calibration) {
    if (param == "none") return {};
    return param.empty() ? exhibit_calibration : param;
}

Result<std::optional<CalibratedPose>> calibrated_pose(const std::string& file, uint32_t camera_index) {
    if (file.empty()) return std::optional<CalibratedPose>();
    auto c = calib::read_calibration_if_present(file, fmt::format("cam{}", camera_index));
    if (!c) return c.error();
    if (!c->has_value()) return std::optional<CalibratedPose>();
    CalibratedPose p;
    p.file = file;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) p.world_from_camera[col * 4 + row] = (*c)->world_from_camera(row, col);
    return std::optional<CalibratedPose>(p);
}

std::string describe_pose(const std::optional<CalibratedPose>& pose, const std::string& file, uint32_t camera_index,
                          const char* fallback) {
    if (pose) return "pose from " + pose->file;
    if (file.empty()) return fmt::format("pose from {}", fallback);
    return fmt::format("pose from {} ({} has no cam{} yet)", fallback, file, camera_index);
}

}  // namespace holo::camera_driver
