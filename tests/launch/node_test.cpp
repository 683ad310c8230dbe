// A node process run by hand (no launcher): the command line, --describe, config errors, and the
// bad-frame policy: a short, corrupt or out-of-bounds frame is dropped and counted, the node
// keeps relaying good frames, and SIGTERM ends it cleanly; and the status record a spawn clears.

#include <signal.h>

#include <chrono>
#include <cstring>
#include <memory>

#include <gtest/gtest.h>

#include "msgs/render.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/node/node.hpp"
#include "shared/node/status.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;

TEST(NodeStatus, ClearForStartMovesTheNoteCountOn) {
    auto st = std::make_unique<node_status::Status>();
    st->frames = 7;
    std::strcpy(st->note, "quality level 3");
    st->note_seq = 6;
    ASSERT_EQ(node_status::read_note(*st), "quality level 3");
    node_status::clear_for_start(*st);
    // A reader that saw 6 before copying sees another even count after: it reads again.
    EXPECT_EQ(st->note_seq.load(), 8u);
    EXPECT_EQ(node_status::read_note(*st), "");
    EXPECT_EQ(st->frames.load(), 0u);
    // A process killed while writing its note left the count odd: the next one is even again.
    st->note_seq = 9;
    node_status::clear_for_start(*st);
    EXPECT_EQ(st->note_seq.load(), 10u);
}

TEST(NodeProcess, DescribePrintsPorts) {
    auto [rc, out] = test::run(test::bin("holo_demo_relay") + " --describe");
    EXPECT_EQ(rc, 0);
    EXPECT_NE(out.find(fmt::format("port in in holo/Blob 1 {:016x} {} live", msgs::type_hash<msgs::Blob>(),
                                   sizeof(msgs::Blob))), std::string::npos) << out;
    EXPECT_NE(out.find("port out out holo/Blob 1"), std::string::npos) << out;
}

TEST(NodeProcess, ConfigErrorsExitWithConfigCodeAndLocation) {
    auto [rc, out] = test::run(test::bin("holo_demo_publisher") + " --origin launch/x.yaml:7 --param rate_hz:=-1 colour:=red");
    EXPECT_EQ(rc, kExitConfig) << out;
    EXPECT_NE(out.find("launch/x.yaml:7: rate_hz: expected a value in [0.1, 10000], found '-1'"), std::string::npos) << out;
    EXPECT_NE(out.find("command line: colour: unknown key"), std::string::npos) << out;
    std::tie(rc, out) = test::run(test::bin("holo_demo_relay") + " --remap inn:=x/y");
    EXPECT_EQ(rc, kExitConfig);
    EXPECT_NE(out.find("node demo_relay has no port 'inn' (ports: in, out)"), std::string::npos) << out;
    std::tie(rc, out) = test::run(test::bin("holo_demo_relay") + " --bogus");
    EXPECT_EQ(rc, kExitConfig);
    EXPECT_NE(out.find("unknown argument '--bogus'"), std::string::npos) << out;
}

TEST(NodeProcess, MissingRingIsAResourceFailure) {
    auto [rc, out] = test::run(test::bin("holo_demo_relay") + " --prefix " + test::unique_name("noring"));
    EXPECT_EQ(rc, kExitResource) << out;
    EXPECT_NE(out.find("input port 'in'"), std::string::npos) << out;
}

