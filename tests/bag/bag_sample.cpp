// bag_sample: writes a small bag whose every value follows a formula (tests/bag/check_bag.py and
// this file state the same formulas), for the independent Python reader and the fuzz corpus.
//   bag_sample OUT.mcap [--compression none|lz4|zstd] [--frames N] [--width W] [--height H]
//              [--via-rings 1] [--profile x-holo|ros2]
// --via-rings publishes the frames on real rings (lockstep) and lets holo_bag_recorder (next to
// this executable) record them: the bag is then what the recorder made of what was published;
// --profile is the recorder's profile (ros2: tests/bag/check_ros2_bag.py).
// Depth: column w-1 is unknown (0) on even rows and too close (-inf) on odd rows. Pose: the
// camera at (0.8, 0, 0.25) looking along -x (0.9 from frame 5 on: a recalibration).

#include <limits.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/bag/bag.hpp"
#ifdef HOLO_BAG_SAMPLE_RINGS
#include "shared/ring/ring.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#endif

namespace {

using namespace holo;
using bag::mcap::Bytes;

int64_t stamp_ns(uint32_t i) { return int64_t{1'000'000'000} * (100 + i) + 1234 * int64_t{i}; }

Bytes make_rgbd(uint32_t i, uint32_t w, uint32_t h) {
    msgs::RgbdFrame f{};
    const size_t size = msgs::rgbd_frame_size(w, h, &f);
    f.header.seq = i;
    f.header.stamp_ns = stamp_ns(i);
    msgs::set_frame_id(f.header, "cam0");
    f.info.width = w;
    f.info.height = h;
    f.info.fx = 525 + i;
    f.info.fy = 526;
    f.info.cx = 3.5;
    f.info.cy = 2.5;
    // Column-major world_from_camera: x_cam -> +y, y_cam -> -z, z_cam -> -x (det +1).
    const double pose[16] = {0, 1, 0, 0, 0, 0, -1, 0, -1, 0, 0, 0, i < 5 ? 0.8 : 0.9, 0, 0.25, 1};
    std::memcpy(f.info.world_from_camera, pose, sizeof pose);
    Bytes slot(size);
    std::memcpy(slot.data(), &f, sizeof f);
    for (uint32_t v = 0; v < h; ++v)
        for (uint32_t u = 0; u < w; ++u) {
            uint8_t* px = msgs::plane_row<uint8_t>(slot.data(), f.color, v) + 3 * u;
            px[0] = uint8_t(u * 20 + i);
            px[1] = uint8_t(v * 30);
            px[2] = uint8_t((u + v + i) % 256);
            float d = 0.5f + 0.25f * u + v + 0.01f * i;
            if (u == w - 1) d = v % 2 == 0 ? 0.0f : msgs::kDepthTooClose;
            msgs::plane_row<float>(slot.data(), f.depth, v)[u] = d;
        }
    return slot;
}

Bytes make_cloud(uint32_t i) {
    msgs::PointCloud pc{};
    pc.header.seq = i;
    pc.header.stamp_ns = stamp_ns(i);
    msgs::set_frame_id(pc.header, "world");
    pc.count = 5;
    pc.points_offset = (sizeof(msgs::PointCloud) + 63) & ~size_t{63};
    Bytes cs(msgs::point_cloud_size(5));
    std::memcpy(cs.data(), &pc, sizeof pc);
    for (uint32_t k = 0; k < 5; ++k) {
        msgs::CloudPoint p{};
        p.x = 0.1f * k + i;
        p.y = -float(k);
        p.z = 2.0f;
        p.radius = 0.01f;
        p.r = uint8_t(10 * k), p.g = uint8_t(20 * k), p.b = uint8_t(30 * k);
        p.camera = uint8_t(k % 4);
        p.u = uint16_t(k);
        p.v = uint16_t(2 * k);
        std::memcpy(cs.data() + pc.points_offset + k * sizeof p, &p, sizeof p);
    }
    return cs;
}

Bytes make_blob(uint32_t i) {
    msgs::Blob bl{};
    bl.header.seq = i;
    bl.header.stamp_ns = stamp_ns(i);
    bl.size = 16;
    bl.payload_offset = sizeof(msgs::Blob);
    Bytes bs(sizeof bl + 16, uint8_t(i));
    std::memcpy(bs.data(), &bl, sizeof bl);
    return bs;
}

Bytes make_eye(uint32_t i) {
    msgs::EyePosition e{};
    e.header.seq = i;
    e.header.stamp_ns = stamp_ns(i);
    msgs::set_frame_id(e.header, "world");
    e.position_world[0] = 0.1f * i;
    e.position_world[1] = 0.2f;
    e.position_world[2] = 1.5f;
    e.confidence = 1;
    e.view_index = 0;
    Bytes b(sizeof e);
    std::memcpy(b.data(), &e, sizeof e);
    return b;
}

const Bytes kCalib = {'f', 'x', ':', ' ', '5', '2', '5', '\n'};

int write_direct(const std::string& out, bag::mcap::Compression comp, uint32_t frames, uint32_t w,
                 uint32_t h) {
    bag::BagWriter::Options opt;
    opt.mcap.compression = comp;
    opt.mcap.chunk_size = 16 * 1024;
    auto bw = bag::BagWriter::create(out, opt);
    if (!bw) {
        std::fprintf(stderr, "bag_sample: %s\n", bw.error().message.c_str());
        return 1;
    }
    auto& b = *bw.value();
    auto rgbd = b.add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), msgs::rgbd_frame_size(w, h)).value();
    auto cloud = b.add_topic("merger/cloud", bag::slot_type_of<msgs::PointCloud>(), msgs::point_cloud_size(5)).value();
    auto blob = b.add_topic("demo/blob", bag::slot_type_of<msgs::Blob>(), 256).value();
    auto eye = b.add_topic("eye0/position", bag::slot_type_of<msgs::EyePosition>(), 256).value();
    (void)b.attach("configs/calib.yaml", "application/yaml", kCalib);
    (void)b.add_metadata("holo.sample", {{"frames", std::to_string(frames)}});
    for (uint32_t i = 0; i < frames; ++i) {
        const uint64_t log_time = static_cast<uint64_t>(stamp_ns(i)) + 1000;
        if (!b.write_slot(rgbd, log_time, make_rgbd(i, w, h)) || !b.write_slot(cloud, log_time + 1, make_cloud(i)) ||
            !b.write_slot(blob, log_time + 2, make_blob(i)) || !b.write_slot(eye, log_time + 3, make_eye(i)))
            return 1;
    }
    if (auto r = b.close(); !r) {
        std::fprintf(stderr, "bag_sample: %s\n", r.error().message.c_str());
        return 1;
    }
    return 0;
}

#ifdef HOLO_BAG_SAMPLE_RINGS
int record_via_rings(const std::string& out, const std::string& comp, const std::string& profile,
                     uint32_t frames, uint32_t w, uint32_t h) {
    using namespace std::chrono_literals;
    testing::ShmPrefix prefix("bagsample");
    const ring::TopicSpec specs[] = {
        {"cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), msgs::rgbd_frame_size(w, h), 4},
        {"merger/cloud", ring::type_id<msgs::PointCloud>(), msgs::point_cloud_size(5), 4},
        {"demo/blob", ring::type_id<msgs::Blob>(), 256, 4},
        {"eye0/position", ring::type_id<msgs::EyePosition>(), 256, 4}};
    for (const auto& s : specs)
        if (auto r = prefix.create_ring(s); !r) {
            std::fprintf(stderr, "bag_sample: %s\n", r.error().message.c_str());
            return 1;
        }
    const std::string calib = out + ".calib.yaml";
    if (FILE* f = std::fopen(calib.c_str(), "wb")) {
        std::fwrite(kCalib.data(), 1, kCalib.size(), f);
        std::fclose(f);
    }
    // The recorder beside this executable (the build's bin/).
    char self[PATH_MAX];
    ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    std::string dir = std::string(self, n > 0 ? n : 0);
    dir = dir.substr(0, dir.rfind('/') + 1);
    auto rec = testing::NodeProcess::spawn({dir + "holo_bag_recorder", "--name", "sample_rec", "--prefix",
                                            prefix.str(), "output:=" + out,
                                            "topics:=[cam0/rgbd, merger/cloud, demo/blob, eye0/position]",
                                            "lockstep:=true", "profile:=" + profile,
                                            "compression:=" + comp, "chunk_size:=64KiB",
                                            "attach:=[\"" + calib + "\"]"});
    if (!rec) {
        std::fprintf(stderr, "bag_sample: %s\n", rec.error().message.c_str());
        return 1;
    }
    int rc = 1;
    const bool attached = testing::wait_until([&] {
        for (const auto& s : specs)
            if (testing::lockstep_readers(prefix.str(), s.topic) != 1) return false;
        return true;
    });
    if (attached) {
        std::vector<ring::Writer> ws;
        for (const auto& s : specs) ws.push_back(std::move(ring::Writer::open(prefix.str(), s.topic, s.type).value()));
        bool ok = true;
        for (uint32_t i = 0; i < frames && ok; ++i) {
            ok = ws[0].publish(make_rgbd(i, w, h).data(), msgs::rgbd_frame_size(w, h)) &&
                 ws[1].publish(make_cloud(i).data(), msgs::point_cloud_size(5)) &&
                 ws[2].publish(make_blob(i).data(), make_blob(i).size()) &&
                 ws[3].publish(make_eye(i).data(), make_eye(i).size());
        }
        for (auto& wr : ws) ok = ok && !wr.acquire(5s).empty();  // the recorder took the last frames
        rc = ok ? 0 : 1;
    }
    const testing::ExitStatus end = rec->stop(SIGTERM, 10s);
    if (!end.success()) {
        std::fprintf(stderr, "bag_sample: the recorder ended with %s\n", end.describe().c_str());
        rc = 1;
    }
    if (rc) std::fprintf(stderr, "bag_sample: recording through rings failed\n");
    return rc;
}
#else
int record_via_rings(const std::string&, const std::string&, const std::string&, uint32_t, uint32_t, uint32_t) {
    std::fprintf(stderr, "bag_sample: built without shared/ring; --via-rings is unavailable\n");
    return 2;
}
#endif

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bag_sample OUT.mcap [--compression C] [--frames N] [--width W] "
                             "[--height H] [--via-rings 1]\n");
        return 2;
    }
    std::string out = argv[1], comp = "zstd", profile = "x-holo";
    uint32_t frames = 10, w = 8, h = 6;
    bool via_rings = false;
    for (int i = 2; i + 1 < argc; i += 2) {
        std::string k = argv[i];
        if (k == "--compression") comp = argv[i + 1];
        else if (k == "--frames") frames = std::stoul(argv[i + 1]);
        else if (k == "--width") w = std::stoul(argv[i + 1]);
        else if (k == "--height") h = std::stoul(argv[i + 1]);
        else if (k == "--via-rings") via_rings = std::string(argv[i + 1]) == "1";
        else if (k == "--profile") profile = argv[i + 1];
        else {
            std::fprintf(stderr, "bag_sample: unknown option %s\n", k.c_str());
            return 2;
        }
    }
    auto c = bag::mcap::parse_compression(comp);
    if (!c) {
        std::fprintf(stderr, "bag_sample: %s\n", c.error().message.c_str());
        return 2;
    }
    if (via_rings) return record_via_rings(out, comp, profile, frames, w, h);
    if (profile != "x-holo") {
        std::fprintf(stderr, "bag_sample: --profile %s needs --via-rings 1 (direct bags are x-holo)\n", profile.c_str());
        return 2;
    }
    return write_direct(out, c.value(), frames, w, h);
}
