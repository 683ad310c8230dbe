// camera_driver backends: the synthetic backend's frame sequence (background first, seq, flags,
// calibration), cache playback equal to live rendering, and bag replay byte for byte with loop
// restarts flagged.

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <unistd.h>

#include "nodes/camera_driver/bag_backend.hpp"
#include "nodes/camera_driver/synthetic_backend.hpp"
#include "nodes/camera_driver/tests/tiny_exhibit.hpp"
#include "shared/calib/board_pose.hpp"
#include "shared/bag/bag.hpp"
#include "shared/synth/image_io.hpp"
#include "shared/synth/raw_frame.hpp"
#include "shared/synth/synthetic_camera.hpp"
#include "shared/synth/rgbd_pack.hpp"
#ifdef HOLO_HAVE_ZED2
#include "nodes/camera_driver/zed2_adapter_testing.hpp"
#include "shared/zed2/fake_source.hpp"
#endif

namespace holo::camera_driver {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
    fs::path p = fs::temp_directory_path() / fmt::format("holo_camdrv_{}_{}", name, getpid());
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

SyntheticConfig small_config(const std::string& mode, const fs::path& cache) {
    SyntheticConfig c;
    c.exhibit = std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/living_room.yaml";
    c.camera_index = 1;
    c.mode = mode;
    c.cache_dir = cache.string();
    c.threads = 2;
    c.start_frame = 60;
    c.frames = 2;
    c.background_frames = 1;
    c.loop = false;
    return c;
}

std::vector<std::vector<std::byte>> grab_all(CameraBackend& b) {
    std::vector<std::vector<std::byte>> out;
    std::vector<std::byte> slot(b.frame_bytes());
    for (int i = 0; i < 20; ++i) {
        GrabOutcome o = b.grab(slot, std::chrono::milliseconds(2000));
        if (o.status == GrabStatus::kEnd) break;
        EXPECT_EQ(o.status, GrabStatus::kFrame) << o.message;
        if (o.status != GrabStatus::kFrame) break;
        out.emplace_back(slot.begin(), slot.begin() + static_cast<long>(o.bytes));
    }
    return out;
}

msgs::RgbdFrame header_of(const std::vector<std::byte>& b) {
    msgs::RgbdFrame f;
    std::memcpy(&f, b.data(), sizeof(f));
    return f;
}

TEST(SyntheticBackend, BackgroundFirstThenTheSequenceThenEnd) {
    fs::path dir = temp_dir("live");
    SyntheticBackend b(small_config("live", dir));
    ASSERT_TRUE(b.open().ok());
    auto frames = grab_all(b);
    ASSERT_EQ(frames.size(), 3u);
    auto ex = scene::load_exhibit(small_config("live", dir).exhibit);
    ASSERT_TRUE(ex.ok());
    msgs::CameraInfo expect = ex->camera_info(1);
    for (size_t i = 0; i < frames.size(); ++i) {
        msgs::RgbdFrame f = header_of(frames[i]);
        EXPECT_EQ(f.header.seq, i);
        EXPECT_EQ(f.camera_index, 1u);
        EXPECT_STREQ(f.header.frame_id, "cam1");
        EXPECT_EQ((f.flags & msgs::kFlagBackground) != 0, i == 0);
        EXPECT_EQ(std::memcmp(&f.info, &expect, sizeof(expect)), 0) << "calibration is the exhibit's";
        cv::Mat rgb, depth;
        ASSERT_TRUE(synth::unpack_rgbd_frame(frames[i].data(), frames[i].size(), rgb, depth).ok());
        EXPECT_EQ(rgb.cols, 640);
        double lo, hi;
        cv::minMaxLoc(depth, &lo, &hi);
        EXPECT_EQ(lo, 0.0) << "the sensor model leaves holes";
        EXPECT_LE(hi, expect.max_depth_m);
        EXPECT_GT(cv::countNonZero(depth), depth.total() / 2);
    }
    fs::remove_all(dir);
}

// A respawned driver (resume_after_seq: the newest header seq on its ring) goes on where the dead
// one stopped: the next seq, at the timeline position that seq stands for, as a real camera's
// stream continues in time; the restart flag still marks the first frame after a wrap.
TEST(SyntheticBackend, ARespawnResumesTheSequenceAfterTheNewestSeq) {
    fs::path dir = temp_dir("resume");
    SyntheticConfig c = small_config("live", dir);  // living_room: the vase turns from frame to frame
    c.frames = 3;
    c.loop = true;
    auto grab = [](SyntheticBackend& b, int n) {
        std::vector<std::vector<std::byte>> out;
        std::vector<std::byte> slot(b.frame_bytes());
        for (int i = 0; i < n; ++i) {
            GrabOutcome o = b.grab(slot, std::chrono::milliseconds(2000));
            EXPECT_EQ(o.status, GrabStatus::kFrame) << o.message;
            out.emplace_back(slot.begin(), slot.begin() + static_cast<long>(o.bytes));
        }
        return out;
    };
    auto same_image = [](const std::vector<std::byte>& a, const std::vector<std::byte>& b) {
        cv::Mat ca, da, cb, db;
        EXPECT_TRUE(synth::unpack_rgbd_frame(a.data(), a.size(), ca, da).ok());
        EXPECT_TRUE(synth::unpack_rgbd_frame(b.data(), b.size(), cb, db).ok());
        return cv::norm(ca, cb, cv::NORM_INF) == 0.0 && cv::norm(da, db, cv::NORM_INF) == 0.0;
    };
    SyntheticBackend first(c);
    ASSERT_TRUE(first.open().ok());
    const auto all = grab(first, 6);  // seq 0 background, 1..3 positions 0..2, 4 position 0 again, 5
    ASSERT_EQ(all.size(), 6u);
    EXPECT_NE(header_of(all[4]).flags & msgs::kFlagRestart, 0u);
    EXPECT_FALSE(same_image(all[1], all[2])) << "positions differ";

    c.resume_after_seq = 2;
    SyntheticBackend resumed(c);
    ASSERT_TRUE(resumed.open().ok());
    const auto after = grab(resumed, 3);
    for (size_t i = 0; i < after.size(); ++i) {
        const msgs::RgbdFrame f = header_of(after[i]);
        EXPECT_EQ(f.header.seq, 3 + i);
        EXPECT_EQ(f.flags & msgs::kFlagBackground, 0u) << "no background frames again";
        EXPECT_EQ(f.flags & msgs::kFlagRestart, header_of(all[3 + i]).flags & msgs::kFlagRestart) << "seq " << 3 + i;
        EXPECT_TRUE(same_image(after[i], all[3 + i])) << "seq " << 3 + i << " shows the same position";
    }

    c.resume_after_seq = 0;  // only the background frame was out
    SyntheticBackend early(c);
    ASSERT_TRUE(early.open().ok());
    const auto one = grab(early, 1);
    EXPECT_EQ(header_of(one[0]).header.seq, 1u);
    EXPECT_TRUE(same_image(one[0], all[1]));
    fs::remove_all(dir);
}

TEST(SyntheticBackend, CachePlaysWhatLiveRenders) {
    fs::path dir = temp_dir("cache");
    SyntheticBackend live(small_config("live", dir));
    ASSERT_TRUE(live.open().ok());
    auto a = grab_all(live);
    SyntheticBackend cached(small_config("cache", dir));
    auto r = cached.open();
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(fs::exists(dir / "cam1" / "color_00060.png"));
    auto b = grab_all(cached);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        cv::Mat ca, da, cb, db;
        ASSERT_TRUE(synth::unpack_rgbd_frame(a[i].data(), a[i].size(), ca, da).ok());
        ASSERT_TRUE(synth::unpack_rgbd_frame(b[i].data(), b[i].size(), cb, db).ok());
        EXPECT_EQ(cv::norm(ca, cb, cv::NORM_INF), 0.0) << "PNG is lossless";
        EXPECT_EQ(cv::norm(da, db, cv::NORM_INF), 0.0) << "float EXR is lossless";
        EXPECT_EQ(header_of(a[i]).flags, header_of(b[i]).flags);
    }
    fs::remove_all(dir);
}

