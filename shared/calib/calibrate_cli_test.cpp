// holo-calibrate as a user runs it: synthetic views written to files, the tool run as a process,
// the calibration YAML it writes read back, and the merger restart it asks the dispatcher for.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "shared/calib/board_pose.hpp"

namespace holo::calib {
namespace {

namespace fs = std::filesystem;

int run(const std::string& cmd) {
    int s = std::system(cmd.c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

TEST(CalibrateCli, WritesExhibitCalibrationAndRestartsTheMerger) {
    const fs::path dir = fs::temp_directory_path() / fmt::format("holo_calibrate_cli_{}", ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto board = parse_board("charuco:7x5:0.04:0.03:DICT_4X4_50");
    ASSERT_TRUE(board.ok());
    Intrinsics k{533.0, 533.0, 640.0, 360.0, {}};
    const Pose wfb = make_pose({0.6, -0.14, 0.0}, {0, 0, 0.3});
    const Pose cfb = make_pose({0.0, 0.0, 0.45}, {0.47, 0.1, 0.05}) * make_pose({-0.15, -0.1, 0}, {0, 0, 0});
    std::string images;
    for (int i = 0; i < 2; ++i) {
        const std::string p = (dir / fmt::format("view{}.png", i)).string();
        ASSERT_TRUE(cv::imwrite(p, render_view(*board, k, cfb, cv::Size(1280, 720))));
        images += " " + p;
    }
    // A stand-in dispatcher that records what it was asked to do.
    const std::string fake = (dir / "holo").string(), log = (dir / "holo.log").string();
    std::ofstream(fake) << "#!/bin/sh\necho \"$@\" >> " << log << "\nexit 0\n";
    fs::permissions(fake, fs::perms::owner_all);
    const std::string tool = std::string(HOLO_BINARY_DIR) + "/bin/holo-calibrate";
    const std::string common = tool + " --exhibit demo --camera cam0 --board charuco:7x5:0.04:0.03:DICT_4X4_50"
                               " --board-pose 0.6,-0.14,0,0,0,0.3 --intrinsics 533,533,640,360 --out " +
                               (dir / "calibration").string();
    ASSERT_EQ(run("HOLO_CLI=" + fake + " " + common + images + " > " + (dir / "out.txt").string()), 0);
    auto cal = read_calibration((dir / "calibration/demo.yaml").string(), "cam0");
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    const Pose truth = world_from_camera(wfb, cfb);
    EXPECT_LT(1000 * translation_error_m(cal->world_from_camera, truth), 5.0);
    EXPECT_LT(rotation_error_deg(cal->world_from_camera, truth), 0.5);
    EXPECT_EQ(cal->views, 2);
    auto read_log = [&] {
        std::ifstream l(log);
        std::vector<std::string> lines;
        for (std::string line; std::getline(l, line);) lines.push_back(line);
        fs::remove(log);
        return lines;
    };
    // Default: the driver of that camera (it reads the pose from the file), then the merger.
    auto lines = read_log();
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "node restart camera_driver0");
    EXPECT_EQ(lines[1], "node restart point_cloud_merger");

    // --restart replaces the default node list (the driver included).
    ASSERT_EQ(run("HOLO_CLI=" + fake + " " + common + " --restart cam0_driver --restart point_cloud_merger" +
                  images + " > /dev/null"), 0);
    lines = read_log();
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "node restart cam0_driver");
    EXPECT_EQ(lines[1], "node restart point_cloud_merger");

    // --driver names the driver; --override-pose passes the pose as a zed2 override; --launch and
    // --socket are passed on to every restart.
    ASSERT_EQ(run("HOLO_CLI=" + fake + " " + common + " --driver zed_left --override-pose --launch exhibit" + images +
                  " > /dev/null"), 0);
    lines = read_log();
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0].rfind("node restart zed_left zed2.world_from_camera:=[", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(", 1] --launch exhibit"), std::string::npos) << lines[0];
    EXPECT_EQ(lines[1], "node restart point_cloud_merger --launch exhibit");
    ASSERT_EQ(run("HOLO_CLI=" + fake + " " + common + " --socket /tmp/x.sock" + images + " > /dev/null"), 0);
    lines = read_log();
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0], "node restart camera_driver0 --socket /tmp/x.sock");
    EXPECT_EQ(lines[1], "node restart point_cloud_merger --socket /tmp/x.sock");

    // A failing restart is reported with exit code 3, the file is still written.
    std::ofstream(fake) << "#!/bin/sh\nexit 4\n";
    EXPECT_EQ(run("HOLO_CLI=" + fake + " " + common + images + " 2>/dev/null >/dev/null"), 3);
    // --no-restart; usage and missing-target errors.
    EXPECT_EQ(run("HOLO_CLI=/nonexistent " + common + " --no-restart" + images + " >/dev/null"), 0);
    EXPECT_EQ(run(tool + " --exhibit demo 2>/dev/null"), 2);
    const std::string blank = (dir / "blank.png").string();
    cv::imwrite(blank, cv::Mat(720, 1280, CV_8UC1, cv::Scalar(128)));
    EXPECT_EQ(run(common + " --no-restart " + blank + " 2>/dev/null"), 1);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace holo::calib
