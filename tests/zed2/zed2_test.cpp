// ZED2 kernels without hardware: calibration parsing, pairing, sysfs V4L2 mapping on a fake tree,
// rectification + depth on a synthetic pair with known disparity, and the backend streaming from
// a fake source through unplug, busy and corrupt frames.

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/zed2/calibration.hpp"
#include "shared/zed2/discovery.hpp"
#include "shared/zed2/fake_source.hpp"
#include "shared/zed2/stereo.hpp"
#include "shared/zed2/v4l2_source.hpp"
#include "shared/zed2/zed2_backend.hpp"

namespace holo::zed2 {
namespace {

namespace fs = std::filesystem;
const std::string kConf = HOLO_SOURCE_DIR "/tests/zed2/data/SN28345671.conf";

TEST(Calibration, ReadsHdSection) {
    auto c = load_calibration(kConf, Resolution::kHD);
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->width, 1280);
    EXPECT_EQ(c->height, 720);
    EXPECT_DOUBLE_EQ(c->left.fx, 533.015);
    EXPECT_DOUBLE_EQ(c->right.cy, 358.193);
    EXPECT_DOUBLE_EQ(c->left.distortion[0], -0.0555578);
    EXPECT_DOUBLE_EQ(c->right.distortion[4], -0.0101039);
    EXPECT_NEAR(c->baseline_m, 0.119907, 1e-12);
    EXPECT_NEAR(c->tz_m, 0.313541e-3, 1e-12);
    EXPECT_DOUBLE_EQ(c->rotation_rodrigues[1], 0.00420553);  // CV_HD is the y rotation
    auto v = load_calibration(kConf, Resolution::kVGA);
    ASSERT_TRUE(v.ok());
    EXPECT_DOUBLE_EQ(v->left.fx, 266.5075);
}

TEST(Calibration, ErrorsNameTheProblem) {
    auto missing_key = parse_calibration("[LEFT_CAM_HD]\nfx=1\nfy=1\ncx=1\n", Resolution::kHD, "x.conf");
    ASSERT_FALSE(missing_key.ok());
    EXPECT_NE(missing_key.error().message.find("'cy'"), std::string::npos) << missing_key.error().message;
    auto bad_number = parse_calibration("[left_cam_hd]\nFX=1,5\n", Resolution::kHD, "y.conf");
    ASSERT_FALSE(bad_number.ok());
    EXPECT_NE(bad_number.error().message.find("y.conf:2"), std::string::npos) << bad_number.error().message;
    auto no_section = parse_calibration("", Resolution::kFHD, "z.conf");
    ASSERT_FALSE(no_section.ok());
    EXPECT_NE(no_section.error().message.find("LEFT_CAM_FHD"), std::string::npos);
    auto syntax = parse_calibration("[STEREO\n", Resolution::kHD, "w.conf");
    ASSERT_FALSE(syntax.ok());
    EXPECT_NE(syntax.error().message.find("w.conf:1"), std::string::npos);
    EXPECT_FALSE(load_calibration("/nonexistent/SN1.conf", Resolution::kHD).ok());
    auto res = parse_resolution("720p");
    ASSERT_FALSE(res.ok());
    EXPECT_NE(res.error().message.find("hd"), std::string::npos);
}

TEST(Calibration, FindsFileBySerialOrListsWhereItLooked) {
    auto found = find_calibration_file("28345671", {"/nonexistent", HOLO_SOURCE_DIR "/tests/zed2/data"});
    ASSERT_TRUE(found.ok()) << found.error().message;
    EXPECT_EQ(fs::path(*found).filename(), "SN28345671.conf");
    auto missing = find_calibration_file("123", {"/nonexistent/a", "/nonexistent/b"});
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("/nonexistent/b/SN123.conf"), std::string::npos);
}

UsbDevice dev(uint16_t vid, uint16_t pid, int bus, std::string port, std::string serial) {
    return UsbDevice{vid, pid, bus, 2, std::move(port), std::move(serial)};
}

