// bag_sample: writes a small bag whose every value follows a formula (tests/bag/check_bag.py and
// this file state the same formulas), for the independent Python reader and the fuzz corpus.
//   bag_sample OUT.mcap [--compression none|lz4|zstd] [--frames N] [--width W] [--height H]

#include <cstdio>
#include <cstring>
#include <string>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/bag/bag.hpp"

using namespace holo;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bag_sample OUT.mcap [--compression C] [--frames N] [--width W] [--height H]\n");
        return 2;
    }
    std::string out = argv[1], comp = "zstd";
    uint32_t frames = 10, w = 8, h = 6;
    for (int i = 2; i + 1 < argc; i += 2) {
        std::string k = argv[i];
        if (k == "--compression") comp = argv[i + 1];
        else if (k == "--frames") frames = std::stoul(argv[i + 1]);
        else if (k == "--width") w = std::stoul(argv[i + 1]);
        else if (k == "--height") h = std::stoul(argv[i + 1]);
        else {
            std::fprintf(stderr, "bag_sample: unknown option %s\n", k.c_str());
            return 2;
        }
    }
    bag::BagWriter::Options opt;
    auto c = bag::mcap::parse_compression(comp);
    if (!c) {
        std::fprintf(stderr, "bag_sample: %s\n", c.error().message.c_str());
        return 2;
    }
    opt.mcap.compression = c.value();
    opt.mcap.chunk_size = 16 * 1024;
    auto bw = bag::BagWriter::create(out, opt);
    if (!bw) {
        std::fprintf(stderr, "bag_sample: %s\n", bw.error().message.c_str());
        return 1;
    }
    auto& b = *bw.value();
    const size_t rgbd_size = msgs::rgbd_frame_size(w, h);
    const size_t cloud_size = msgs::point_cloud_size(5);
    auto rgbd = b.add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), rgbd_size).value();
    auto cloud = b.add_topic("merger/cloud", bag::slot_type_of<msgs::PointCloud>(), cloud_size).value();
    auto blob = b.add_topic("demo/blob", bag::slot_type_of<msgs::Blob>(), 256).value();
    (void)b.attach("configs/calib.yaml", "application/yaml",
                   bag::mcap::Bytes{'f', 'x', ':', ' ', '5', '2', '5', '\n'});
    (void)b.add_metadata("holo.sample", {{"frames", std::to_string(frames)}});

    for (uint32_t i = 0; i < frames; ++i) {
        const int64_t stamp = int64_t{1'000'000'000} * (100 + i) + 1234 * int64_t{i};
        const uint64_t log_time = static_cast<uint64_t>(stamp) + 1000;

        msgs::RgbdFrame f{};
        msgs::rgbd_frame_size(w, h, &f);
        f.header.seq = i;
        f.header.stamp_ns = stamp;
        msgs::set_frame_id(f.header, "cam0");
        f.info.width = w;
        f.info.height = h;
        f.info.fx = 525 + i;
        f.info.fy = 526;
        f.info.cx = 3.5;
        f.info.cy = 2.5;
        bag::mcap::Bytes slot(rgbd_size);
        std::memcpy(slot.data(), &f, sizeof f);
        for (uint32_t v = 0; v < h; ++v)
            for (uint32_t u = 0; u < w; ++u) {
                uint8_t* px = msgs::plane_row<uint8_t>(slot.data(), f.color, v) + 3 * u;
                px[0] = uint8_t(u * 20 + i);
                px[1] = uint8_t(v * 30);
                px[2] = uint8_t((u + v + i) % 256);
                msgs::plane_row<float>(slot.data(), f.depth, v)[u] = 0.5f + 0.25f * u + v + 0.01f * i;
            }
        if (!b.write_slot(rgbd, log_time, slot)) return 1;

        msgs::PointCloud pc{};
        pc.header.seq = i;
        pc.header.stamp_ns = stamp;
        msgs::set_frame_id(pc.header, "world");
        pc.count = 5;
        pc.points_offset = (sizeof(msgs::PointCloud) + 63) & ~size_t{63};
        bag::mcap::Bytes cs(cloud_size);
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
        if (!b.write_slot(cloud, log_time + 1, cs)) return 1;

        msgs::Blob bl{};
        bl.header.seq = i;
        bl.header.stamp_ns = stamp;
        bl.size = 16;
        bl.payload_offset = sizeof(msgs::Blob);
        bag::mcap::Bytes bs(sizeof bl + 16, uint8_t(i));
        std::memcpy(bs.data(), &bl, sizeof bl);
        if (!b.write_slot(blob, log_time + 2, bs)) return 1;
    }
    if (auto r = b.close(); !r) {
        std::fprintf(stderr, "bag_sample: %s\n", r.error().message.c_str());
        return 1;
    }
    return 0;
}
