// The Foxglove protocol pieces (JSON in and out, the Message Data header) and the channel mapping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "msgs/render.hpp"
#include "nodes/foxglove_bridge/channels.hpp"
#include "nodes/foxglove_bridge/protocol.hpp"
#include "shared/bag/cdr.hpp"

namespace holo::foxglove {
namespace {

TEST(FoxgloveProtocol, ParsesSubscribeAndUnsubscribe) {
    auto m = parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":5}]})");
    ASSERT_TRUE(m.ok()) << m.error().message;
    auto* s = std::get_if<Subscribe>(&*m);
    ASSERT_NE(s, nullptr);
    ASSERT_EQ(s->subscriptions.size(), 2u);
    EXPECT_EQ(s->subscriptions[1].id, 7u);
    EXPECT_EQ(s->subscriptions[1].channel_id, 5u);
    auto u = parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[0,7]})");
    ASSERT_TRUE(u.ok());
    ASSERT_NE(std::get_if<Unsubscribe>(&*u), nullptr);
    EXPECT_EQ(std::get<Unsubscribe>(*u).subscription_ids, (std::vector<uint32_t>{0, 7}));
    auto x = parse_client_message(R"({"op":"getParameters","parameterNames":[]})");
    ASSERT_TRUE(x.ok());
    EXPECT_EQ(std::get<Unsupported>(*x).op, "getParameters");
}

TEST(FoxgloveProtocol, RejectsMalformedClientMessages) {
    for (const char* bad : {"", "{", "[]", "42", R"({"op":1})", R"({"op":"subscribe"})",
                            R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
                            R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
                            R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
                            R"({"op":"subscribe","subscriptions":[7]})",
                            R"({"op":"unsubscribe","subscriptionIds":["a"]})"})
        EXPECT_FALSE(parse_client_message(bad).ok()) << bad;
}

TEST(FoxgloveProtocol, AdvertiseAndHeader) {
    Channel c{4, "/cam0/fg/color", "cdr", "sensor_msgs/msg/Image", "uint32 height\n\"q\"", "ros2msg"};
    const std::string a = advertise({&c});
    EXPECT_NE(a.find(R"("op":"advertise")"), std::string::npos) << a;
    EXPECT_NE(a.find(R"("id":4)"), std::string::npos) << a;
    EXPECT_NE(a.find(R"("schemaEncoding":"ros2msg")"), std::string::npos) << a;
    EXPECT_NE(a.find(R"(uint32 height\n\"q\")"), std::string::npos) << a;  // escaped
    EXPECT_NE(server_info("x", "1").find(R"("op":"serverInfo")"), std::string::npos);
    uint8_t h[kMessageDataHeader];
    message_data_header(0x01020304u, 0x1122334455667788ull, h);
    const uint8_t want[] = {1, 4, 3, 2, 1, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
    EXPECT_EQ(std::memcmp(h, want, sizeof want), 0);
}

TEST(FoxgloveChannels, NodeTimingAndMirroredTypes) {
    const auto views = channels_of(bag::slot_type_of<msgs::HdrViews>(), "tracer/views");
    ASSERT_EQ(views.size(), 12u);  // 4 views, 4 coverage masks, 4 rgb8 previews
    EXPECT_EQ(views[0].topic, "/tracer/views/view0");
    EXPECT_EQ(views[11].topic, "/tracer/views/view3_rgb8");
    EXPECT_EQ(channels_of(bag::slot_type_of<msgs::HdrViews>(), "tracer/views", PreviewOptions{false, 1.0f}).size(), 8u);
    EXPECT_EQ(views[0].schema_name, "sensor_msgs/msg/Image");
    EXPECT_TRUE(channels_of(bag::slot_type_of<msgs::EyePosition>(), "eye").empty());

    const auto t = channels_of(bag::slot_type_of<msgs::NodeTiming>(), "timing/tracer");
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0].topic, "/timing/tracer");
    msgs::NodeTiming m{};
    m.header.stamp_ns = 1'500'000'000;
    std::strcpy(m.node, "tracer");
    m.step_count = 2;
    std::strcpy(m.step_name[0], "trace");
    std::strcpy(m.step_name[1], "mask");
    m.step_ms[0] = 12.5;
    m.step_ms[1] = 0.25;
    m.total_ms = 13.0;
    std::vector<uint8_t> slot(sizeof m);
    std::memcpy(slot.data(), &m, sizeof m);
    std::vector<Bytes> out;
    ASSERT_TRUE(encode(bag::slot_type_of<msgs::NodeTiming>(), slot, out).ok());
    ASSERT_EQ(out.size(), 1u);
    bag::cdr::Reader r(out[0]);
    EXPECT_EQ(r.i32(), 1);
    EXPECT_EQ(r.u32(), 500'000'000u);
    r.str();
    EXPECT_EQ(r.str(), "tracer");
    ASSERT_EQ(r.u32(), 2u);
    EXPECT_EQ(r.str(), "trace");
    EXPECT_EQ(r.str(), "mask");
    ASSERT_EQ(r.u32(), 2u);
    EXPECT_EQ(r.f64(), 12.5);
    EXPECT_EQ(r.f64(), 0.25);
    EXPECT_EQ(r.f64(), 13.0);
    EXPECT_TRUE(r.ok());

    // Bad frames are errors, never a crash: too short, too many steps, a plane outside its slot.
    EXPECT_FALSE(encode(bag::slot_type_of<msgs::NodeTiming>(), std::span(slot).first(10), out).ok());
    m.step_count = 99;
    std::memcpy(slot.data(), &m, sizeof m);
    EXPECT_FALSE(encode(bag::slot_type_of<msgs::NodeTiming>(), slot, out).ok());
    msgs::HdrViews v{};
    v.views[0].offset = 1 << 20;
    v.views[0].width = v.views[0].height = 64;
    v.views[0].step = 64 * 12;
    v.views[0].encoding = msgs::Encoding::kRgb32F;
    std::vector<uint8_t> vs(sizeof v);
    std::memcpy(vs.data(), &v, sizeof v);
    EXPECT_FALSE(encode(bag::slot_type_of<msgs::HdrViews>(), vs, out).ok());
    // Only the preview of view 0 wanted (channel 8): checked without the mirror.
    EXPECT_FALSE(encode(bag::slot_type_of<msgs::HdrViews>(), vs, out, PreviewOptions{}, uint64_t{1} << 8).ok());
    v.views[0].offset = sizeof v;
    v.views[0].step = 64;  // rows shorter than 64 pixels of 12 bytes
    vs.assign(sizeof v + 64 * 64 * 12, 0);
    std::memcpy(vs.data(), &v, sizeof v);
    EXPECT_FALSE(encode(bag::slot_type_of<msgs::HdrViews>(), vs, out, PreviewOptions{}, uint64_t{1} << 8).ok());
}

