#pragma once
// Frames with known contents for tests that publish onto rings and compare what comes out of a
// node, a bridge or a bag: every value follows from the frame number, so a receiver can rebuild
// the frame it expects from the stamp it got. Also the small readers those tests use on a
// node's or a script's output files.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace holo::testing {

using Bytes = std::vector<uint8_t>;

/// Stamps of frame i: stamp0_ns + i * period_ns.
struct FrameClock {
    int64_t stamp0_ns = 7'000'000'000;
    int64_t period_ns = 33'333'333;
    int64_t stamp(uint32_t i) const { return stamp0_ns + int64_t{i} * period_ns; }
    /// The frame number of a stamp this clock gave.
    uint32_t index(int64_t stamp_ns) const { return static_cast<uint32_t>((stamp_ns - stamp0_ns) / period_ns); }
};

/// RgbdFrame i of w x h from camera "cam0" (frame 0 flagged as background): colour and depth
/// from an LCG, so frames differ everywhere; with `depth_holes`, about 1 in 11 depths unknown
/// (0) and 1 in 13 too close (-inf), as a stereo camera delivers them.
Bytes rgbd_frame(uint32_t i, uint32_t w, uint32_t h, const FrameClock& clock = {}, bool depth_holes = false);

/// PointCloud i in "world" with `count` points whose position, colour and source pixel follow
/// from i and the point's number.
Bytes cloud_frame(uint32_t i, uint32_t count, const FrameClock& clock = {});

/// `key=value` lines (as the tests' Python readers print them); other lines are passed over.
std::map<std::string, std::string> key_values(std::string_view text);

/// The bytes of a file (empty when it cannot be read).
Bytes read_bytes(const std::filesystem::path& file);

}  // namespace holo::testing
