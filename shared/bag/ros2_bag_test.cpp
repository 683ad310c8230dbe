// The ros2 profile's pieces: TF from a pose matrix, NaN for unknown depth, wall-clock stamps, and
// Ros2BagWriter's channels (only cdr/ros2msg, /tf_static written once per pose).

#include "shared/bag/ros2_bag.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "msgs/camera.hpp"
#include "msgs/render.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/bag/test_util.hpp"

namespace holo::bag {
namespace {

/// Column-major 4x4 from a rotation about a unit axis by `angle` and a translation.
void axis_angle(const double axis[3], double angle, const double t[3], double m[16]) {
    const double c = std::cos(angle), s = std::sin(angle), C = 1 - c;
    const double x = axis[0], y = axis[1], z = axis[2];
    const double r[3][3] = {{c + x * x * C, x * y * C - z * s, x * z * C + y * s},
                            {y * x * C + z * s, c + y * y * C, y * z * C - x * s},
                            {z * x * C - y * s, z * y * C + x * s, c + z * z * C}};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row)
            m[col * 4 + row] = col < 3 ? (row < 3 ? r[row][col] : 0) : (row < 3 ? t[row] : 1);
}

/// q * v * q^-1.
std::array<double, 3> rotate(const double q[4], const double v[3]) {
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double c[3] = {y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]};
    const double cc[3] = {y * c[2] - z * c[1], z * c[0] - x * c[2], x * c[1] - y * c[0]};
    return {v[0] + 2 * (w * c[0] + cc[0]), v[1] + 2 * (w * c[1] + cc[1]), v[2] + 2 * (w * c[2] + cc[2])};
}

TEST(Ros2Tf, TransformRotatesLikeTheMatrix) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    // Random rotations plus the half turns, where the trace is -1 and each of Shepperd's
    // branches is needed.
    std::vector<std::pair<std::array<double, 3>, double>> cases = {
        {{1, 0, 0}, M_PI}, {{0, 1, 0}, M_PI}, {{0, 0, 1}, M_PI}, {{1, 1, 0}, M_PI}, {{0, 0, 1}, 0}};
    for (int i = 0; i < 200; ++i) cases.push_back({{u(rng), u(rng), u(rng)}, 3.2 * u(rng)});
    for (auto [axis, angle] : cases) {
        const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
        for (double& a : axis) a /= n;
        const double t[3] = {u(rng), u(rng), u(rng)};
        double m[16];
        axis_angle(axis.data(), angle, t, m);
        ros2::TransformStamped tr;
        ASSERT_TRUE(ros2::transform_from_matrix(m, tr)) << angle;
        EXPECT_NEAR(std::hypot(std::hypot(tr.rotation[0], tr.rotation[1]), std::hypot(tr.rotation[2], tr.rotation[3])), 1, 1e-12);
        EXPECT_GE(tr.rotation[3], 0);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(tr.translation[k], t[k]);
        for (int col = 0; col < 3; ++col) {
            const double e[3] = {col == 0 ? 1. : 0., col == 1 ? 1. : 0., col == 2 ? 1. : 0.};
            auto v = rotate(tr.rotation, e);
            for (int row = 0; row < 3; ++row) EXPECT_NEAR(v[row], m[col * 4 + row], 1e-9) << angle;
        }
    }
}

TEST(Ros2Tf, NonRigidMatricesHaveNoTransform) {
    ros2::TransformStamped tr;
    const double zero[16] = {};
    EXPECT_FALSE(ros2::transform_from_matrix(zero, tr));  // a frame that carries no pose
    double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    EXPECT_TRUE(ros2::transform_from_matrix(m, tr));
    m[10] = -1;  // a reflection
    EXPECT_FALSE(ros2::transform_from_matrix(m, tr));
    m[10] = 2;  // scaled
    EXPECT_FALSE(ros2::transform_from_matrix(m, tr));
    m[10] = 1;
    m[12] = NAN;
    EXPECT_FALSE(ros2::transform_from_matrix(m, tr));
}

