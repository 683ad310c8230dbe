#pragma once
// Factory calibration of a ZED2 / ZED2i, read from the SN<serial>.conf file Stereolabs ships per
// camera (an INI file). One file holds every resolution: [LEFT_CAM_HD], [RIGHT_CAM_HD] hold
// fx fy cx cy k1 k2 p1 p2 k3 (pixels, OpenCV's plumb-bob model, pixel centres on integers), and
// [STEREO] holds Baseline (mm), TY, TZ (mm) and the right camera's rotation as a Rodrigues vector
// RX_<RES>, CV_<RES>, RZ_<RES> (radians; CV is the rotation about y).
// Keys and section names are matched case-insensitively, as Stereolabs' own reader does.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::zed2 {

/// The ZED's capture resolutions (per eye). The side-by-side USB frame is twice as wide.
enum class Resolution { k2K, kFHD, kHD, kVGA };

/// Width and height of one eye at a resolution (2K 2208x1242, FHD 1920x1080, HD 1280x720, VGA 672x376).
std::array<int, 2> eye_size(Resolution r);
/// Frame rates the ZED offers at a resolution (2K 15; FHD 15, 30; HD 15, 30, 60; VGA 15, 30, 60, 100).
std::vector<int> frame_rates(Resolution r);
/// "2K", "FHD", "HD", "VGA": the suffix of the calibration file's section and key names.
std::string_view resolution_name(Resolution r);
/// Parses "2k", "fhd", "hd", "vga" (any case); error lists the allowed values.
Result<Resolution> parse_resolution(std::string_view s);

/// Intrinsics of one eye at one resolution.
struct EyeIntrinsics {
    double fx = 0, fy = 0, cx = 0, cy = 0;      ///< pixels, OpenCV convention (pixel centre at integer)
    std::array<double, 5> distortion{};         ///< k1 k2 p1 p2 k3
};

/// Everything rectification needs for one resolution.
struct StereoCalibration {
    Resolution resolution = Resolution::kHD;
    int width = 0, height = 0;                  ///< one eye, pixels
    EyeIntrinsics left, right;
    double baseline_m = 0;                      ///< right camera centre along +x of the left camera
    double ty_m = 0, tz_m = 0;                  ///< right camera centre offsets in y and z
    std::array<double, 3> rotation_rodrigues{}; ///< (RX, CV, RZ): right camera w.r.t. the left
};

/// An ideal rig of `res` (w x h per eye): both eyes with focal length f pixels, the principal
/// point at the image centre, no distortion, no rotation, the right eye `baseline_m` along +x. For
/// fake sources, tests and benchmarks.
StereoCalibration ideal_calibration(Resolution res, int w, int h, double f, double baseline_m);

/// Parses the text of an SN<serial>.conf. `source` names the file in error messages.
/// Errors name source:line for syntax, or the missing section/key and what is expected.
Result<StereoCalibration> parse_calibration(std::string_view text, Resolution res,
                                            std::string_view source);

/// Reads and parses a calibration file.
Result<StereoCalibration> load_calibration(const std::string& path, Resolution res);

/// Looks for SN<serial>.conf in each directory in order and returns the first that exists.
/// The error lists every path that was tried and says where Stereolabs publishes the file.
Result<std::string> find_calibration_file(std::string_view serial,
                                          const std::vector<std::string>& directories);

/// The default search path: $HOLO_ZED_SETTINGS (if set), /usr/local/zed/settings, ~/.config/holo/zed.
std::vector<std::string> default_calibration_dirs();

}  // namespace holo::zed2
