#include "nodes/dds_bridge/slot_codec.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/render.hpp"
#include "shared/bag/ros2.hpp"

namespace holo::dds_bridge {
namespace {

/// A w x h RgbdFrame whose pixels encode their coordinates; the padding is zero.
Bytes make_rgbd(uint32_t w, uint32_t h, int64_t stamp_ns, uint64_t seq = 77) {
    msgs::RgbdFrame f{};
    const size_t size = msgs::rgbd_frame_size(w, h, &f);
    f.header.seq = seq;
    f.header.stamp_ns = stamp_ns;
    msgs::set_frame_id(f.header, "cam2");
    f.info.width = w;
    f.info.height = h;
    f.info.fx = 500;
    f.info.world_from_camera[12] = 0.25;
    f.info.min_depth_m = 0.2f;
    f.camera_index = 2;
    f.flags = msgs::kFlagBackground;
    Bytes slot(size);
    std::memcpy(slot.data(), &f, sizeof f);
    for (uint32_t v = 0; v < h; ++v)
        for (uint32_t u = 0; u < w; ++u) {
            uint8_t* c = msgs::plane_row<uint8_t>(slot.data(), f.color, v) + 3 * u;
            c[0] = uint8_t(u), c[1] = uint8_t(v), c[2] = uint8_t(u ^ v);
            // Every depth code crosses as it is: a measurement, 0 (unknown) and -inf (too close).
            float d = 1.0f + u + 10.0f * v;
            if ((u + v) % 5 == 0) d = 0.0f;
            if ((u + v) % 7 == 0) d = msgs::kDepthTooClose;
            msgs::plane_row<float>(slot.data(), f.depth, v)[u] = d;
        }
    return slot;
}

/// Encodes, then decodes into a slot of `slot_bytes` filled with garbage first.
Result<Bytes> round_trip(const bag::SlotType& t, const Bytes& slot, size_t slot_bytes) {
    std::vector<Bytes> parts;
    if (auto r = encode(t, slot, parts); !r) return r.error();
    std::vector<const Bytes*> ptrs;
    for (const Bytes& p : parts) ptrs.push_back(p.empty() ? nullptr : &p);
    std::vector<std::byte> out(slot_bytes, std::byte{0xAB});
    auto n = decode(t, ptrs, out);
    if (!n) return n.error();
    Bytes got(*n);
    std::memcpy(got.data(), out.data(), *n);
    return got;
}

TEST(SlotCodec, RgbdFrameCrossesAsColorDepthCameraInfoAndMeta) {
    auto parts = parts_of(bag::slot_type_of<msgs::RgbdFrame>());
    ASSERT_EQ(parts.size(), 4u);
    EXPECT_EQ(parts[0].suffix, "/color");
    EXPECT_EQ(parts[0].ros_type, "sensor_msgs/msg/Image");
    EXPECT_EQ(parts[1].suffix, "/depth");
    EXPECT_EQ(parts[2].suffix, "/camera_info");
    EXPECT_FALSE(parts[2].needed);  // for ROS tools; the meta carries the calibration
    EXPECT_EQ(parts[3].suffix, kMetaSuffix);
    EXPECT_EQ(parts[3].ros_type, kMetaType);
}

TEST(SlotCodec, RgbdFrameRoundTripIsByteIdentical) {
    const auto t = bag::slot_type_of<msgs::RgbdFrame>();
    const Bytes slot = make_rgbd(33, 17, 12'000'000'345);
    std::vector<Bytes> parts;
    ASSERT_TRUE(encode(t, slot, parts, 0x1'0000'0007ull).ok());
    ASSERT_EQ(parts.size(), 4u);
    auto color = bag::ros2::decode_image(parts[0]);
    ASSERT_TRUE(color.ok());
    EXPECT_EQ(color->width, 33u);
    EXPECT_EQ(color->height, 17u);
    EXPECT_EQ(color->encoding, "rgb8");
    EXPECT_EQ(color->frame_id, "cam2");
    EXPECT_EQ(part_stamp(parts[0]), 12'000'000'345);
    EXPECT_EQ(part_stamp(parts[3]), 12'000'000'345);
    auto meta = decode_meta(parts[3]);
    ASSERT_TRUE(meta.ok());
    EXPECT_EQ(meta->type, t);
    EXPECT_EQ(meta->slot_bytes, slot.size());
    EXPECT_EQ(meta->parts_mask, 0b111u);
    EXPECT_EQ(meta->fixed.size(), sizeof(msgs::RgbdFrame));
    EXPECT_EQ(meta->sender_frame, 0x1'0000'0007ull);

    auto got = round_trip(t, slot, slot.size() + 4096);
    ASSERT_TRUE(got.ok()) << got.error().message;
    ASSERT_EQ(got->size(), slot.size());
    EXPECT_EQ(std::memcmp(got->data(), slot.data(), slot.size()), 0);
}

TEST(SlotCodec, AbsentPlanesStayAbsent) {
    const auto t = bag::slot_type_of<msgs::HdrViews>();
    msgs::HdrViews v{};
    const size_t size = msgs::hdr_views_size(8, 8, &v);
    v.views[2].offset = 0;  // view 2 not rendered this frame
    v.eye_world[1][2] = 1.5f;
    v.method = 1;
    msgs::set_frame_id(v.header, "world");
    Bytes slot(size);
    std::memcpy(slot.data(), &v, sizeof v);
    for (size_t i = sizeof v; i < size; ++i) slot[i] = uint8_t(i * 7);
    // The bytes of the absent view are not sent: the receiver has zeros there.
    Bytes want = slot;
    msgs::HdrViews full{};
    msgs::hdr_views_size(8, 8, &full);
    std::memset(want.data() + full.views[2].offset, 0, size_t{full.views[2].step} * full.views[2].height);
    // Nor is the padding between the fixed struct and the first plane.
    std::memset(want.data() + sizeof v, 0, full.views[0].offset - sizeof v);

    std::vector<Bytes> parts;
    ASSERT_TRUE(encode(t, slot, parts).ok());
    EXPECT_TRUE(parts[2].empty());
    auto meta = decode_meta(parts.back());
    ASSERT_TRUE(meta.ok());
    EXPECT_EQ(meta->parts_mask, 0xFFu & ~(1u << 2));

    auto got = round_trip(t, slot, size);
    ASSERT_TRUE(got.ok()) << got.error().message;
    ASSERT_EQ(got->size(), size);
    EXPECT_EQ(std::memcmp(got->data(), want.data(), size), 0);
}

TEST(SlotCodec, PointCloudRoundTripIsByteIdentical) {
    const auto t = bag::slot_type_of<msgs::PointCloud>();
    msgs::PointCloud pc{};
    pc.count = 5;
    pc.camera_mask = 0b1011;
    pc.source_seq[3] = 41;
    pc.points_offset = (sizeof(msgs::PointCloud) + 63) & ~size_t{63};
    msgs::set_frame_id(pc.header, "world");
    pc.header.stamp_ns = 5'000'000'000;
    const size_t size = msgs::point_cloud_size(5);
    Bytes slot(size);
    std::memcpy(slot.data(), &pc, sizeof pc);
    for (uint32_t i = 0; i < pc.count; ++i) {
        msgs::CloudPoint p{};
        p.x = 0.1f * i, p.y = -0.2f * i, p.z = 1.0f + i;
        p.radius = 0.004f;
        p.r = uint8_t(10 * i), p.g = 20, p.b = 30;
        p.camera = uint8_t(i % 4);
        p.u = uint16_t(600 + i), p.v = uint16_t(i);
        p.expanded = i == 4;
        std::memcpy(slot.data() + pc.points_offset + i * sizeof p, &p, sizeof p);
    }
    auto got = round_trip(t, slot, size);
    ASSERT_TRUE(got.ok()) << got.error().message;
    ASSERT_EQ(got->size(), size);
    EXPECT_EQ(std::memcmp(got->data(), slot.data(), size), 0);
}

TEST(SlotCodec, TypeWithoutAMirrorCrossesWholeInTheMeta) {
    const bag::SlotType t = bag::slot_type_of<msgs::EyePosition>();
    auto parts = parts_of(t);
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].suffix, kMetaSuffix);
    msgs::EyePosition e{};
    e.header.seq = 9;
    e.position_world[0] = 0.3f;
    e.view_index = 3;
    Bytes slot(sizeof e);
    std::memcpy(slot.data(), &e, sizeof e);
    auto got = round_trip(t, slot, 256);
    ASSERT_TRUE(got.ok()) << got.error().message;
    EXPECT_EQ(*got, slot);
}

TEST(SlotCodec, AnotherTypeOrATooSmallSlotIsAnError) {
    const auto t = bag::slot_type_of<msgs::RgbdFrame>();
    const Bytes slot = make_rgbd(16, 8, 1);
    std::vector<Bytes> parts;
    ASSERT_TRUE(encode(t, slot, parts).ok());
    std::vector<const Bytes*> ptrs;
    for (const Bytes& p : parts) ptrs.push_back(&p);
    std::vector<std::byte> out(slot.size());
    auto other = decode(bag::slot_type_of<msgs::PointCloud>(), ptrs, out);
    ASSERT_FALSE(other.ok());
    EXPECT_NE(other.error().message.find("holo/RgbdFrame"), std::string::npos) << other.error().message;
    std::vector<std::byte> small(slot.size() - 1);
    EXPECT_FALSE(decode(t, ptrs, small).ok());
    ptrs[1] = nullptr;  // the depth part lost
    EXPECT_FALSE(decode(t, ptrs, out).ok());
    EXPECT_FALSE(encode(t, Bytes(100), parts).ok());
}

TEST(SlotCodec, CreditRoundTrip) {
    const Bytes c = encode_credit(0x2'0000'0003ull);
    ASSERT_EQ(c.size(), 12u);  // encapsulation header and two uint32
    EXPECT_EQ(c[0], 0x00);
    EXPECT_EQ(c[1], 0x01);
    EXPECT_EQ(decode_credit(c), 0x2'0000'0003ull);
    EXPECT_FALSE(decode_credit(Bytes{0x00, 0x01, 0x00, 0x00, 1, 2}));
}

TEST(Assembler, CollectsPartsInAnyOrder) {
    const auto t = bag::slot_type_of<msgs::RgbdFrame>();
    Assembler a(parts_of(t));
    std::vector<Bytes> f1, f2;
    ASSERT_TRUE(encode(t, make_rgbd(4, 4, 100, 1), f1).ok());
    ASSERT_TRUE(encode(t, make_rgbd(4, 4, 200, 2), f2).ok());
    // camera_info (part 2) is not needed: the frame completes without it.
    EXPECT_FALSE(a.add(3, Bytes(f1[3])));
    EXPECT_FALSE(a.add(1, Bytes(f2[1])));
    EXPECT_FALSE(a.add(1, Bytes(f1[1])));
    EXPECT_EQ(a.holding(1), 2u);
    auto done1 = a.add(0, Bytes(f1[0]));
    ASSERT_TRUE(done1);
    EXPECT_EQ((*done1)[0], f1[0]);
    EXPECT_EQ((*done1)[1], f1[1]);
    EXPECT_EQ((*done1)[3], f1[3]);
    EXPECT_FALSE(a.add(0, Bytes(f2[0])));
    auto done2 = a.add(3, Bytes(f2[3]));
    ASSERT_TRUE(done2);
    EXPECT_EQ((*done2)[1], f2[1]);
    EXPECT_EQ(a.incomplete(), 0u);
    EXPECT_EQ(a.holding(1), 0u);
}

TEST(Assembler, AFrameMissingAPartIsDroppedWhenANewerOneCompletes) {
    const auto t = bag::slot_type_of<msgs::RgbdFrame>();
    Assembler a(parts_of(t));
    std::vector<Bytes> f1, f2;
    ASSERT_TRUE(encode(t, make_rgbd(4, 4, 100, 1), f1).ok());
    ASSERT_TRUE(encode(t, make_rgbd(4, 4, 200, 2), f2).ok());
    EXPECT_FALSE(a.add(0, Bytes(f1[0])));
    EXPECT_FALSE(a.add(3, Bytes(f1[3])));  // f1's depth never arrives (best effort)
    EXPECT_FALSE(a.add(0, Bytes(f2[0])));
    EXPECT_FALSE(a.add(1, Bytes(f2[1])));
    auto done = a.add(3, Bytes(f2[3]));
    ASSERT_TRUE(done);
    EXPECT_EQ((*done)[0], f2[0]);
    EXPECT_EQ(a.incomplete(), 1u);
    EXPECT_FALSE(a.add(1, Bytes{1, 2, 3}));
    EXPECT_EQ(a.malformed(), 1u);
}

TEST(Assembler, KeepsAtMostMaxPendingFrames) {
    const auto t = bag::slot_type_of<msgs::RgbdFrame>();
    Assembler a(parts_of(t), 3);
    for (int64_t s = 1; s <= 10; ++s) {
        std::vector<Bytes> f;
        ASSERT_TRUE(encode(t, make_rgbd(2, 2, s, s), f).ok());
        EXPECT_FALSE(a.add(0, std::move(f[0])));
    }
    EXPECT_EQ(a.holding(0), 3u);
    EXPECT_EQ(a.incomplete(), 7u);
}

}  // namespace
}  // namespace holo::dds_bridge