TEST(Ros2Tf, TFMessageRoundTrips) {
    std::vector<ros2::TransformStamped> in(2);
    in[0].stamp = {1766000000, 5};
    in[0].frame_id = "world";
    in[0].child_frame_id = "cam0";
    in[0].translation[0] = 0.8;
    in[1].frame_id = "world";
    in[1].child_frame_id = "eye3";
    in[1].rotation[2] = 1, in[1].rotation[3] = 0;
    mcap::Bytes b;
    ros2::encode_tf_message(in, b);
    auto out = ros2::decode_tf_message(b);
    ASSERT_TRUE(out.ok()) << out.error().message;
    ASSERT_EQ(out->size(), 2u);
    EXPECT_EQ(out->at(0).stamp.sec, 1766000000);
    EXPECT_EQ(out->at(0).stamp.nanosec, 5u);
    EXPECT_EQ(out->at(0).child_frame_id, "cam0");
    EXPECT_EQ(out->at(0).translation[0], 0.8);
    EXPECT_EQ(out->at(1).child_frame_id, "eye3");
    EXPECT_EQ(out->at(1).rotation[2], 1);
    b.resize(b.size() - 1);
    EXPECT_FALSE(ros2::decode_tf_message(b).ok());
}

TEST(Ros2Image, UnknownDepthBecomesNaNAndTooCloseStays) {
    // 3x2 depth with a padded step: the padding is not pixels and must not change.
    msgs::Header h{};
    msgs::Plane p{3, 2, 16, msgs::Encoding::kDepth32F, 64};
    mcap::Bytes slot(64 + 32, 0);
    const float px[2][4] = {{0.0f, 1.5f, -INFINITY, 0.0f}, {-0.0f, 0.25f, 0.0f, 7.0f}};
    std::memcpy(slot.data() + 64, px, sizeof px);
    mcap::Bytes img;
    ASSERT_TRUE(ros2::encode_image(h, p, slot, img));
    EXPECT_EQ(ros2::unknown_depth_to_nan(img), 3u);
    auto d = ros2::decode_image(img);
    ASSERT_TRUE(d.ok());
    float got[2][4];
    std::memcpy(got, d->data.data(), sizeof got);
    EXPECT_TRUE(std::isnan(got[0][0]));
    EXPECT_EQ(got[0][1], 1.5f);
    EXPECT_EQ(got[0][2], -INFINITY);
    EXPECT_EQ(got[0][3], 0.0f);  // padding
    EXPECT_TRUE(std::isnan(got[1][0]));
    EXPECT_EQ(got[1][1], 0.25f);
    EXPECT_TRUE(std::isnan(got[1][2]));
    EXPECT_EQ(got[1][3], 7.0f);  // padding
    // Other encodings are not depth.
    msgs::Plane mono{4, 1, 4, msgs::Encoding::kMono8, 64};
    ASSERT_TRUE(ros2::encode_image(h, mono, slot, img));
    const mcap::Bytes before = img;
    EXPECT_EQ(ros2::unknown_depth_to_nan(img), 0u);
    EXPECT_EQ(img, before);
}

TEST(Ros2Image, ShiftStampCarriesIntoSeconds) {
    msgs::Header h{};
    h.stamp_ns = 100'900'000'000;  // 100.9 s monotonic
    msgs::CameraInfo c{};
    mcap::Bytes b;
    ros2::encode_camera_info(h, c, b);
    ros2::shift_stamp(b, 1'766'000'000'200'000'000);  // + 1766000000.2 s
    auto d = ros2::decode_camera_info(b);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->stamp.sec, 1766000101);
    EXPECT_EQ(d->stamp.nanosec, 100'000'000u);
}

mcap::Bytes rgbd(uint32_t seq, double x) {
    msgs::RgbdFrame f{};
    const size_t size = msgs::rgbd_frame_size(4, 2, &f);
    f.header.seq = seq;
    f.header.stamp_ns = 1'000'000'000 + seq;
    msgs::set_frame_id(f.header, "cam1");
    f.info.width = 4, f.info.height = 2;
    const double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, 0, 0, 1};
    std::memcpy(f.info.world_from_camera, m, sizeof m);
    mcap::Bytes b(size, 0);  // depth all 0: unknown
    std::memcpy(b.data(), &f, sizeof f);
    return b;
}