TEST(Pairing, BySerialAcrossBusesAndByHubWithoutSerial) {
    std::vector<UsbDevice> d = {
        dev(kStereolabsVendor, kZed2Sensors, 1, "1-4", "222"),
        dev(kStereolabsVendor, kZed2Video, 2, "2-3", "111"),
        dev(kStereolabsVendor, kZed2Sensors, 1, "1-3", "111"),
        dev(kStereolabsVendor, kZed2Video, 2, "2-4", "222"),
        dev(0x046d, 0xc52b, 1, "1-5", "111"),                        // same serial, other vendor
        dev(kStereolabsVendor, kZed2iVideo, 3, "3-1.2", ""),         // serial unreadable
        dev(kStereolabsVendor, kZed2iSensors, 3, "3-1.1", "333"),    // same internal hub
    };
    auto cams = pair_devices(d);
    ASSERT_EQ(cams.size(), 3u);
    EXPECT_EQ(cams[0].serial, "111");
    ASSERT_TRUE(cams[0].sensors);
    EXPECT_EQ(cams[0].sensors->port_path, "1-3");
    EXPECT_EQ(cams[1].serial, "222");
    EXPECT_EQ(cams[1].sensors->port_path, "1-4");
    EXPECT_EQ(cams[2].model, Model::kZed2i);
    EXPECT_EQ(cams[2].serial, "333");
    ASSERT_TRUE(cams[2].sensors);
    EXPECT_EQ(cams[2].sensors->port_path, "3-1.1");
}

// A sysfs tree written to a temporary directory, with the same links the kernel makes.
TEST(VideoNodes, MapsThroughDeviceLinkAndPrefersCaptureIndex) {
    fs::path root = fs::temp_directory_path() / fmt::format("holo_zed2_sysfs_{}", ::getpid());
    fs::remove_all(root);
    fs::path usb = root / "devices/pci0000:00/usb2/2-1";
    fs::path hub_child = root / "devices/pci0000:00/usb2/2-1/2-1.3";  // a device behind hub 2-1
    for (auto [node, iface, index] : {std::tuple{"video0", usb / "2-1:1.0", 1},
                                      std::tuple{"video3", usb / "2-1:1.0", 0},
                                      std::tuple{"video7", hub_child / "2-1.3:1.0", 0}}) {
        fs::create_directories(iface / "video4linux" / node);
        std::ofstream(iface / "video4linux" / node / "index") << index << "\n";
        fs::create_directories(root / "class/video4linux");
        fs::create_directory_symlink(iface / "video4linux" / node, root / "class/video4linux" / node);
        fs::create_directory_symlink(iface, iface / "video4linux" / node / "device");
    }
    std::vector<Zed2Camera> cams(3);
    cams[0].video.port_path = "2-1";
    cams[1].video.port_path = "2-1.3";
    cams[2].video.port_path = "2-2";
    map_video_nodes(cams, root.string());
    EXPECT_EQ(cams[0].video_node, "/dev/video3");
    EXPECT_EQ(cams[1].video_node, "/dev/video7");
    EXPECT_EQ(cams[2].video_node, "");
    fs::remove_all(root);
}

TEST(V4l2, OpenErrorsAreClear) {
    V4l2Source missing("/dev/video_holo_missing");
    auto r = missing.start({});
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("no such device"), std::string::npos) << r.error().message;
    V4l2Source not_v4l2("/dev/null");
    auto n = not_v4l2.start({});
    ASSERT_FALSE(n.ok());
    EXPECT_NE(n.error().message.find("QUERYCAP"), std::string::npos) << n.error().message;
    EXPECT_EQ(not_v4l2.grab(std::chrono::milliseconds(1)).status, GrabStatus::kError);
}

// A distortion-free rig whose rectification is the identity, and a textured fronto-parallel
// plane at a known depth rendered into both eyes.
StereoCalibration ideal_rig(int w, int h, double f, double baseline_m) {
    return ideal_calibration(Resolution::kVGA, w, h, f, baseline_m);
}

