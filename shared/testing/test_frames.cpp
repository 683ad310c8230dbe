#include "shared/testing/test_frames.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"

namespace holo::testing {

Bytes rgbd_frame(uint32_t i, uint32_t w, uint32_t h, const FrameClock& clock, bool depth_holes) {
    msgs::RgbdFrame f{};
    const size_t size = msgs::rgbd_frame_size(w, h, &f);
    f.header.seq = i;
    f.header.stamp_ns = clock.stamp(i);
    msgs::set_frame_id(f.header, "cam0");
    f.info.width = w;
    f.info.height = h;
    f.info.fx = 525.5;
    f.info.fy = 524.0;
    f.info.cx = w / 2.0;
    f.info.cy = h / 2.0;
    f.info.distortion[0] = -0.01;
    f.info.world_from_camera[0] = f.info.world_from_camera[5] = f.info.world_from_camera[10] = 1.0;
    f.info.world_from_camera[15] = 1.0;
    f.info.world_from_camera[12] = 0.4;
    f.info.min_depth_m = 0.2f;
    f.info.max_depth_m = 20.0f;
    std::memcpy(f.info.camera_id, "cam0", 4);
    f.camera_index = 0;
    f.flags = i == 0 ? msgs::kFlagBackground : 0;
    Bytes b(size);
    std::memcpy(b.data(), &f, sizeof f);
    uint32_t x = 12345u + i * 7919u;
    for (uint32_t v = 0; v < h; ++v)
        for (uint32_t u = 0; u < w; ++u) {
            x = x * 1664525u + 1013904223u;
            uint8_t* c = msgs::plane_row<uint8_t>(b.data(), f.color, v) + 3 * u;
            c[0] = uint8_t(x >> 24), c[1] = uint8_t(x >> 16), c[2] = uint8_t(x >> 8);
            float d = 0.5f + float(x % 1000) * 0.003f;
            if (depth_holes && x % 11 == 0) d = 0.0f;
            if (depth_holes && x % 13 == 0) d = msgs::kDepthTooClose;
            msgs::plane_row<float>(b.data(), f.depth, v)[u] = d;
        }
    return b;
}

Bytes cloud_frame(uint32_t i, uint32_t count, const FrameClock& clock) {
    msgs::PointCloud pc{};
    pc.header.seq = i;
    pc.header.stamp_ns = clock.stamp(i);
    msgs::set_frame_id(pc.header, "world");
    pc.count = count;
    pc.camera_mask = 0b1111;
    for (int k = 0; k < 4; ++k) pc.source_seq[k] = i;
    pc.cameras[2].width = 640;
    pc.cameras[2].fx = 500;
    pc.points_offset = (sizeof(msgs::PointCloud) + 63) & ~size_t{63};
    Bytes b(msgs::point_cloud_size(pc.count));
    std::memcpy(b.data(), &pc, sizeof pc);
    for (uint32_t n = 0; n < pc.count; ++n) {
        msgs::CloudPoint p{};
        p.x = 0.001f * float(n), p.y = -0.002f * float(i), p.z = 1.0f + 0.01f * float(n % 17);
        p.radius = 0.003f;
        p.r = uint8_t(n), p.g = uint8_t(i), p.b = uint8_t(n * 3);
        p.camera = uint8_t(n % 4);
        p.u = uint16_t(n % 640), p.v = uint16_t(n / 640);
        p.expanded = n % 5 == 0;
        std::memcpy(b.data() + pc.points_offset + n * sizeof p, &p, sizeof p);
    }
    return b;
}

std::map<std::string, std::string> key_values(std::string_view text) {
    std::map<std::string, std::string> kv;
    while (!text.empty()) {
        const size_t end = std::min(text.find('\n'), text.size());
        const std::string_view line = text.substr(0, end);
        if (const size_t eq = line.find('='); eq != std::string_view::npos)
            kv[std::string(line.substr(0, eq))] = std::string(line.substr(eq + 1));
        text.remove_prefix(std::min(end + 1, text.size()));
    }
    return kv;
}

Bytes read_bytes(const std::filesystem::path& file) {
    std::ifstream f(file, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

}  // namespace holo::testing