TEST(NodeProcess, BadFramesAreDroppedCountedAndSurvived) {
    testing::ShmPrefix prefix("badframes");
    for (const char* t : {"t/in", "t/out", "t/timing"}) {
        ring::TopicSpec s{t, t == std::string("t/timing") ? ring::type_id<msgs::NodeTiming>() : ring::type_id<msgs::Blob>(),
                          4096, 6};
        ASSERT_TRUE(prefix.create_ring(s).ok());
    }
    auto writer = ring::Writer::open(prefix.str(), "t/in", ring::type_id<msgs::Blob>());
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    auto out = ring::Reader::open(prefix.str(), "t/out", ring::type_id<msgs::Blob>(), ring::Mode::kLockstep);
    ASSERT_TRUE(out.ok());
    auto timing = ring::Reader::open(prefix.str(), "t/timing", ring::type_id<msgs::NodeTiming>());
    ASSERT_TRUE(timing.ok());

    auto relay = testing::RunningNode::start(
        prefix, "holo_demo_relay", "relay",
        {"--remap", "in:=t/in", "--remap", "out:=t/out", "--timing-topic", "t/timing", "--lockstep"});
    ASSERT_TRUE(relay.ok()) << relay.error().message;
    const testing::NodeStatus& status = relay->status();

    auto send = [&](uint64_t seq, size_t bytes, auto&& corrupt) {
        std::span<std::byte> slot = writer->acquire();
        ASSERT_GE(slot.size(), 256u);
        msgs::Blob b{};
        b.header.seq = seq;
        b.payload_offset = 128;
        b.size = 64;
        for (size_t i = 0; i < 64; ++i) slot[128 + i] = static_cast<std::byte>(seq + i);
        b.checksum = msgs::fnv1a({reinterpret_cast<const char*>(slot.data() + 128), 64});
        corrupt(b);
        std::memcpy(slot.data(), &b, sizeof(b));
        writer->commit(bytes);  // the relay reads in lockstep: the next acquire() waits until it took this one
    };
    auto none = [](msgs::Blob&) {};
    send(1, 192, none);                                           // good
    send(2, 40, none);                                            // shorter than a Blob: rejected by the runtime
    send(3, 192, [](msgs::Blob& b) { b.checksum ^= 1; });         // corrupt payload
    send(4, 192, [](msgs::Blob& b) { b.size = uint64_t{1} << 40; });       // payload outside the sample
    send(5, 192, [](msgs::Blob& b) { b.payload_offset = 8; });    // offset inside the struct
    send(6, 192, none);                                           // good again

    ASSERT_FALSE(writer->acquire().empty()) << "the relay took frame 6";
    std::vector<uint64_t> relayed;
    for (int i = 0; i < 10 && relayed.size() < 2; ++i) {
        auto s = out->wait(500ms);
        if (!s) continue;
        msgs::Blob b;
        std::memcpy(&b, s->data().data(), sizeof(b));
        relayed.push_back(b.header.seq);
    }
    EXPECT_EQ(relayed, (std::vector<uint64_t>{1, 6}));
    EXPECT_EQ(status->dropped.load(), 3u) << "checksum, size and offset";
    EXPECT_EQ(status->ports[0].rejected.load(), 1u) << "the short frame";
    EXPECT_EQ(status->exceptions.load(), 0u);
    EXPECT_GE(status->frames.load(), 2u);
    EXPECT_GE(status->step_count.load(), 2u);
    EXPECT_STREQ(status->step_name[0], "verify");

    auto t = timing->wait(1s);
    ASSERT_TRUE(t.has_value());
    msgs::NodeTiming nt;
    std::memcpy(&nt, t->data().data(), sizeof(nt));
    EXPECT_STREQ(nt.node, "relay");
    EXPECT_GE(nt.step_count, 1u);
    EXPECT_STREQ(nt.step_name[0], "verify");

    EXPECT_EQ(relay->process().stop(SIGTERM, 10s), testing::ExitStatus::exited(0));
    EXPECT_EQ(status->state.load(), static_cast<uint32_t>(node_status::State::kStopping));
}

TEST(NodeProcess, LauncherRefusesRingsThatDoNotFitDevShm) {
    auto [rc, out] = test::run(test::bin("holo-launch") + " " + test::data("too_big.yaml") + " --prefix " +
                               test::unique_name("big") + " --socket /tmp/holo-test-" + test::unique_name("big") + ".sock");
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("MiB /dev/shm holds; lower slot_size or slots"), std::string::npos) << out;
}

}  // namespace
}  // namespace holo