// The raw copies the driver plays (shared/synth/raw_frame.hpp) hold exactly what the PNG and EXR
// decode to; a stale, missing or broken copy is never played.
TEST(SyntheticBackend, CachePlaysRawCopiesThatEqualThePngAndExr) {
    fs::path dir = temp_dir("raw");
    SyntheticBackend filled(small_config("cache", dir));
    ASSERT_TRUE(filled.open().ok());
    for (int64_t index : {synth::kBackgroundIndex, int64_t{60}, int64_t{61}}) {
        ASSERT_TRUE(fs::exists(synth::cache_raw_path(dir, 1, index))) << "the fill writes the raw copy of " << index;
        cv::Mat c_png, d_exr, c_raw, d_raw;
        ASSERT_TRUE(synth::read_cached_frame(dir, 1, index, c_png, d_exr).ok());
        auto raw = synth::read_raw_frame(dir, 1, index, c_raw, d_raw);
        ASSERT_TRUE(raw.ok()) << raw.error().message;
        ASSERT_TRUE(raw.value());
        ASSERT_EQ(c_raw.size(), c_png.size());
        ASSERT_EQ(d_raw.size(), d_exr.size());
        EXPECT_EQ(std::memcmp(c_raw.data, c_png.data, c_png.total() * 3), 0) << index;
        EXPECT_EQ(std::memcmp(d_raw.data, d_exr.data, d_exr.total() * 4), 0) << "bit for bit, NaN included";
    }
    auto a = grab_all(filled);
    ASSERT_EQ(a.size(), 3u);

    // Without raw copies the first play decodes and writes them; the frames are the same bytes
    // (the header's stamp aside).
    for (int64_t index : {synth::kBackgroundIndex, int64_t{60}, int64_t{61}})
        fs::remove(synth::cache_raw_path(dir, 1, index));
    auto planes_equal = [](const std::vector<std::byte>& x, const std::vector<std::byte>& y) {
        cv::Mat cx, dx, cy, dy;
        EXPECT_TRUE(synth::unpack_rgbd_frame(x.data(), x.size(), cx, dx).ok());
        EXPECT_TRUE(synth::unpack_rgbd_frame(y.data(), y.size(), cy, dy).ok());
        return std::memcmp(cx.data, cy.data, cx.total() * 3) == 0 && std::memcmp(dx.data, dy.data, dx.total() * 4) == 0;
    };
    SyntheticBackend decoding(small_config("cache", dir));
    ASSERT_TRUE(decoding.open().ok());
    auto b = grab_all(decoding);
    ASSERT_EQ(b.size(), a.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(planes_equal(a[i], b[i])) << i;
    EXPECT_TRUE(fs::exists(synth::cache_raw_path(dir, 1, 61))) << "made on first play";

    // A re-rendered PNG makes its copy stale: not played, made again from the new PNG.
    cv::Mat c, d, c2, d2;
    ASSERT_TRUE(synth::read_cached_frame(dir, 1, 60, c, d).ok());
    cv::Mat changed = c.clone();
    changed.at<cv::Vec3b>(5, 7) = cv::Vec3b(1, 2, 3);
    ASSERT_TRUE(synth::write_png(synth::cache_color_path(dir, 1, 60), changed).ok());
    auto stale = synth::read_raw_frame(dir, 1, 60, c2, d2);
    ASSERT_TRUE(stale.ok());
    EXPECT_FALSE(stale.value()) << "the PNG changed since the copy was made";
    synth::CachePlayStats stats;
    ASSERT_TRUE(synth::play_cached_frame(dir, 1, 60, c2, d2, stats).ok());
    EXPECT_EQ(stats.decodes, 1u);
    EXPECT_EQ(c2.at<cv::Vec3b>(5, 7), cv::Vec3b(1, 2, 3));
    ASSERT_TRUE(synth::play_cached_frame(dir, 1, 60, c2, d2, stats).ok());
    EXPECT_EQ(stats.raw_reads, 1u) << "the copy was made again";
    EXPECT_EQ(c2.at<cv::Vec3b>(5, 7), cv::Vec3b(1, 2, 3));

    // Into a view of a larger matrix (not continuous): read into a matrix of its own.
    cv::Mat big(400, 700, CV_8UC3, cv::Scalar(9, 9, 9)), bigd(400, 700, CV_32FC1, cv::Scalar(9.0f));
    cv::Mat roi = big(cv::Rect(0, 0, c2.cols, c2.rows)), roid = bigd(cv::Rect(0, 0, c2.cols, c2.rows));
    auto into_roi = synth::read_raw_frame(dir, 1, 60, roi, roid);
    ASSERT_TRUE(into_roi.ok() && into_roi.value());
    EXPECT_EQ(roi.at<cv::Vec3b>(5, 7), cv::Vec3b(1, 2, 3));
    EXPECT_EQ(big.at<cv::Vec3b>(1, 0), cv::Vec3b(9, 9, 9)) << "the larger matrix is not written";

    // A truncated copy is an error for read_raw_frame; playing falls back to the PNG and EXR.
    fs::resize_file(synth::cache_raw_path(dir, 1, 61), 1000);
    EXPECT_FALSE(synth::read_raw_frame(dir, 1, 61, c2, d2).ok());
    ASSERT_TRUE(synth::play_cached_frame(dir, 1, 61, c2, d2, stats).ok());
    EXPECT_EQ(stats.raw_failures, 1u);
    EXPECT_NE(stats.last_failure.find("rgbd_00061.raw"), std::string::npos) << stats.last_failure;
    cv::Mat c61, d61;
    ASSERT_TRUE(synth::read_cached_frame(dir, 1, 61, c61, d61).ok());
    EXPECT_EQ(std::memcmp(c2.data, c61.data, c61.total() * 3), 0);
    EXPECT_EQ(std::memcmp(d2.data, d61.data, d61.total() * 4), 0);
    fs::remove_all(dir);
}

/// Sets an environment variable for one scope and puts the old value back.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const std::string& value) : name_(name) {
        if (const char* old = std::getenv(name)) old_ = old;
        setenv(name, value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (old_)
            setenv(name_, old_->c_str(), 1);
        else
            unsetenv(name_);
    }

private:
    const char* name_;
    std::optional<std::string> old_;
};

