// Calibration in a running graph: `holo launch` runs two synthetic camera drivers (cache mode, a
// small exhibit whose `calibration:` key names a file that does not exist yet), a stand-in front
// end for camera 0 and the point cloud merger. `holo calibrate` then computes a moved pose for cam0
// from rendered target views and, by default, hot-restarts camera_driver0 and point_cloud_merger.
// Asserted: the frames on cam0/rgbd carry the new world_from_camera, the merger's cloud is the old
// cloud moved by exactly that change of pose, and the nodes that were not restarted kept running
// (same pid, publish counters advancing).

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "nodes/camera_driver/tests/tiny_exhibit.hpp"
#include "shared/calib/board_pose.hpp"
#include "shared/ring/ring.hpp"
#include "shared/scene/scene.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string launch_file(const fs::path& exhibit, const fs::path& cache) {
    auto driver = [&](int k) {
        return fmt::format(R"(  - node:
      name: camera_driver{0}
      executable: camera_driver
      params:
        backend: synthetic
        camera_index: {0}
        rate_hz: 20
        synthetic: {{exhibit: "{1}", mode: cache, cache_dir: "{2}", frames: 2, background_frames: 1, loop: true}}
      remap: ["rgbd:=cam{0}/rgbd"]
)",
                           k, exhibit.string(), cache.string());
    };
    return R"(launch:
  - topic: {name: cam0/rgbd, type: holo/RgbdFrame, slot_size: 64KiB}
  - topic: {name: cam1/rgbd, type: holo/RgbdFrame, slot_size: 64KiB}
  - topic: {name: cam0/fg, type: holo/ForegroundFrame, slot_size: 64KiB}
  - topic: {name: merger/cloud, type: holo/PointCloud, slot_size: 1MiB}
  - node:
      name: point_cloud_merger
      executable: point_cloud_merger
      params: {cameras: [0], voxel_leaf_m: 0, outlier: none, expand: false, deadline_ms: 1000}
      remap: ["fg0:=cam0/fg", "fg1:=cam0/fg", "fg2:=cam0/fg", "fg3:=cam0/fg", "cloud:=merger/cloud"]
  - node:
      name: front_end0
      executable: calib_graph_foreground
      remap: ["rgbd:=cam0/rgbd", "fg:=cam0/fg"]
)" + driver(0) + driver(1);
}

std::array<double, 16> pose_of(const msgs::CameraInfo& c) {
    std::array<double, 16> a;
    std::copy(c.world_from_camera, c.world_from_camera + 16, a.begin());
    return a;
}

std::array<double, 16> column_major(const calib::Pose& p) {
    std::array<double, 16> a;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) a[col * 4 + row] = p(row, col);
    return a;
}

calib::Pose from_column_major(const double* m) {
    calib::Pose p;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) p(row, col) = m[col * 4 + row];
    return p;
}

/// The next RgbdFrame on the ring satisfying `pred`, within `timeout`.
std::optional<msgs::RgbdFrame> next_frame(ring::Reader& r, std::chrono::seconds timeout,
                                          const std::function<bool(const msgs::RgbdFrame&)>& pred) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (auto s = r.wait(50ms)) {
            msgs::RgbdFrame f;
            std::memcpy(&f, s->data().data(), sizeof f);
            if (pred(f)) return f;
        }
    }
    return std::nullopt;
}

struct Cloud {
    msgs::PointCloud header;
    std::vector<msgs::CloudPoint> points;
};

std::optional<Cloud> next_cloud(ring::Reader& r, std::chrono::seconds timeout,
                                const std::function<bool(const msgs::PointCloud&)>& pred) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (auto s = r.wait(50ms)) {
            Cloud c;
            std::memcpy(&c.header, s->data().data(), sizeof c.header);
            if (!pred(c.header)) continue;
            const auto* p = msgs::cloud_points(s->data().data(), c.header);
            c.points.assign(p, p + c.header.count);
            return c;
        }
    }
    return std::nullopt;
}