std::pair<cv::Mat, cv::Mat> plane_pair(int w, int h, double disparity_px, uint32_t seed = 7) {
    cv::Mat tex(h, w + 64, CV_8UC3);
    cv::RNG rng(seed);
    rng.fill(tex, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(tex, tex, cv::Size(3, 3), 0.8);
    // Left sees texture column u + d where the right sees u: x_r = x_l - d.
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 32, 0, 1, 0);
    cv::Mat right;
    cv::warpAffine(tex, right, m, cv::Size(w, h), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    m.at<double>(0, 2) = 32 - disparity_px;
    cv::Mat left;
    cv::warpAffine(tex, left, m, cv::Size(w, h), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    return {left, right};
}

// Depth (0.2-20 m) of a BGR pair: rectified, matched on grey, disparity to metres.
cv::Mat rectified_depth(const StereoRectifier& rect, DisparityEstimator& est, const cv::Mat& left,
                        const cv::Mat& right) {
    cv::Mat lr, rr, lg, rg, disp, depth;
    rect.rectify(left, right, lr, rr);
    cv::cvtColor(lr, lg, cv::COLOR_BGR2GRAY);
    cv::cvtColor(rr, rg, cv::COLOR_BGR2GRAY);
    est.compute(lg, rg, disp);
    disparity_to_depth(disp, rect.fx(), rect.baseline_m(), 0.2f, 20.f, depth);
    return depth;
}

TEST(Stereo, PlaneAtKnownDepth) {
    const int w = 672, h = 376;
    const double f = 266.5, b = 0.12, d = 20.0;  // depth f*b/d = 1.599 m
    auto rect = StereoRectifier::create(ideal_rig(w, h, f, b), 1.0);
    ASSERT_TRUE(rect.ok()) << rect.error().message;
    EXPECT_NEAR(rect->baseline_m(), b, 1e-9);
    EXPECT_NEAR(rect->fx(), f, 1e-6);
    for (Matcher m : {Matcher::kSgbm, Matcher::kBm}) {
        MatcherParams p;
        p.matcher = m;
        p.block_size = m == Matcher::kBm ? 9 : 5;
        auto est = DisparityEstimator::create(p);
        ASSERT_TRUE(est.ok());
        auto [l, r] = plane_pair(w, h, d);
        const cv::Mat depth = rectified_depth(*rect, *est, l, r);
        cv::Mat roi = depth(cv::Rect(100, 40, w - 140, h - 80));
        int valid = cv::countNonZero(roi);
        EXPECT_GT(valid, 0.9 * roi.total()) << (m == Matcher::kBm ? "bm" : "sgbm");
        cv::Scalar mean = cv::mean(roi, roi > 0);
        EXPECT_NEAR(mean[0], f * b / d, 0.02) << (m == Matcher::kBm ? "bm" : "sgbm");
    }
}

// Renders what a distorted, slightly rotated rig sees of a textured plane z = Z (left camera
// frame), with the same R, T convention the rectifier uses, so rectification + matching must
// recover the plane: pins the distortion handling and that both eyes' maps agree.
cv::Mat render_eye(const EyeIntrinsics& e, int w, int h, const cv::Matx33d& r_lr, const cv::Vec3d& t_lr,
                   double plane_z, const cv::Mat& texture, double tex_m_per_px) {
    std::vector<cv::Point2f> raw;
    raw.reserve(static_cast<size_t>(w) * h);
    for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) raw.emplace_back(float(u), float(v));
    std::vector<cv::Point2f> norm;
    cv::Matx33d k(e.fx, 0, e.cx, 0, e.fy, e.cy, 0, 0, 1);
    cv::undistortPoints(raw, norm, k, cv::Mat(e.distortion, true));
    // Camera centre and ray directions of this eye in the left frame: x_l = R^T (x_eye - T).
    const cv::Matx33d rt = r_lr.t();
    const cv::Vec3d c = -(rt * t_lr);
    cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F);
    for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
            const cv::Point2f n = norm[size_t(v) * w + u];
            const cv::Vec3d d = rt * cv::Vec3d(n.x, n.y, 1.0);
            const double s = (plane_z - c[2]) / d[2];
            mapx.at<float>(v, u) = float((c[0] + s * d[0]) / tex_m_per_px + texture.cols / 2.0);
            mapy.at<float>(v, u) = float((c[1] + s * d[1]) / tex_m_per_px + texture.rows / 2.0);
        }
    cv::Mat out;
    cv::remap(texture, out, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
}