TEST(Ros2Bag, OnlyCdrChannelsAndOneTfStaticPerPose) {
    const std::string path = testing::temp_path("ros2_writer.mcap");
    constexpr int64_t kOffset = 1'766'000'000'000'000'000;
    auto w = Ros2BagWriter::create(path, {{}, kOffset});
    ASSERT_TRUE(w.ok()) << w.error().message;
    auto cam = (*w)->add_topic("cam1/rgbd", slot_type_of<msgs::RgbdFrame>());
    auto blob = (*w)->add_topic("demo/blob", slot_type_of<msgs::Blob>());
    ASSERT_TRUE(cam.ok() && blob.ok());
    EXPECT_FALSE((*w)->has_ros_type(*blob));
    for (uint32_t i = 0; i < 4; ++i)
        ASSERT_TRUE((*w)->write_slot(*cam, 2'000'000'000 + i, rgbd(i, i < 3 ? 0.5 : 0.6)).ok());
    mcap::Bytes blob_slot(sizeof(msgs::Blob), 0);
    ASSERT_TRUE((*w)->write_slot(*blob, 3'000'000'000, blob_slot).ok());
    EXPECT_EQ((*w)->stats(*cam).nan_pixels, 4u * 8);
    EXPECT_EQ((*w)->stats(*blob).no_ros_type, 1u);
    EXPECT_EQ((*w)->tf_static_messages(), 2u);  // the first pose and its change
    ASSERT_TRUE((*w)->close().ok());

    auto r = mcap::Reader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->header().profile, "ros2");
    std::map<std::string, int> per_topic;
    for (const auto& [id, ch] : r->summary().channels) {
        EXPECT_EQ(ch.message_encoding, "cdr") << ch.topic;
        EXPECT_EQ(r->summary().schemas.at(ch.schema_id).encoding, "ros2msg") << ch.topic;
        EXPECT_TRUE(ch.metadata.count("offered_qos_profiles")) << ch.topic;
        per_topic[ch.topic] = 0;
    }
    std::vector<double> tf_x;
    ASSERT_TRUE(r->read_messages([&](const mcap::Channel& c, const mcap::MessageView& m) {
                    ++per_topic[c.topic];
                    EXPECT_GE(m.log_time, uint64_t(kOffset) + 2'000'000'000) << c.topic;
                    if (c.topic == "/tf_static") {
                        auto t = ros2::decode_tf_message(m.data);
                        EXPECT_TRUE(t.ok() && t->size() == 1u);
                        if (t.ok() && !t->empty()) {
                            EXPECT_EQ(t->at(0).child_frame_id, "cam1");
                            EXPECT_EQ(ros2::from_stamp(t->at(0).stamp), kOffset + 1'000'000'000 + (tf_x.empty() ? 0 : 3));
                            tf_x.push_back(t->at(0).translation[0]);
                        }
                    } else if (c.topic == "/cam1/rgbd/depth") {
                        auto d = ros2::decode_image(m.data);
                        EXPECT_TRUE(d.ok());
                        EXPECT_EQ(ros2::from_stamp(d->stamp), kOffset + 1'000'000'000 + int64_t(m.sequence));
                        float v;
                        std::memcpy(&v, d->data.data(), 4);
                        EXPECT_TRUE(std::isnan(v));
                    }
                    return true;
                }).ok());
    EXPECT_EQ(per_topic, (std::map<std::string, int>{{"/cam1/rgbd/camera_info", 4},
                                                    {"/cam1/rgbd/color", 4},
                                                    {"/cam1/rgbd/depth", 4},
                                                    {"/tf_static", 2}}));
    EXPECT_EQ(tf_x, (std::vector<double>{0.5, 0.6}));
}

}  // namespace
}  // namespace holo::bag