TEST(CalibGraph, CalibrateMovesCameraPoseInRunningGraph) {
    const std::string name = test::unique_name("calib");
    const fs::path dir = fs::temp_directory_path() / ("holo_" + name);
    fs::remove_all(dir);
    const fs::path exhibit = camera_driver::test::write_tiny_exhibit(dir, "calib_graph");
    auto ex = scene::load_exhibit(exhibit);
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    const auto exhibit_pose = pose_of(ex->camera_info(0));
    const fs::path launch = dir / "graph.yaml";
    std::ofstream(launch) << launch_file(exhibit, dir / "cache");

    test::LaunchProcess l(launch.string(), name);
    ASSERT_TRUE(l.wait_all("running", 4, 30)) << l.log();
    auto rgbd = ring::Reader::open(name, "cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), ring::Mode::kLive);
    ASSERT_TRUE(rgbd.ok()) << rgbd.error().message;
    auto cloud = ring::Reader::open(name, "merger/cloud", ring::type_id<msgs::PointCloud>(), ring::Mode::kLive);
    ASSERT_TRUE(cloud.ok()) << cloud.error().message;

    // Before: the exhibit's pose, in the frames and in the merger's cloud.
    auto before = next_frame(*rgbd, 20s, [](const msgs::RgbdFrame&) { return true; });
    ASSERT_TRUE(before) << l.log();
    EXPECT_EQ(pose_of(before->info), exhibit_pose);
    auto old_cloud = next_cloud(*cloud, 20s, [](const msgs::PointCloud& c) { return c.count > 0; });
    ASSERT_TRUE(old_cloud) << l.log();
    EXPECT_EQ(pose_of(old_cloud->header.cameras[0]), exhibit_pose);
    EXPECT_EQ(old_cloud->header.count, 64u * 36u) << "the room is seen everywhere, every pixel lifted";
    auto nodes_before = l.nodes();

    // Target views from cam0 at a moved pose: 4 cm along y, 2 cm up, turned 3 degrees about z.
    const calib::Pose old_wfc = from_column_major(exhibit_pose.data());
    const calib::Pose moved = calib::make_pose({0.0, 0.04, 0.02}, {0.0, 0.0, 3.0 * CV_PI / 180.0}) * old_wfc;
    auto board = calib::parse_board("charuco:7x5:0.04:0.03:DICT_4X4_50");
    ASSERT_TRUE(board.ok());
    const calib::Intrinsics k{533.0, 533.0, 640.0, 360.0, {}};
    const calib::Pose cfb = calib::make_pose({0.0, 0.0, 0.45}, {0.47, 0.1, 0.05}) *
                            calib::make_pose({-0.15, -0.1, 0}, {0, 0, 0});
    const calib::Pose wfb = moved * cfb;
    cv::Vec3d rvec;
    cv::Rodrigues(cv::Matx33d(wfb(0, 0), wfb(0, 1), wfb(0, 2), wfb(1, 0), wfb(1, 1), wfb(1, 2), wfb(2, 0), wfb(2, 1),
                              wfb(2, 2)),
                  rvec);
    const std::string view = (dir / "view0.png").string();
    ASSERT_TRUE(cv::imwrite(view, calib::render_view(*board, k, cfb, cv::Size(1280, 720))));
    const std::string cmd = fmt::format(
        "{} --exhibit calib_graph --camera cam0 --board {} --board-pose {:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g} "
        "--intrinsics 533,533,640,360 --out {} --socket {} {}",
        test::bin("holo-calibrate"), board->str(), wfb(0, 3), wfb(1, 3), wfb(2, 3), rvec[0], rvec[1], rvec[2],
        (dir / "calibration").string(), l.socket(), view);
    auto [rc, out] = test::run(cmd);
    ASSERT_EQ(rc, 0) << cmd << "\n" << out << "\n" << l.log();
    auto cal = calib::read_calibration((dir / "calibration/calib_graph.yaml").string(), "cam0");
    ASSERT_TRUE(cal.ok()) << cal.error().message;
    EXPECT_LT(1000 * calib::translation_error_m(cal->world_from_camera, moved), 5.0);
    EXPECT_LT(calib::rotation_error_deg(cal->world_from_camera, moved), 0.5);
    const auto new_pose = column_major(cal->world_from_camera);

    // After: the frames carry exactly the file's pose ...
    auto after = next_frame(*rgbd, 20s, [&](const msgs::RgbdFrame& f) { return pose_of(f.info) == new_pose; });
    ASSERT_TRUE(after) << "no frame with the calibrated pose\n" << out << "\n" << l.log();
    EXPECT_EQ(std::memcmp(after->info.camera_id, before->info.camera_id, sizeof before->info.camera_id), 0);
    EXPECT_EQ(after->info.fx, before->info.fx);
    // ... and the merger's cloud is the old one moved by new_from_old = new * inverse(old).
    auto new_cloud = next_cloud(*cloud, 20s, [&](const msgs::PointCloud& c) {
        return c.count > 0 && pose_of(c.cameras[0]) == new_pose;
    });
    ASSERT_TRUE(new_cloud) << l.log();
    ASSERT_EQ(new_cloud->points.size(), old_cloud->points.size());
    const calib::Pose new_from_old = cal->world_from_camera * calib::inverse(old_wfc);
    double worst = 0;
    for (size_t i = 0; i < old_cloud->points.size(); ++i) {
        const auto& a = old_cloud->points[i];
        const auto& b = new_cloud->points[i];
        const cv::Vec4d m = new_from_old * cv::Vec4d(a.x, a.y, a.z, 1.0);
        worst = std::max({worst, std::abs(m[0] - b.x), std::abs(m[1] - b.y), std::abs(m[2] - b.z)});
    }
    EXPECT_LT(worst, 1e-4) << "metres, worst point of " << old_cloud->points.size();
    EXPECT_GT(std::abs(new_cloud->header.bounds_min[1] - old_cloud->header.bounds_min[1]) +
                  std::abs(new_cloud->header.bounds_max[1] - old_cloud->header.bounds_max[1]),
              0.02)
        << "the bounds moved";

    // The restarted nodes have new pids; the others kept theirs and kept publishing.
    std::this_thread::sleep_for(300ms);
    auto nodes_after = l.nodes();
    ASSERT_EQ(nodes_after.size(), 4u);
    for (const char* n : {"camera_driver0", "point_cloud_merger"}) {
        EXPECT_EQ(nodes_after[n].state, "running") << n;
        EXPECT_NE(nodes_after[n].pid, nodes_before[n].pid) << n << " was restarted";
    }
    for (const char* n : {"camera_driver1", "front_end0"}) {
        EXPECT_EQ(nodes_after[n].state, "running") << n;
        EXPECT_EQ(nodes_after[n].pid, nodes_before[n].pid) << n << " kept running";
        EXPECT_GT(nodes_after[n].frames, nodes_before[n].frames) << n << " kept publishing";
    }
    l.terminate();
    EXPECT_EQ(l.wait_exit(15), 0) << l.log();
    fs::remove_all(dir);
}

}  // namespace
}  // namespace holo
