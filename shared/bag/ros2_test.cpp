#include "shared/bag/ros2.hpp"

#include <gtest/gtest.h>

#include "msgs/foreground.hpp"
#include "shared/bag/cdr.hpp"
#include "shared/bag/ros_mirror.hpp"

namespace holo::bag {
namespace {

TEST(Cdr, StringAndAlignmentMatchTheWireFormat) {
    mcap::Bytes out;
    cdr::Writer w(out);
    w.str("hi");     // 4 + 3 bytes
    w.u32(7);        // aligned to 4: one pad byte
    w.u8(1);
    w.f64(1.0);      // aligned to 8 (counted after the encapsulation header)
    const mcap::Bytes want = {0, 1, 0, 0, 3, 0, 0, 0, 'h', 'i', 0, 0, 7, 0, 0, 0, 1,
                              0, 0, 0, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
    EXPECT_EQ(out, want);
    cdr::Reader r(out);
    EXPECT_EQ(r.str(), "hi");
    EXPECT_EQ(r.u32(), 7u);
    EXPECT_EQ(r.u8(), 1u);
    EXPECT_EQ(r.f64(), 1.0);
    EXPECT_TRUE(r.ok());
    EXPECT_EQ(r.u32(), 0u);
    EXPECT_FALSE(r.ok());
}

TEST(Ros2, StampsSplitWithFloorDivision) {
    EXPECT_EQ(ros2::to_stamp(1'500'000'001).sec, 1);
    EXPECT_EQ(ros2::to_stamp(1'500'000'001).nanosec, 500'000'001u);
    EXPECT_EQ(ros2::to_stamp(-1).sec, -1);
    EXPECT_EQ(ros2::to_stamp(-1).nanosec, 999'999'999u);
    EXPECT_EQ(ros2::from_stamp(ros2::to_stamp(-123456789012)), -123456789012);
}

/// A 4x3 RgbdFrame whose pixels encode their coordinates.
mcap::Bytes make_rgbd(uint32_t w, uint32_t h, int64_t stamp_ns) {
    msgs::RgbdFrame f{};
    size_t size = msgs::rgbd_frame_size(w, h, &f);
    f.header.seq = 77;
    f.header.stamp_ns = stamp_ns;
    msgs::set_frame_id(f.header, "cam2");
    f.info.width = w;
    f.info.height = h;
    f.info.fx = 500;
    f.info.fy = 501;
    f.info.cx = 2;
    f.info.cy = 1.5;
    f.info.distortion[0] = 0.1;
    f.camera_index = 2;
    mcap::Bytes slot(size);
    std::memcpy(slot.data(), &f, sizeof f);
    for (uint32_t v = 0; v < h; ++v)
        for (uint32_t u = 0; u < w; ++u) {
            uint8_t* c = msgs::plane_row<uint8_t>(slot.data(), f.color, v) + 3 * u;
            c[0] = uint8_t(u), c[1] = uint8_t(v), c[2] = 200;
            msgs::plane_row<float>(slot.data(), f.depth, v)[u] = 1.0f + u + 10.0f * v;
        }
    return slot;
}

TEST(RosMirror, RgbdFrameBecomesColorDepthAndCameraInfo) {
    SlotType t = slot_type_of<msgs::RgbdFrame>();
    auto parts = mirror_parts(t);
    ASSERT_EQ(parts.size(), 3u);
    EXPECT_EQ(parts[0].suffix, "/color");
    EXPECT_EQ(parts[2].type->name, "sensor_msgs/msg/CameraInfo");
    mcap::Bytes slot = make_rgbd(4, 3, 12'000'000'345);
    std::vector<mcap::Bytes> out;
    ASSERT_TRUE(mirror(t, slot, out));
    ASSERT_EQ(out.size(), 3u);

    auto color = ros2::decode_image(out[0]);
    ASSERT_TRUE(color.ok());
    EXPECT_EQ(color->stamp.sec, 12);
    EXPECT_EQ(color->stamp.nanosec, 345u);
    EXPECT_EQ(color->frame_id, "cam2");
    EXPECT_EQ(color->width, 4u);
    EXPECT_EQ(color->height, 3u);
    EXPECT_EQ(color->encoding, "rgb8");
    EXPECT_EQ(color->step, 12u);
    ASSERT_EQ(color->data.size(), 36u);
    EXPECT_EQ(color->data[(2 * 4 + 3) * 3 + 0], 3);  // (u=3, v=2).r = u
    EXPECT_EQ(color->data[(2 * 4 + 3) * 3 + 1], 2);

    auto depth = ros2::decode_image(out[1]);
    ASSERT_TRUE(depth.ok());
    EXPECT_EQ(depth->encoding, "32FC1");
    float d;
    std::memcpy(&d, depth->data.data() + (1 * 4 + 2) * 4, 4);
    EXPECT_EQ(d, 1.0f + 2 + 10.0f);

    auto info = ros2::decode_camera_info(out[2]);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->width, 4u);
    EXPECT_EQ(info->distortion_model, "plumb_bob");
    ASSERT_EQ(info->d.size(), 5u);
    EXPECT_EQ(info->d[0], 0.1);
    EXPECT_EQ(info->k[0], 500);
    EXPECT_EQ(info->k[4], 501);
    EXPECT_EQ(info->k[5], 1.5);
    EXPECT_EQ(info->p[10], 1);
}

TEST(RosMirror, PlaneOutsideTheSlotIsMalformed) {
    mcap::Bytes slot = make_rgbd(4, 3, 0);
    slot.resize(slot.size() - 20);  // 16 bytes are padding; the depth plane no longer fits
    std::vector<mcap::Bytes> out;
    EXPECT_FALSE(mirror(slot_type_of<msgs::RgbdFrame>(), slot, out));
    EXPECT_FALSE(mirror(slot_type_of<msgs::RgbdFrame>(), mcap::ByteSpan(slot).first(10), out));
}

TEST(RosMirror, OtherVersionsAndUnknownTypesAreRawOnly) {
    SlotType t = slot_type_of<msgs::RgbdFrame>();
    t.version = 99;
    EXPECT_TRUE(mirror_parts(t).empty());
    EXPECT_TRUE(mirror_parts(SlotType{"holo/Blob", 1, 0}).empty());
}

TEST(RosMirror, PointCloudKeepsProvenanceFields) {
    msgs::PointCloud pc{};
    pc.count = 2;
    size_t size = msgs::point_cloud_size(2);
    pc.points_offset = (sizeof(msgs::PointCloud) + 63) & ~size_t{63};
    msgs::set_frame_id(pc.header, "world");
    mcap::Bytes slot(size);
    std::memcpy(slot.data(), &pc, sizeof pc);
    msgs::CloudPoint p[2] = {};
    p[1].x = 0.5f;
    p[1].r = 10, p[1].g = 20, p[1].b = 30;
    p[1].camera = 3;
    p[1].u = 640;
    p[1].v = 7;
    p[1].radius = 0.01f;
    std::memcpy(slot.data() + pc.points_offset, p, sizeof p);
    std::vector<mcap::Bytes> out;
    ASSERT_TRUE(mirror(slot_type_of<msgs::PointCloud>(), slot, out));
    auto c = ros2::decode_point_cloud2(out[0]);
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->width, 2u);
    EXPECT_EQ(c->point_step, ros2::kPointStep);
    std::vector<std::string> names;
    for (auto& f : c->fields) names.push_back(f.name);
    EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "rgb", "radius", "u", "v", "camera",
                                               "expanded"}));
    const uint8_t* q = c->data.data() + ros2::kPointStep;
    float x;
    std::memcpy(&x, q, 4);
    EXPECT_EQ(x, 0.5f);
    EXPECT_EQ(q[12], 30);  // b first: PCL's packed rgb
    EXPECT_EQ(q[14], 10);
    uint16_t u;
    std::memcpy(&u, q + 20, 2);
    EXPECT_EQ(u, 640);
    EXPECT_EQ(q[24], 3);
}

}  // namespace
}  // namespace holo::bag