/// The tiny exhibit (3 frames at 30 Hz) with `sensor` replacing its ideal-sensor line.
fs::path tiny_with_sensor(const fs::path& dir, const std::string& name, const std::string& sensor) {
    const fs::path p = test::write_tiny_exhibit(dir, name, false);
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const std::string ideal = "sensor: {enabled: false}";
    EXPECT_NE(text.find(ideal), std::string::npos);
    text.replace(text.find(ideal), ideal.size(), sensor);
    std::ofstream(p) << text;
    return p;
}

std::vector<cv::Mat> colours(const std::vector<std::vector<std::byte>>& frames) {
    std::vector<cv::Mat> out;
    for (const auto& f : frames) {
        cv::Mat rgb, depth;
        EXPECT_TRUE(synth::unpack_rgbd_frame(f.data(), f.size(), rgb, depth).ok());
        out.push_back(rgb);
    }
    return out;
}

TEST(SyntheticBackend, ExposureScheduleIsPartOfTheCacheKeyAndIsPlayedBack) {
    const fs::path dir = temp_dir("exposure");
    ScopedEnv env("HOLO_CACHE_DIR", (dir / "cache").string());
    // Frames at 0, 1/30, 2/30 s; from 0.05 s camera 1 doubles its gain (frame 2), camera 2 does not.
    const fs::path plain = tiny_with_sensor(dir / "a", "tiny", "sensor: {enabled: false}");
    const fs::path stepped = tiny_with_sensor(
        dir / "b", "tiny", "sensor: {enabled: false, exposure_steps: [{at_s: 0.05, gain: 2.0, cameras: [1]}]}");
    auto config = [](const fs::path& exhibit, uint32_t camera, const std::string& mode) {
        SyntheticConfig c;
        c.exhibit = exhibit.string();
        c.camera_index = camera;
        c.mode = mode;
        c.calibration = "none";
        c.loop = false;
        return c;
    };
    SyntheticBackend a(config(plain, 1, "cache")), b(config(stepped, 1, "cache"));
    ASSERT_TRUE(a.open().ok());
    ASSERT_TRUE(b.open().ok());
    EXPECT_NE(a.cache_dir(), b.cache_dir()) << "a schedule renders other frames: another cache";
    EXPECT_EQ(a.cache_dir().parent_path(), dir / "cache" / "frames");
    const auto fa = colours(grab_all(a)), fb = colours(grab_all(b));
    ASSERT_EQ(fa.size(), 4u);  // gamma_s + 3 frames
    ASSERT_EQ(fb.size(), 4u);
    for (size_t i : {0u, 1u, 2u}) EXPECT_EQ(cv::norm(fa[i], fb[i], cv::NORM_INF), 0.0) << "frame " << i;
    // Frame 2 (t 0.067 s): the checker's dark squares (0.2 -> 0.4 linear) are twice as bright.
    cv::Mat la = synth::from_srgb8(fa[3]), lb = synth::from_srgb8(fb[3]);
    double num = 0.0, den = 0.0;
    for (int v = 0; v < la.rows; ++v)
        for (int u = 0; u < la.cols; ++u)
            if (la.at<cv::Vec3f>(v, u)[1] < 0.45f) {
                num += lb.at<cv::Vec3f>(v, u)[1];
                den += la.at<cv::Vec3f>(v, u)[1];
            }
    ASSERT_GT(den, 0.0);
    EXPECT_NEAR(num / den, 2.0, 0.02) << "unsaturated pixels";
    // Live rendering agrees with the cache; camera 2 is not in the step.
    SyntheticBackend live(config(stepped, 1, "live"));
    ASSERT_TRUE(live.open().ok());
    const auto fl = colours(grab_all(live));
    ASSERT_EQ(fl.size(), 4u);
    EXPECT_EQ(cv::norm(fl[3], fb[3], cv::NORM_INF), 0.0);
    SyntheticBackend other(config(stepped, 2, "live")), other_plain(config(plain, 2, "live"));
    ASSERT_TRUE(other.open().ok());
    ASSERT_TRUE(other_plain.open().ok());
    const auto fo = colours(grab_all(other)), fop = colours(grab_all(other_plain));
    ASSERT_EQ(fo.size(), fop.size());
    for (size_t i = 0; i < fo.size(); ++i) EXPECT_EQ(cv::norm(fo[i], fop[i], cv::NORM_INF), 0.0) << "camera 2 frame " << i;
    EXPECT_NE(b.describe().find("exposure"), std::string::npos) << b.describe();
    fs::remove_all(dir);
}

