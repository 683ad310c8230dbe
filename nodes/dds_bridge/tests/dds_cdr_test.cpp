// The raw-CDR layer on Cyclone DDS: names, and bytes written on one participant arriving
// unchanged on another (one process: Cyclone delivers locally; tests/dds crosses processes).

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "nodes/dds_bridge/dds_cdr.hpp"

namespace holo::dds {
namespace {

using namespace std::chrono_literals;

std::string loopback() { return "file://" HOLO_SOURCE_DIR "/configs/dds/loopback.xml"; }
uint32_t domain() { return 10 + static_cast<uint32_t>(getpid()) % 30; }  // tests/dds use other ranges

TEST(DdsNames, RosConventions) {
    EXPECT_EQ(dds_type_name("sensor_msgs/msg/Image").value(), "sensor_msgs::msg::dds_::Image_");
    EXPECT_EQ(dds_type_name("holo_msgs/msg/SlotMeta").value(), "holo_msgs::msg::dds_::SlotMeta_");
    EXPECT_FALSE(dds_type_name("sensor_msgs/Image").ok());
    EXPECT_EQ(dds_topic_name("cam0/rgbd/color").value(), "rt/cam0/rgbd/color");
    auto dash = dds_topic_name("cam-0/rgbd");
    ASSERT_FALSE(dash.ok());
    EXPECT_NE(dash.error().message.find("'-'"), std::string::npos) << dash.error().message;
    EXPECT_FALSE(dds_topic_name("cam0//rgbd").ok());
    EXPECT_FALSE(dds_topic_name("0cam/rgbd").ok());
    EXPECT_FALSE(dds_topic_name("").ok());
}

TEST(DdsCdr, BadConfigurationIsAnError) {
    auto p = Participant::create(domain(), "<CycloneDDS><Domain><General><NoSuchElement/></General></Domain></CycloneDDS>");
    EXPECT_FALSE(p.ok());
}

TEST(DdsCdr, NetworkConfigTakesInterfaceAndPeerFromTheEnvironment) {
    const std::string network = "file://" HOLO_SOURCE_DIR "/configs/dds/network.xml";
    ::unsetenv("HOLO_DDS_INTERFACE");
    ::unsetenv("HOLO_DDS_PEER");
    EXPECT_FALSE(Participant::create(domain(), network).ok());  // unset: an error, never a default
    // Loopback values only: this test sends nothing anywhere else.
    ::setenv("HOLO_DDS_INTERFACE", "lo", 1);
    ::setenv("HOLO_DDS_PEER", "127.0.0.1", 1);
    auto p = Participant::create(domain(), network);
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message);
    ::unsetenv("HOLO_DDS_INTERFACE");
    ::unsetenv("HOLO_DDS_PEER");
}

template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (pred()) return true;
        std::this_thread::sleep_for(5ms);
    }
    return pred();
}

void write_and_take(QosProfile profile) {
    auto p = Participant::create(domain(), loopback());
    ASSERT_TRUE(p.ok()) << p.error().message;
    Qos q;
    q.profile = profile;
    // The pid in the name: another test process may share the domain.
    const std::string topic = "rt/test/bytes_" + std::to_string(getpid());
    auto w = Writer::create(*p, topic, "test_msgs::msg::dds_::Bytes_", q);
    auto r = Reader::create(*p, topic, "test_msgs::msg::dds_::Bytes_", q);
    ASSERT_TRUE(w.ok()) << w.error().message;
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(wait_until([&] { return w->matched() == 1 && r->matched() == 1; }, 5s));
    auto ws = WaitSet::create(*p, {&r.value()});
    ASSERT_TRUE(ws.ok()) << ws.error().message;
    EXPECT_FALSE(ws->wait(10ms));  // nothing yet
    Bytes big(300000);
    for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i * 31 + 7);
    big[0] = 0x00, big[1] = 0x01, big[2] = 0x00, big[3] = 0x00;
    Bytes odd = {0x00, 0x01, 0x00, 0x00, 9, 8, 7};  // 7 bytes: padded to 8 on the wire
    ASSERT_TRUE(w->write(Bytes(big)).ok());
    ASSERT_TRUE(w->write(Bytes(odd)).ok());
    ASSERT_TRUE(ws->wait(5s));
    std::vector<Bytes> got;
    ASSERT_TRUE(wait_until([&] {
        while (auto b = r->take()) got.push_back(std::move(*b));
        return got.size() >= 2;
    }, 5s));
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0], big);
    ASSERT_EQ(got[1].size(), 8u);
    EXPECT_EQ(got[1][3], 1);  // options: one padding byte
    EXPECT_EQ(Bytes(got[1].begin() + 4, got[1].begin() + 7), Bytes({9, 8, 7}));
    EXPECT_FALSE(r->take());
    EXPECT_FALSE(w->write(Bytes{1, 2}).ok());  // no encapsulation header
}

TEST(DdsCdr, SensorQosWriteTake) { write_and_take(QosProfile::kSensor); }
TEST(DdsCdr, LockstepQosWriteTake) { write_and_take(QosProfile::kLockstep); }

}  // namespace
}  // namespace holo::dds
