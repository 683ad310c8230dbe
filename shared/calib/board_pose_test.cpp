// Extrinsic calibration on synthetic renders of the target from known poses: pose error in mm
// and degrees, for ChArUco and chessboard, one and several views; the YAML round trip.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/calib/board_pose.hpp"

namespace holo::calib {
namespace {

Intrinsics zed_hd_half() {  // a rectified ZED2 HD frame (1280x720)
    Intrinsics k;
    k.fx = k.fy = 533.0;
    k.cx = 640;
    k.cy = 360;
    return k;
}

// The board lies on the pyramid base top plane (z = 0), 0.6 m in front of camera 0's side.
Pose world_from_board() { return make_pose({0.6, -0.14, 0.0}, {0, 0, 0.3}); }

// Camera 0 looking down at the board's centre from 0.45 m, tilted 27 degrees: a ground-truth
// world_from_camera (the same for both boards, whose centres are near (0.15, 0.1)).
Pose true_world_from_camera() {
    Pose look = make_pose({0.0, 0.0, 0.45}, {0.47, 0.1, 0.05}) * make_pose({-0.15, -0.1, 0}, {0, 0, 0});
    return world_from_board() * inverse(look);
}

std::vector<cv::Mat> views(const BoardSpec& b, const Intrinsics& k, const Pose& cfb, int n, uint32_t seed) {
    std::vector<cv::Mat> out;
    std::mt19937 rng(seed);
    for (int i = 0; i < n; ++i) {
        cv::Mat v = render_view(b, k, cfb, cv::Size(1280, 720));
        cv::Mat noise(v.size(), CV_16S);
        cv::randn(noise, 0, 4);  // sensor noise differs per view; the scene does not
        cv::Mat v16;
        v.convertTo(v16, CV_16S);
        v16 += noise;
        v16.convertTo(v, CV_8U);
        cv::GaussianBlur(v, v, cv::Size(3, 3), 0.7);
        out.push_back(v);
    }
    return out;
}

void check(const BoardSpec& b, int n_views, double max_mm, double max_deg) {
    const Intrinsics k = zed_hd_half();
    const Pose cfb = inverse(true_world_from_camera()) * world_from_board();
    auto est = estimate_board_pose(b, views(b, k, cfb, n_views, 11), k);
    ASSERT_TRUE(est.ok()) << est.error().message;
    const Pose wfc = world_from_camera(world_from_board(), est->camera_from_board);
    const double mm = 1000 * translation_error_m(wfc, true_world_from_camera());
    const double deg = rotation_error_deg(wfc, true_world_from_camera());
    std::printf("%s, %d view(s): %d corners, rms %.3f px, camera pose error %.2f mm, %.3f deg\n",
                b.str().c_str(), n_views, est->corners, est->rms_px, mm, deg);
    EXPECT_EQ(est->views_used, n_views);
    EXPECT_LT(est->rms_px, 0.5);
    EXPECT_LT(mm, max_mm);
    EXPECT_LT(deg, max_deg);
}

TEST(BoardPose, CharucoSingleAndMultiView) {
    auto b = parse_board("charuco:7x5:0.04:0.03:DICT_4X4_50");
    ASSERT_TRUE(b.ok()) << b.error().message;
    check(*b, 1, 5.0, 0.5);
    check(*b, 4, 5.0, 0.5);
}

TEST(BoardPose, Chessboard) {
    auto b = parse_board("chessboard:9x6:0.025");
    ASSERT_TRUE(b.ok()) << b.error().message;
    check(*b, 3, 5.0, 0.5);
}

TEST(BoardPose, NoTargetIsAnError) {
    auto b = parse_board("charuco:7x5:0.04:0.03:DICT_4X4_50");
    ASSERT_TRUE(b.ok());
    std::vector<cv::Mat> blank{cv::Mat(360, 640, CV_8UC1, cv::Scalar(128))};
    auto e = estimate_board_pose(*b, blank, zed_hd_half());
    ASSERT_FALSE(e.ok());
    EXPECT_NE(e.error().message.find("not found"), std::string::npos);
}

TEST(BoardPose, ParseErrorsListForms) {
    EXPECT_FALSE(parse_board("charuco:7x5:0.04").ok());
    EXPECT_FALSE(parse_board("charuco:7x5:0.04:0.05:DICT_4X4_50").ok());  // marker >= square
    auto d = parse_board("charuco:7x5:0.04:0.03:DICT_9X9");
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.error().message.find("DICT_4X4_50"), std::string::npos);
    auto c = parse_board("chessboard:9x6:0.025");
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->str(), "chessboard:9x6:0.025");
}

TEST(CalibrationFile, WritesColumnMajorAndKeepsOtherCameras) {
    namespace fs = std::filesystem;
    const std::string path = (fs::temp_directory_path() / fmt::format("holo_calib_{}.yaml", ::getpid())).string();
    fs::remove(path);
    CameraCalibration a{"cam0", true_world_from_camera(), 0.2, 96, 4, "charuco:7x5:0.04:0.03:DICT_4X4_50"};
    CameraCalibration b{"cam1", world_from_board(), 0.3, 40, 1, "chessboard:9x6:0.025"};
    ASSERT_TRUE(write_calibration(path, "demo", a).ok());
    ASSERT_TRUE(write_calibration(path, "demo", b).ok());
    auto ra = read_calibration(path, "cam0");
    ASSERT_TRUE(ra.ok()) << ra.error().message;
    EXPECT_LT(translation_error_m(ra->world_from_camera, a.world_from_camera), 1e-9);
    EXPECT_LT(rotation_error_deg(ra->world_from_camera, a.world_from_camera), 1e-4);  // acos near 1: 1e-6 deg is rounding
    EXPECT_EQ(ra->corners, 96);
    auto rb = read_calibration(path, "cam1");
    ASSERT_TRUE(rb.ok());
    EXPECT_EQ(rb->board, "chessboard:9x6:0.025");
    // Column-major: the translation is elements 12..14 of the list.
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("column-major"), std::string::npos);
    EXPECT_FALSE(read_calibration(path, "cam3").ok());
    fs::remove(path);
}

TEST(CalibrationFile, IfPresentAndRigidity) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / fmt::format("holo_calib_present_{}", ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string path = (dir / "x.yaml").string();
    // No file, then a file without the camera: not calibrated yet, not an error.
    auto none = read_calibration_if_present(path, "cam0");
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->has_value());
    EXPECT_FALSE(read_calibration(path, "cam0").ok());
    const Pose p = make_pose({0.1, 0.2, 0.3}, {0.2, -0.1, 1.2});
    ASSERT_TRUE(write_calibration(path, "x", {"cam1", p, 0.2, 10, 1, "b"}).ok());
    auto other = read_calibration_if_present(path, "cam0");
    ASSERT_TRUE(other.ok());
    EXPECT_FALSE(other->has_value());
    auto one = read_calibration_if_present(path, "cam1");
    ASSERT_TRUE(one.ok() && one->has_value());
    EXPECT_LT(translation_error_m((*one)->world_from_camera, p), 1e-8);
    // Malformed YAML, a scaled matrix, a mirror and a projective last row are errors naming the file.
    for (const char* bad : {"cameras: {cam1: [",
                            "cameras:\n  cam1:\n    world_from_camera: [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]\n",
                            "cameras:\n  cam1:\n    world_from_camera: [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n",
                            "cameras:\n  cam1:\n    world_from_camera: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"}) {
        std::ofstream(path) << bad;
        auto r = read_calibration_if_present(path, "cam1");
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.error().message.rfind(path + ":", 0), 0u) << r.error().message;
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace holo::calib