TEST(SyntheticBackend, BadExhibitIsAnOpenError) {
    SyntheticConfig c = small_config("live", "/nonexistent");
    c.exhibit = "/nonexistent/exhibit.yaml";
    SyntheticBackend b(c);
    auto r = b.open();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("/nonexistent/exhibit.yaml"), std::string::npos);
}

// The exhibit's `calibration:` file sets CameraInfo.world_from_camera when it has the camera; the
// pixels stay those rendered from the exhibit's pose.
TEST(SyntheticBackend, PoseFromTheCalibrationFile) {
    fs::path dir = temp_dir("calib");
    const fs::path exhibit = test::write_tiny_exhibit(dir, "tiny");
    SyntheticConfig c;
    c.exhibit = exhibit.string();
    c.camera_index = 2;
    c.mode = "live";
    c.frames = 1;
    c.background_frames = 0;
    c.loop = false;
    auto ex = scene::load_exhibit(exhibit);
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    EXPECT_EQ(fs::weakly_canonical(ex->calibration), fs::weakly_canonical(dir / "calibration/tiny.yaml"));
    const msgs::CameraInfo truth = ex->camera_info(2);
    auto first_frame = [&](const SyntheticConfig& cfg, std::string* describe = nullptr) {
        SyntheticBackend b(cfg);
        auto r = b.open();
        EXPECT_TRUE(r.ok()) << r.error().message;
        if (describe) *describe = b.describe();
        auto frames = grab_all(b);
        EXPECT_EQ(frames.size(), 1u);
        return frames.empty() ? std::vector<std::byte>() : frames[0];
    };
    // Not calibrated yet (no file): the exhibit's pose.
    std::string d;
    const auto plain = first_frame(c, &d);
    ASSERT_FALSE(plain.empty());
    const msgs::CameraInfo plain_info = header_of(plain).info;
    EXPECT_EQ(std::memcmp(&plain_info, &truth, sizeof truth), 0);
    EXPECT_NE(d.find("has no cam2 yet"), std::string::npos) << d;

    // A calibration of cam2 (and of cam0, which must not be taken).
    fs::create_directories(dir / "calibration");
    const std::string file = (dir / "calibration/tiny.yaml").string();
    const calib::Pose moved = calib::make_pose({0.4, -0.05, 0.02}, {0.1, -1.4, 0.2});
    ASSERT_TRUE(calib::write_calibration(file, "tiny", {"cam0", calib::Pose::eye(), 0.2, 24, 1, "b"}).ok());
    ASSERT_TRUE(calib::write_calibration(file, "tiny", {"cam2", moved, 0.3, 24, 1, "b"}).ok());
    auto back = calib::read_calibration(file, "cam2");
    ASSERT_TRUE(back.ok());
    const auto calibrated = first_frame(c, &d);
    ASSERT_FALSE(calibrated.empty());
    msgs::CameraInfo got = header_of(calibrated).info;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row)
            EXPECT_EQ(got.world_from_camera[col * 4 + row], back->world_from_camera(row, col)) << row << "," << col;
    EXPECT_NE(d.find("pose from " + file), std::string::npos) << d;
    msgs::CameraInfo rest = got;
    std::copy(truth.world_from_camera, truth.world_from_camera + 16, rest.world_from_camera);
    EXPECT_EQ(std::memcmp(&rest, &truth, sizeof truth), 0) << "only the pose changes";
    cv::Mat ca, da, cb, db;
    ASSERT_TRUE(synth::unpack_rgbd_frame(plain.data(), plain.size(), ca, da).ok());
    ASSERT_TRUE(synth::unpack_rgbd_frame(calibrated.data(), calibrated.size(), cb, db).ok());
    EXPECT_EQ(cv::norm(ca, cb, cv::NORM_INF), 0.0) << "rendered from where the camera really is";
    EXPECT_EQ(cv::norm(da, db, cv::NORM_INF), 0.0);

    // calibration: none ignores the file; an explicit file wins over the exhibit's key.
    SyntheticConfig n = c;
    n.calibration = "none";
    const auto ignored = first_frame(n);
    ASSERT_FALSE(ignored.empty());
    const msgs::CameraInfo ignored_info = header_of(ignored).info;
    EXPECT_EQ(std::memcmp(&ignored_info, &truth, sizeof truth), 0);
    SyntheticConfig e = c;
    e.calibration = (dir / "other.yaml").string();
    ASSERT_TRUE(calib::write_calibration(e.calibration, "tiny", {"cam2", calib::Pose::eye(), 0.3, 24, 1, "b"}).ok());
    const auto explicit_file = first_frame(e);
    ASSERT_FALSE(explicit_file.empty());
    EXPECT_EQ(header_of(explicit_file).info.world_from_camera[12], 0.0);
    EXPECT_EQ(header_of(explicit_file).info.world_from_camera[0], 1.0);

    // A matrix that is not rigid is an open error naming the file.
    std::ofstream(file) << "exhibit: tiny\ncameras:\n  cam2:\n    world_from_camera: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
    SyntheticBackend bad(c);
    auto r = bad.open();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(file + ":4: cameras.cam2.world_from_camera is not a rigid transform"),
              std::string::npos)
        << r.error().message;
    fs::remove_all(dir);
}