TEST(Stereo, RectifiesADistortedRotatedRig) {
    auto calib = load_calibration(kConf, Resolution::kVGA);
    ASSERT_TRUE(calib.ok()) << calib.error().message;
    // Exaggerate the factory rotation tenfold (about 1 degree in all): unrectified, rows would be
    // several pixels apart and block matching would fail.
    for (double& a : calib->rotation_rodrigues) a *= 10;
    calib->left.distortion[0] *= 3;  // and make the lens clearly barrel-distorted
    cv::Matx33d r;
    cv::Rodrigues(cv::Vec3d(calib->rotation_rodrigues[0], calib->rotation_rodrigues[1], calib->rotation_rodrigues[2]), r);
    const cv::Vec3d t(-calib->baseline_m, -calib->ty_m, -calib->tz_m);
    cv::Mat tex(1200, 2000, CV_8UC3);
    cv::RNG rng(5);
    rng.fill(tex, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(tex, tex, cv::Size(5, 5), 1.2);
    const double z = 1.4;
    cv::Mat left = render_eye(calib->left, calib->width, calib->height, cv::Matx33d::eye(), cv::Vec3d(0, 0, 0), z, tex,
                              0.0012);
    cv::Mat right = render_eye(calib->right, calib->width, calib->height, r, t, z, tex, 0.0012);
    auto rect = StereoRectifier::create(*calib, 1.0);
    ASSERT_TRUE(rect.ok());
    MatcherParams p;
    p.num_disparities = 64;
    auto est = DisparityEstimator::create(p);
    ASSERT_TRUE(est.ok());
    const cv::Mat depth = rectified_depth(*rect, *est, left, right);
    cv::Mat roi = depth(cv::Rect(120, 60, calib->width - 200, calib->height - 120));
    const double valid = double(cv::countNonZero(roi)) / double(roi.total());
    const double mean = cv::mean(roi, roi > 0)[0];
    std::printf("rotated + distorted rig: %.1f%% valid, mean depth %.4f m (plane at %.2f m)\n", 100 * valid, mean, z);
    EXPECT_GT(valid, 0.9);
    EXPECT_NEAR(mean, z, 0.03 * z);
    // Without rectification the same pair matches poorly: the test can tell.
    cv::Mat lg0, rg0, disp0;
    cv::cvtColor(left, lg0, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, rg0, cv::COLOR_BGR2GRAY);
    est->compute(lg0, rg0, disp0);
    cv::Mat depth0;
    disparity_to_depth(disp0, rect->fx(), rect->baseline_m(), 0.2f, 20.f, depth0);
    cv::Mat roi0 = depth0(cv::Rect(120, 60, calib->width - 200, calib->height - 120));
    cv::Mat good0 = (roi0 > z * 0.97) & (roi0 < z * 1.03);
    std::printf("unrectified: %.1f%% within 3%% of the plane\n", 100.0 * cv::countNonZero(good0) / double(roi0.total()));
    cv::Mat good = (roi > z * 0.97) & (roi < z * 1.03);
    EXPECT_GT(cv::countNonZero(good), 1.5 * cv::countNonZero(good0));
}

TEST(Stereo, RejectsBadParameters) {
    MatcherParams p;
    p.num_disparities = 40;
    auto e = DisparityEstimator::create(p);
    ASSERT_FALSE(e.ok());
    EXPECT_NE(e.error().message.find("multiple of 16"), std::string::npos);
    p.num_disparities = 64;
    p.matcher = Matcher::kBm;
    p.block_size = 3;
    EXPECT_FALSE(DisparityEstimator::create(p).ok());
    EXPECT_FALSE(StereoRectifier::create(ideal_rig(64, 48, 50, 0.1), 1.5).ok());
    EXPECT_FALSE(parse_matcher("sad").ok());
}

TEST(Stereo, YuyvRoundTrip) {
    cv::Mat bgr(8, 16, CV_8UC3, cv::Scalar(40, 120, 200)), yuyv, back;
    bgr_to_yuyv(bgr, yuyv);
    yuyv_to_bgr(yuyv, back);
    EXPECT_LE(cv::norm(bgr, back, cv::NORM_INF), 3.0);
}

class Backend : public ::testing::Test {
protected:
    static constexpr int kW = 672, kH = 376;
    Zed2Backend make(FakeScript script, FakeStereoSource** last = nullptr) {
        Zed2BackendConfig cfg;
        cfg.resolution = Resolution::kVGA;
        cfg.depth_scale = 0.5;
        cfg.matcher.num_disparities = 32;
        cfg.camera_id = "cam2";
        cfg.camera_index = 2;
        cfg.backoff_initial = std::chrono::milliseconds(5);
        cfg.backoff_max = std::chrono::milliseconds(20);
        cfg.world_from_camera[12] = 1.5;  // translation x, column-major
        auto pair = plane_pair(kW, kH, 20.0);
        std::vector<std::pair<cv::Mat, cv::Mat>> pairs{pair};
        return Zed2Backend(cfg, ideal_rig(kW, kH, 266.5, 0.12),
                           [pairs, script, this]() mutable -> Result<std::unique_ptr<StereoFrameSource>> {
                               ++factory_calls_;
                               auto s = std::make_unique<FakeStereoSource>(pairs, script);
                               // After the first source, the replugged camera behaves.
                               script = FakeScript{};
                               return std::unique_ptr<StereoFrameSource>(std::move(s));
                           });
    }
    int factory_calls_ = 0;
};

TEST_F(Backend, StreamsRgbdFramesWithCameraInfo) {
    auto b = make({});
    ASSERT_TRUE(b.open().ok());
    const auto info = b.camera_info();
    EXPECT_EQ(info.width, 336u);
    EXPECT_EQ(info.height, 188u);
    EXPECT_NEAR(info.fx, 266.5 * 0.5, 1e-6);
    EXPECT_NEAR(info.cx, kW * 0.5 / 2.0, 1e-6);  // half-pixel convention: the image centre
    EXPECT_STREQ(info.camera_id, "cam2");
    std::vector<std::byte> slot(b.frame_bytes());
    for (uint64_t i = 0; i < 3; ++i) {
        auto out = b.grab(slot, std::chrono::milliseconds(10));
        ASSERT_EQ(out.status, FrameStatus::kFrame) << out.message;
        ASSERT_EQ(out.bytes, b.frame_bytes());
        msgs::RgbdFrame f;
        std::memcpy(&f, slot.data(), sizeof f);
        EXPECT_EQ(f.header.seq, i);
        EXPECT_STREQ(f.header.frame_id, "cam2");
        EXPECT_EQ(f.camera_index, 2u);
        EXPECT_EQ(f.color.encoding, msgs::Encoding::kRgb8);
        EXPECT_DOUBLE_EQ(f.info.world_from_camera[12], 1.5);
        ASSERT_TRUE(msgs::plane_fits(f.depth, slot.size()));
        cv::Mat depth(f.depth.height, f.depth.width, CV_32F,
                      msgs::plane_row<float>(slot.data(), f.depth, 0), f.depth.step);
        cv::Mat roi = depth(cv::Rect(60, 20, 250, 150));
        cv::Scalar mean = cv::mean(roi, roi > 0);
        EXPECT_GT(cv::countNonZero(roi), 0.9 * roi.total());
        EXPECT_NEAR(mean[0], 266.5 * 0.12 / 20.0, 0.05);
    }
}

TEST(BackendMatcher, NumDisparitiesFollowsScaleAndNearLimit) {
    auto rig = ideal_rig(672, 376, 266.5, 0.12);
    auto pairs = std::vector<std::pair<cv::Mat, cv::Mat>>{plane_pair(672, 376, 20.0)};
    auto factory = [pairs]() -> Result<std::unique_ptr<StereoFrameSource>> {
        return std::unique_ptr<StereoFrameSource>(std::make_unique<FakeStereoSource>(pairs));
    };
    for (auto [scale, near, want] : {std::tuple{0.5, 0.5, 32}, std::tuple{1.0, 0.5, 64}, std::tuple{1.0, 0.3, 112}}) {
        Zed2BackendConfig cfg;
        cfg.resolution = Resolution::kVGA;
        cfg.depth_scale = scale;
        cfg.near_m = near;
        Zed2Backend b(cfg, rig, factory);
        ASSERT_TRUE(b.open().ok());
        // f * B / near at the processing scale, rounded up to 16: 266.5 * s * 0.12 / near.
        EXPECT_EQ(b.matcher().num_disparities, want) << scale << " " << near;
    }
}

TEST_F(Backend, UnplugReconnectsWithBackoffAndFlagsRestart) {
    auto b = make(FakeScript{.disconnect_after = 2, .busy_starts = 0, .timeout_every = 0});
    ASSERT_TRUE(b.open().ok());
    std::vector<std::byte> slot(b.frame_bytes());
    int frames = 0, reconnecting = 0;
    bool saw_restart = false;
    for (int i = 0; i < 200 && frames < 5; ++i) {
        auto out = b.grab(slot, std::chrono::milliseconds(10));
        if (out.status == FrameStatus::kReconnecting) ++reconnecting;
        if (out.status != FrameStatus::kFrame) continue;
        msgs::RgbdFrame f;
        std::memcpy(&f, slot.data(), sizeof f);
        EXPECT_EQ(f.header.seq, static_cast<uint64_t>(frames));  // seq keeps counting
        if (frames == 2) saw_restart = (f.flags & msgs::kFlagRestart) != 0;
        else EXPECT_EQ(f.flags & msgs::kFlagRestart, 0u);
        ++frames;
    }
    EXPECT_EQ(frames, 5);
    EXPECT_TRUE(saw_restart);
    EXPECT_GE(reconnecting, 1);
    EXPECT_EQ(b.stats().disconnects, 1u);
    EXPECT_EQ(factory_calls_, 2);
}

TEST_F(Backend, BusyAtStartIsAClearErrorAndTimeoutsAreNotFrames) {
    auto busy = make(FakeScript{.disconnect_after = -1, .busy_starts = 1, .timeout_every = 0});
    auto r = busy.open();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("busy"), std::string::npos);
    auto slow = make(FakeScript{.disconnect_after = -1, .busy_starts = 0, .timeout_every = 2});
    ASSERT_TRUE(slow.open().ok());
    std::vector<std::byte> slot(slow.frame_bytes());
    EXPECT_EQ(slow.grab(slot, std::chrono::milliseconds(1)).status, FrameStatus::kFrame);
    EXPECT_EQ(slow.grab(slot, std::chrono::milliseconds(1)).status, FrameStatus::kNoFrame);
    EXPECT_EQ(slow.stats().timeouts, 1u);
}

TEST(BackendConfig, FrameRateMustBeAZedMode) {
    Zed2BackendConfig cfg;
    cfg.resolution = Resolution::kFHD;
    cfg.fps = 60;
    Zed2Backend b(cfg, ideal_rig(1920, 1080, 1000, 0.12), [] {
        return Result<std::unique_ptr<StereoFrameSource>>(make_error("not reached"));
    });
    auto r = b.open();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("allowed: 15, 30"), std::string::npos) << r.error().message;
}

TEST(BackendHardware, NoCameraOrMissingCalibrationIsAnError) {
    Zed2BackendConfig cfg;
    cfg.sysfs_root = "/nonexistent";
    cfg.serial = "99999999";
    Zed2Backend b(cfg);
    auto r = b.open();
    // On this machine there is no ZED: discovery either finds none or not this serial.
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(r.error().message.find("no ZED") != std::string::npos ||
                r.error().message.find("libusb") != std::string::npos)
        << r.error().message;
}

}  // namespace
}  // namespace holo::zed2
