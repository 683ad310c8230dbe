// A publisher SIGKILLed and started again continues header.seq on its ring (the node runtime
// opens output rings with ring::WriterOptions::continue_seq): the real demo_publisher binary,
// read in lockstep so no frame is skipped.

#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/shm_prefix.hpp"

namespace holo::ring {
namespace {

using namespace std::chrono_literals;
namespace harness = holo::testing;
using harness::ExitStatus;

const TopicSpec kSpec{"demo/pattern", type_id<msgs::Blob>(), 16384, 4};

uint64_t header_seq(const Sample& s) {
    msgs::Blob b;
    std::memcpy(&b, s.data().data(), sizeof b);
    return b.header.seq;
}

/// Takes `n` frames (lockstep, each within 5 s) and appends their header seqs.
::testing::AssertionResult take(Reader& r, int n, std::vector<uint64_t>& seqs) {
    for (int i = 0; i < n; ++i) {
        auto s = r.wait(5s);
        if (!s) return ::testing::AssertionFailure() << "no frame " << i << " of " << n << " within 5 s";
        seqs.push_back(header_seq(*s));
    }
    return ::testing::AssertionSuccess();
}

holo::Result<harness::RunningNode> start(const harness::ShmPrefix& prefix) {
    return harness::RunningNode::start(prefix, harness::bin("holo_demo_publisher"), "pub",
                                       {"--remap", "out:=demo/pattern", "rate_hz:=200", "payload_bytes:=1KiB"});
}

TEST(RespawnSeq, AKilledPublisherStartedAgainContinuesTheSeq) {
    harness::ShmPrefix prefix("respawnseq");
    ASSERT_TRUE(prefix.create_ring(kSpec).ok());
    auto r = Reader::open(prefix.str(), kSpec.topic, kSpec.type, Mode::kLockstep);
    ASSERT_TRUE(r.ok()) << r.error().message;
    std::vector<uint64_t> before, after;
    {
        auto pub = start(prefix);
        ASSERT_TRUE(pub.ok()) << pub.error().message;
        ASSERT_TRUE(take(*r, 20, before)) << pub->log();
        EXPECT_EQ(pub->process().kill(), ExitStatus::signaled(SIGKILL));
    }
    // Whatever the killed one published after our last take is on the ring too: the newest seq.
    uint64_t newest = before.back();
    while (auto s = r->wait(200ms)) newest = header_seq(*s);
    {
        auto pub = start(prefix);
        ASSERT_TRUE(pub.ok()) << pub.error().message;
        ASSERT_TRUE(take(*r, 20, after)) << pub->log();
    }
    EXPECT_EQ(before.front(), 0u) << "the first publisher on a fresh ring starts at its own 0";
    for (size_t i = 1; i < before.size(); ++i) EXPECT_EQ(before[i], before[i - 1] + 1);
    EXPECT_EQ(after.front(), newest + 1) << "the respawned publisher did not continue the seq";
    for (size_t i = 1; i < after.size(); ++i) EXPECT_EQ(after[i], after[i - 1] + 1);
    std::printf("respawn-seq | SIGKILL of demo_publisher after seq %llu, started again | first seq %llu\n",
                static_cast<unsigned long long>(newest), static_cast<unsigned long long>(after.front()));
}

}  // namespace
}  // namespace holo::ring