#ifdef HOLO_HAVE_ZED2
// The zed2 path over a fake stereo source: the matcher parameters reach shared/zed2, and the pose
// comes from the exhibit's calibration file when it has the camera, else from world_from_camera.
TEST(Zed2Adapter, MatcherParamsAndPoseFromTheCalibrationFile) {
    fs::path dir = temp_dir("zed2");
    const fs::path exhibit = test::write_tiny_exhibit(dir, "tiny");
    fs::create_directories(dir / "calibration");
    const calib::Pose p = calib::make_pose({0.31, 0.0, -0.06}, {1.2, -1.2, 1.2});
    ASSERT_TRUE(calib::write_calibration((dir / "calibration/tiny.yaml").string(), "tiny",
                                         {"cam3", p, 0.2, 24, 1, "b"}).ok());
    zed2::StereoCalibration rig;
    rig.resolution = zed2::Resolution::kVGA;
    rig.width = 672;
    rig.height = 376;
    rig.left = rig.right = zed2::EyeIntrinsics{266.5, 266.5, 335.5, 187.5, {}};
    rig.baseline_m = 0.12;
    cv::Mat tex(376, 672, CV_8UC3);
    cv::randu(tex, 0, 255);
    auto factory = [tex]() -> Result<std::unique_ptr<zed2::StereoFrameSource>> {
        return std::unique_ptr<zed2::StereoFrameSource>(
            std::make_unique<zed2::FakeStereoSource>(std::vector<std::pair<cv::Mat, cv::Mat>>{{tex, tex}}));
    };
    Zed2Config c;
    c.resolution = "vga";
    c.depth_scale = 0.5;
    c.matcher = "bm";
    c.num_disparities = 32;
    c.block_size = 7;
    c.camera_index = 3;
    c.exhibit = exhibit.string();
    c.world_from_camera = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1};
    auto first = [&](const Zed2Config& cfg, std::string& describe) {
        auto b = make_zed2_backend(cfg, rig, factory);
        auto r = b->open();
        EXPECT_TRUE(r.ok()) << r.error().message;
        if (!r) return msgs::RgbdFrame{};
        describe = b->describe();
        std::vector<std::byte> slot(b->frame_bytes());
        GrabOutcome o;
        for (int i = 0; i < 20 && (o = b->grab(slot, std::chrono::milliseconds(200))).status != GrabStatus::kFrame; ++i) {}
        EXPECT_EQ(o.status, GrabStatus::kFrame) << o.message;
        return header_of(slot);
    };
    std::string d;
    msgs::RgbdFrame f = first(c, d);
    EXPECT_NE(d.find("bm 32 disparities block 7"), std::string::npos) << d;
    EXPECT_EQ(f.info.width, 336u);
    auto back = calib::read_calibration((dir / "calibration/tiny.yaml").string(), "cam3");
    ASSERT_TRUE(back.ok());
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row)
            EXPECT_EQ(f.info.world_from_camera[col * 4 + row], back->world_from_camera(row, col));
    Zed2Config none = c;
    none.calibration = "none";
    none.matcher = "sgbm";
    none.num_disparities = 0;  // derived from near_m: 133.25 px * 0.12 m / 0.5 m = 32 -> 32
    none.block_size = 5;
    f = first(none, d);
    EXPECT_NE(d.find("sgbm 32 disparities block 5"), std::string::npos) << d;
    EXPECT_EQ(f.info.world_from_camera[12], 5.0);
    EXPECT_EQ(f.info.world_from_camera[14], 7.0);
    Zed2Config bad = c;
    bad.matcher = "census";
    auto b = make_zed2_backend(bad, rig, factory);
    auto r = b->open();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("census"), std::string::npos) << r.error().message;
    fs::remove_all(dir);
}
#endif

