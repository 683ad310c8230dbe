#pragma once
// A small exhibit for tests that need frames fast (64x36 cameras, ideal sensor, a static checkered
// room): written into `dir/exhibits/<name>.yaml`, with `calibration: ../calibration/<name>.yaml`
// like the exhibits in configs/ (the calibration file itself is not written).

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

namespace holo::camera_driver::test {

inline std::filesystem::path write_tiny_exhibit(const std::filesystem::path& dir, const std::string& name,
                                                bool with_calibration = true) {
    std::filesystem::create_directories(dir / "exhibits");
    const auto path = dir / "exhibits" / (name + ".yaml");
    std::ofstream(path) << fmt::format(R"(name: {0}
timeline: {{duration_s: 0.1, frame_rate_hz: 30}}
virtual_object:
  name: ball
  parts:
    - name: body
      mesh: {{type: sphere, radius: 0.05, segments: 8}}
      material: {{f0: [0.9, 0.9, 0.9], roughness: 0.2}}
cameras: {{width: 64, height: 36, mount_distance_m: 0.31, mount_height_m: -0.06, pitch_deg: 12}}
panorama: {{width: 64, height: 32}}
views: {{width: 16, height: 16}}
sensor: {{enabled: false}}
background:
  - name: room
    mesh: {{type: box, size: [4, 4, 3], inward: true}}
    pose: {{position: [0, 0, 0.5]}}
    texture: {{type: checker, color_a: [0.2, 0.2, 0.2], color_b: [0.8, 0.8, 0.8], scale_m: 0.25}}
{1})",
                                       name, with_calibration ? fmt::format("calibration: ../calibration/{}.yaml\n", name) : "");
    return path;
}

}  // namespace holo::camera_driver::test
