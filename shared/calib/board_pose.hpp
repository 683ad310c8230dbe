#pragma once
// Extrinsic calibration of a fixed camera in the MR world frame from views of a planar target
// (ChArUco or chessboard) lying at a known pose in the world: detect the target's corners in every
// view, solve one PnP over all of them (camera and target are static, so every view adds
// measurements of the same pose), and compose with the target's world pose.
// Kernels: no files except the YAML writer, no logging.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/result.hpp"

namespace holo::calib {

struct BoardSpec {
    enum class Kind { kCharuco, kChessboard } kind = Kind::kCharuco;
    int squares_x = 7;          ///< squares along the board's x (chessboard: inner corners)
    int squares_y = 5;
    double square_m = 0.04;     ///< side of one square, metres
    double marker_m = 0.03;     ///< ChArUco marker side, metres
    std::string dictionary = "DICT_4X4_50";
    /// "charuco:7x5:0.04:0.03:DICT_4X4_50" or "chessboard:9x6:0.025".
    std::string str() const;
};
/// Parses BoardSpec::str()'s format; the error shows both forms and what was found.
Result<BoardSpec> parse_board(std::string_view spec);

/// A row-major 4x4 rigid transform.
using Pose = cv::Matx44d;
/// From translation (metres) and a Rodrigues rotation vector (radians).
Pose make_pose(const cv::Vec3d& t, const cv::Vec3d& rvec);
Pose inverse(const Pose& p);
/// Angle of the relative rotation (degrees) and distance of the translations (metres).
double rotation_error_deg(const Pose& a, const Pose& b);
double translation_error_m(const Pose& a, const Pose& b);

/// Pinhole intrinsics in the message convention (pixel centre at +0.5), plus plumb-bob distortion.
struct Intrinsics {
    double fx = 0, fy = 0, cx = 0, cy = 0;
    std::vector<double> distortion;   ///< k1 k2 p1 p2 k3 (may be empty)
    cv::Matx33d camera_matrix_opencv() const;   ///< cx, cy shifted to OpenCV's pixel-centre convention
};

struct PoseEstimate {
    Pose camera_from_board;
    double rms_px = 0;      ///< reprojection RMS over all corners used
    int corners = 0;        ///< corner observations used (summed over views)
    int views_used = 0;     ///< views in which the target was found
};

/// Errors: no view shows the target, or too few corners for a pose.
Result<PoseEstimate> estimate_board_pose(const BoardSpec& board, const std::vector<cv::Mat>& views,
                                         const Intrinsics& k);

/// A flat image of the target (for printing, and for synthetic tests), `px_per_square` pixels per
/// square plus a one-square margin, and the homography from that image's pixels to board metres.
cv::Mat draw_board(const BoardSpec& board, int px_per_square, cv::Matx33d* board_from_image = nullptr);

/// Renders the board as `k` sees it at `camera_from_board` over a grey background (tests, --selftest).
cv::Mat render_view(const BoardSpec& board, const Intrinsics& k, const Pose& camera_from_board,
                    cv::Size size, int px_per_square = 80);

/// The camera's pose: world_from_board * inverse(camera_from_board).
Pose world_from_camera(const Pose& world_from_board, const Pose& camera_from_board);

struct CameraCalibration {
    std::string camera_id;      ///< "cam0".."cam3"
    Pose world_from_camera;
    double rms_px = 0;
    int corners = 0;
    int views = 0;
    std::string board;          ///< BoardSpec::str()
};

/// Writes (or updates) configs/calibration/<exhibit>.yaml: other cameras already in the file are
/// kept, this camera's entry replaced. world_from_camera is stored as 16 numbers, column-major
/// (msgs::CameraInfo's convention). Errors name the path.
Result<void> write_calibration(const std::string& path, const std::string& exhibit,
                               const CameraCalibration& cam);
/// Reads one camera's entry back (tests, and consumers of the file). Errors: the file is missing
/// or malformed, has no entry for the camera, or its world_from_camera is not a rigid transform
/// (last row 0 0 0 1, rotation orthonormal with determinant 1 within 1e-4).
Result<CameraCalibration> read_calibration(const std::string& path, const std::string& camera_id);
/// The same, for consumers for which "not calibrated yet" is normal (the camera driver): a missing
/// file or a file without an entry for the camera is nullopt; anything else wrong is an error.
Result<std::optional<CameraCalibration>> read_calibration_if_present(const std::string& path,
                                                                     const std::string& camera_id);

}  // namespace holo::calib