TEST(BagBackend, ReplaysSlotsByteForByteAndFlagsRestarts) {
    fs::path dir = temp_dir("bag");
    // Three small frames recorded on cam2/rgbd, plus another topic that must be skipped.
    const std::string path = (dir / "t.mcap").string();
    std::vector<std::vector<std::byte>> recorded;
    {
        auto w = bag::BagWriter::create(path, {});
        ASSERT_TRUE(w.ok()) << w.error().message;
        msgs::CameraInfo info = scene::make_camera_info("cam2", 16, 8, 90, 60, glm::mat4(1.0f), 0.2f, 20.0f);
        size_t bytes = msgs::rgbd_frame_size(16, 8);
        auto t = (*w)->add_topic("cam2/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), bytes);
        auto other = (*w)->add_topic("cam3/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), bytes);
        ASSERT_TRUE(t.ok() && other.ok());
        for (int i = 0; i < 3; ++i) {
            std::vector<std::byte> slot(bytes);
            cv::Mat rgb(8, 16, CV_8UC3, cv::Scalar(i, 2 * i, 3 * i)), depth(8, 16, CV_32FC1, cv::Scalar(1.0 + i));
            size_t n = synth::pack_rgbd_frame(slot, info, rgb, depth, 10 + i, 1000 + i, 2, 0);
            slot.resize(n);
            recorded.push_back(slot);
            auto span = bag::mcap::ByteSpan(reinterpret_cast<const uint8_t*>(slot.data()), slot.size());
            ASSERT_TRUE((*w)->write_slot(*t, 1'000'000 * (i + 1), span).ok());
            ASSERT_TRUE((*w)->write_slot(*other, 1'000'000 * (i + 1) + 1, span).ok());
        }
        ASSERT_TRUE((*w)->close().ok());
    }
    BagConfig c;
    c.path = path;
    c.topic = "cam2/rgbd";
    c.loop = false;
    c.realtime = true;  // 1 ms apart: cheap to honour
    {
        BagBackend b(c);
        auto r = b.open();
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_EQ(b.camera_info().width, 16u);
        auto frames = grab_all(b);
        ASSERT_EQ(frames.size(), 3u);
        for (int i = 0; i < 3; ++i) EXPECT_EQ(frames[i], recorded[i]) << "frame " << i;
    }
    c.loop = true;
    c.realtime = false;
    BagBackend b(c);
    ASSERT_TRUE(b.open().ok());
    std::vector<std::byte> slot(b.frame_bytes());
    for (int i = 0; i < 7; ++i) {
        GrabOutcome o = b.grab(slot, std::chrono::milliseconds(2000));
        ASSERT_EQ(o.status, GrabStatus::kFrame);
        msgs::RgbdFrame f;
        std::memcpy(&f, slot.data(), sizeof(f));
        EXPECT_EQ(f.header.seq, 10u + i % 3);
        EXPECT_EQ((f.flags & msgs::kFlagRestart) != 0, i == 3 || i == 6) << i;
    }
    c.topic = "nope/rgbd";
    BagBackend missing(c);
    auto r = missing.open();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("no RgbdFrame slots on topic nope/rgbd"), std::string::npos) << r.error().message;
    fs::remove_all(dir);
}

TEST(BagBackend, LongGapsDoNotBlockPastTheTimeout) {
    fs::path dir = temp_dir("gap");
    const std::string path = (dir / "gap.mcap").string();
    {
        auto w = bag::BagWriter::create(path, {});
        ASSERT_TRUE(w.ok());
        msgs::CameraInfo info = scene::make_camera_info("cam0", 8, 4, 90, 60, glm::mat4(1.0f), 0.2f, 20.0f);
        size_t bytes = msgs::rgbd_frame_size(8, 4);
        auto t = (*w)->add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), bytes);
        ASSERT_TRUE(t.ok());
        for (int i = 0; i < 2; ++i) {
            std::vector<std::byte> slot(bytes);
            cv::Mat rgb(4, 8, CV_8UC3, cv::Scalar::all(i)), depth(4, 8, CV_32FC1, cv::Scalar(1.0));
            slot.resize(synth::pack_rgbd_frame(slot, info, rgb, depth, i, i, 0, 0));
            // 400 ms between the two frames.
            ASSERT_TRUE((*w)->write_slot(*t, 400'000'000ull * i,
                                         {reinterpret_cast<const uint8_t*>(slot.data()), slot.size()}).ok());
        }
        ASSERT_TRUE((*w)->close().ok());
    }
    BagConfig c;
    c.path = path;
    c.topic = "cam0/rgbd";
    c.loop = false;
    BagBackend b(c);
    ASSERT_TRUE(b.open().ok());
    std::vector<std::byte> slot(b.frame_bytes());
    ASSERT_EQ(b.grab(slot, std::chrono::milliseconds(1000)).status, GrabStatus::kFrame);
    int waits = 0;
    auto t0 = std::chrono::steady_clock::now();
    GrabOutcome o;
    while ((o = b.grab(slot, std::chrono::milliseconds(50))).status == GrabStatus::kNoFrame) {
        ++waits;
        ASSERT_LT(waits, 100);
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(o.status, GrabStatus::kFrame);
    msgs::RgbdFrame f;
    std::memcpy(&f, slot.data(), sizeof(f));
    EXPECT_EQ(f.header.seq, 1u);
    EXPECT_GE(waits, 4) << "each grab returned within its 50 ms timeout";
    EXPECT_GE(s, 0.3) << "the recorded gap was kept";
    EXPECT_EQ(b.grab(slot, std::chrono::milliseconds(1000)).status, GrabStatus::kEnd);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace holo::camera_driver
