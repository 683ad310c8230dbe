// holo::cli::message_fields, the YAML `holo topic echo` prints: real messages built as the nodes
// build them (planes laid out by msgs::layout_planes), fields by name, arrays elided to their
// shape, a damaged plane or a short message said as such.

#include "shared/cli/common/message_fields.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/point_cloud.hpp"
#include "msgs/test_pattern.hpp"

namespace holo::cli {
namespace {

std::span<const std::byte> bytes(const std::vector<std::byte>& v) { return {v.data(), v.size()}; }

TEST(MessageFields, RgbdFrameShowsHeaderCalibrationAndPlanes) {
    msgs::RgbdFrame m{};
    const size_t size = msgs::rgbd_frame_size(64, 48, &m);
    m.header.seq = 7;
    m.header.stamp_ns = 123456789;
    msgs::set_frame_id(m.header, "cam2");
    m.info.width = 64;
    m.info.height = 48;
    m.info.fx = 50.5;
    std::memcpy(m.info.camera_id, "cam2", 5);
    m.camera_index = 2;
    m.flags = msgs::kFlagBackground;
    std::vector<std::byte> buf(size);
    std::memcpy(buf.data(), &m, sizeof(m));
    const std::string y = message_fields("holo/RgbdFrame", bytes(buf));
    EXPECT_NE(y.find("header:\n  seq: 7\n  stamp_ns: 123456789\n  frame_id: 'cam2'\n"),
              std::string::npos)
        << y;
    EXPECT_NE(y.find("info:\n  camera_id: 'cam2'\n  width: 64\n  height: 48\n  fx: 50.5\n"),
              std::string::npos)
        << y;
    EXPECT_NE(y.find("color:\n  width: 64\n  height: 48\n  step: 192\n  encoding: rgb8\n"),
              std::string::npos)
        << y;
    EXPECT_NE(y.find("  data: <64x48 rgb8, 9216 bytes>\n"), std::string::npos) << y;
    EXPECT_NE(y.find("  data: <64x48 32FC1, 12288 bytes>\n"), std::string::npos) << y;
    EXPECT_NE(y.find("camera_index: 2\nflags: 0x1 background\n"), std::string::npos) << y;
    // The same message cut short of its depth plane.
    buf.resize(m.depth.offset + 100);
    const std::string cut = message_fields("holo/RgbdFrame", bytes(buf));
    EXPECT_NE(cut.find("  data: <outside the message>\n"), std::string::npos) << cut;
    buf.resize(10);
    EXPECT_EQ(message_fields("holo/RgbdFrame", bytes(buf)),
              "<10 bytes: shorter than a holo/RgbdFrame (336 bytes)>\n");
}

TEST(MessageFields, BlobSaysWhetherItsChecksumHolds) {
    const char payload[] = "0123456789abcdef";
    msgs::Blob b{};
    msgs::set_frame_id(b.header, "pattern");
    b.size = 16;
    b.payload_offset = sizeof(b);
    b.checksum = msgs::fnv1a({payload, 16});
    std::vector<std::byte> buf(sizeof(b) + 16);
    std::memcpy(buf.data(), &b, sizeof(b));
    std::memcpy(buf.data() + sizeof(b), payload, 16);
    std::string y = message_fields("holo/Blob", bytes(buf));
    EXPECT_NE(y.find("size: 16\nchecksum: '"), std::string::npos) << y;
    EXPECT_NE(y.find("payload_offset: 72\npayload: <16 bytes, checksum ok>\n"), std::string::npos)
        << y;
    buf.back() = std::byte{'X'};
    y = message_fields("holo/Blob", bytes(buf));
    EXPECT_NE(y.find("payload: <16 bytes, checksum BAD>\n"), std::string::npos) << y;
}

TEST(MessageFields, PointCloudListsItsCamerasAndElidesThePoints) {
    msgs::PointCloud m{};
    const size_t size = msgs::point_cloud_size(3);
    m.count = 3;
    m.points_offset = size - 3 * sizeof(msgs::CloudPoint);
    m.camera_mask = 0x5;
    m.cameras[0].width = 640;
    m.cameras[2].width = 640;
    for (int k = 0; k < 4; ++k) m.source_seq[k] = k == 0 || k == 2 ? 40 + k : UINT64_MAX;
    std::vector<std::byte> buf(size);
    std::memcpy(buf.data(), &m, sizeof(m));
    const std::string y = message_fields("holo/PointCloud", bytes(buf));
    EXPECT_NE(y.find("cameras:\n  '0':\n    camera_id: ''\n    width: 640\n"), std::string::npos)
        << y;
    EXPECT_NE(y.find("  '1': <absent>\n"), std::string::npos) << y;
    EXPECT_NE(y.find("source_seq: [40, missing, 42, missing]\ncount: 3\ncamera_mask: 0x5\n"),
              std::string::npos)
        << y;
    EXPECT_NE(y.find("points: <3 points, 84 bytes>\n"), std::string::npos) << y;
}

}  // namespace
}  // namespace holo::cli