TEST(FoxgloveChannels, PreviewAloneEqualsPreviewWithEverything) {
    msgs::HdrViews m{};
    const size_t size = msgs::hdr_views_size(32, 16, &m);
    std::vector<uint8_t> slot(size);
    std::memcpy(slot.data(), &m, sizeof m);
    for (size_t i = sizeof m; i < size; i += 4) {
        const float f = float(i % 997) / 500.0f;
        std::memcpy(slot.data() + i, &f, 4);
    }
    std::vector<Bytes> all, alone;
    ASSERT_TRUE(encode(bag::slot_type_of<msgs::HdrViews>(), slot, all).ok());
    ASSERT_TRUE(encode(bag::slot_type_of<msgs::HdrViews>(), slot, alone, PreviewOptions{}, uint64_t{1} << 10).ok());
    ASSERT_EQ(all.size(), 12u);
    ASSERT_EQ(alone.size(), 12u);
    EXPECT_FALSE(all[10].empty());
    EXPECT_EQ(all[10], alone[10]);
    EXPECT_TRUE(alone[0].empty());
    EXPECT_TRUE(alone[11].empty());
}

/// Mutated headers of every type the bridge converts (plane records, counts, offsets, sizes): each
/// either converts or is an error, never a crash or a read outside the slot (ASan builds check the
/// latter).
TEST(FoxgloveChannels, MutatedFramesNeverCrash) {
    struct Case {
        bag::SlotType type;
        std::vector<uint8_t> slot;
    };
    std::vector<Case> cases;
    {
        msgs::HdrViews m{};
        std::vector<uint8_t> b(msgs::hdr_views_size(16, 8, &m));
        std::memcpy(b.data(), &m, sizeof m);
        cases.push_back({bag::slot_type_of<msgs::HdrViews>(), b});
    }
    {
        msgs::PointCloud pc{};
        pc.count = 10;
        pc.points_offset = (sizeof pc + 63) & ~size_t{63};
        std::vector<uint8_t> b(msgs::point_cloud_size(pc.count));
        std::memcpy(b.data(), &pc, sizeof pc);
        cases.push_back({bag::slot_type_of<msgs::PointCloud>(), b});
    }
    {
        msgs::NodeTiming t{};
        t.step_count = 3;
        std::vector<uint8_t> b(sizeof t);
        std::memcpy(b.data(), &t, sizeof t);
        cases.push_back({bag::slot_type_of<msgs::NodeTiming>(), b});
    }
    uint32_t x = 2463534242u;
    auto next = [&x] {
        x ^= x << 13, x ^= x >> 17, x ^= x << 5;
        return x;
    };
    int converted = 0, refused = 0;
    for (const Case& c : cases)
        for (int n = 0; n < 3000; ++n) {
            std::vector<uint8_t> slot = c.slot;
            const size_t head = std::min<size_t>(slot.size(), 512);
            for (int k = 0, m = 1 + int(next() % 4); k < m; ++k) {
                const size_t at = next() % head;
                const uint32_t v = next();
                std::memcpy(slot.data() + at, &v, std::min<size_t>(4, slot.size() - at));
            }
            if (next() % 8 == 0) slot.resize(next() % (slot.size() + 1));
            std::vector<Bytes> out;
            const uint64_t wanted = next() % 2 ? ~uint64_t{0} : uint64_t{next()};
            if (encode(c.type, slot, out, PreviewOptions{}, wanted).ok()) ++converted;
            else ++refused;
        }
    EXPECT_GT(converted, 0);
    EXPECT_GT(refused, 0);
}

TEST(FoxgloveProtocol, MutatedClientMessagesNeverCrash) {
    const std::string good = R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3}]})";
    uint32_t x = 88172645u;
    for (int n = 0; n < 5000; ++n) {
        std::string s = good;
        for (int k = 0; k < 3; ++k) {
            x ^= x << 13, x ^= x >> 17, x ^= x << 5;
            s[x % s.size()] = static_cast<char>(x >> 24);
        }
        (void)parse_client_message(s);
    }
    std::string deep(100000, '[');
    EXPECT_FALSE(parse_client_message(deep).ok());
}

}  // namespace
}  // namespace holo::foxglove
