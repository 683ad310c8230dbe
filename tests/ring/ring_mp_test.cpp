// Multi-process ring tests: real processes (ring_helper, fork + exec) writing and reading
// self-checking frames, SIGKILLed at random points. Every test uses its own shm prefix and
// bounded waits; a hung helper fails the test and is stopped and reaped instead of hanging it
// (holo::testing: NodeProcess for the helpers, ShmPrefix for every segment under the prefix).

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/temp_dir.hpp"

namespace holo::ring {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace harness = holo::testing;  // `testing` here is shared/ring/test_frames.hpp's
using harness::ExitStatus;
using harness::NodeProcess;

// Sanitizer builds run the helpers 20-50x slower; the counts shrink so the bounds still hold.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr long kKillTestFrames = 100000;
#else
constexpr long kKillTestFrames = 1000000;
#endif

/// The last complete line of `text` that starts with `start` ("" when there is none).
std::string last_line(const std::string& text, std::string_view start) {
    std::string found;
    size_t at = 0;
    for (size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1)
        if (std::string_view(text).substr(at, nl - at).starts_with(start)) found = text.substr(at, nl - at);
    return found;
}

/// Waits until helper `p` printed a line that starts with `start` (each mode says "ready",
/// "created", "stalled" once). Fails with the helper's output after `timeout`, or as soon as the
/// helper ends without having printed it.
::testing::AssertionResult printed(NodeProcess& p, std::string_view start, std::chrono::milliseconds timeout) {
    bool ended = false;
    harness::wait_until(
        [&] {
            ended = !p.running();  // before reading the log: a line printed just before exiting counts
            return ended || !last_line(p.log(), start).empty();
        },
        timeout);
    if (!last_line(p.log(), start).empty()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "no line '" << start << "' from ring_helper ("
                                         << (ended ? p.status().describe() : "timed out") << "); output:\n"
                                         << p.log();
}

struct ReadResult {
    long delivered = -1, missed = -1, torn = -1, bad = -1, last = -2;
};
ReadResult parse_read(const std::string& l) {
    ReadResult r;
    std::sscanf(l.c_str(), "delivered %ld missed %ld torn %ld bad %ld last %ld", &r.delivered,
                &r.missed, &r.torn, &r.bad, &r.last);
    return r;
}
struct WriteResult {
    long published = -1, drops = -1;
    double ms = -1;
};
WriteResult parse_write(const std::string& l) {
    WriteResult r;
    std::sscanf(l.c_str(), "published %ld drops %ld ms %lf", &r.published, &r.drops, &r.ms);
    return r;
}

class RingMp : public ::testing::Test {
protected:
    void create(const std::string& topic, size_t slot_size, uint32_t slots) {
        auto r = prefix_.create_ring(TopicSpec{topic, type_id<msgs::Blob>(), slot_size, slots});
        ASSERT_TRUE(r.ok()) << r.error().message;
    }
    /// `ring_helper <mode> <prefix> <rest...>` on this test's prefix, its output in a log of its
    /// own; stopped (SIGTERM, then SIGKILL) and reaped when it goes. One that cannot be started
    /// fails the test (and is a process that never runs).
    NodeProcess helper(std::vector<std::string> args) {
        args.insert(args.begin(), RING_HELPER);
        args.insert(args.begin() + 2, prefix_.str());
        harness::SpawnOptions o;
        o.log = logs_.file("helper" + std::to_string(helpers_++) + ".log");
        o.stop_grace = 5s;
        auto p = NodeProcess::spawn(std::move(args), std::move(o));
        if (!p) {
            ADD_FAILURE() << p.error().message;
            return {};
        }
        return std::move(*p);
    }
    /// Every segment under it (rings the helpers created too) is removed after the test.
    harness::ShmPrefix prefix_{std::string("mp_") + ::testing::UnitTest::GetInstance()->current_test_info()->name()};
    harness::TempDir logs_{"ring_mp"};
    int helpers_ = 0;
};

TEST_F(RingMp, TornFramesAreNeverDeliveredAcrossProcesses) {
    create("torn/frames", 65536, 6);  // 3 readers, the zero-copy ones may hold 2 pins at a swap
    std::vector<NodeProcess> readers;
    for (const char* how : {"live", "live", "copy"}) {
        readers.push_back(helper({"read", "torn/frames", how, "29999", "10000", "--double-check"}));
        ASSERT_TRUE(printed(readers.back(), "ready", 5s));
    }
    NodeProcess writer = helper({"write", "torn/frames", "30000", "1024", "65536"});
    auto wrc = writer.wait(30s);
    ASSERT_FALSE(wrc.running()) << "writer hung: " << writer.log();
    EXPECT_EQ(wrc, ExitStatus::exited(0)) << writer.log();
    WriteResult w = parse_write(last_line(writer.log(), "published"));
    EXPECT_EQ(w.published, 30000);
    EXPECT_EQ(w.drops, 0);
    for (auto& r : readers) {
        auto rc = r.wait(10s);
        ASSERT_FALSE(rc.running()) << r.log();
        EXPECT_EQ(rc, ExitStatus::exited(0)) << r.log();  // reached the last frame, nothing bad
        ReadResult rr = parse_read(last_line(r.log(), "delivered"));
        EXPECT_EQ(rr.bad, 0) << r.log();
        EXPECT_EQ(rr.last, 29999);
        EXPECT_GT(rr.delivered, 0);
    }
}

TEST_F(RingMp, SigkilledReadersNeverStallTheWriter) {
    create("kill/readers", 4096, 8);
    NodeProcess writer = helper({"write", "kill/readers", std::to_string(kKillTestFrames), "512", "4096"});
    ASSERT_TRUE(printed(writer, "ready", 5s));
    std::mt19937 rng(12345);
    int killed = 0;
    const auto deadline = Clock::now() + 40s;
    std::vector<NodeProcess> alive;
    while (writer.running() && Clock::now() < deadline) {
        const char* kinds[] = {"live", "copy", "hold"};
        const char* kind = kinds[rng() % 3];
        if (std::string(kind) == "hold")
            alive.push_back(helper({"hold", "kill/readers"}));
        else
            alive.push_back(helper({"read", "kill/readers", kind, "999999999", "2000", "--double-check"}));
        std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 25));
        // Kill the older one at a random point (in a wait, mid-verify, holding a pin).
        if (alive.size() >= 2) {
            alive.front().kill();
            alive.erase(alive.begin());
            ++killed;
        }
        if (!writer.running()) break;
    }
    auto rc = writer.wait(std::chrono::duration_cast<std::chrono::milliseconds>(
        std::max<Clock::duration>(deadline - Clock::now(), 1s)));
    ASSERT_FALSE(rc.running()) << "writer did not finish its count in time: " << writer.log();
    EXPECT_EQ(rc, ExitStatus::exited(0)) << writer.log();
    WriteResult w = parse_write(last_line(writer.log(), "published"));
    EXPECT_EQ(w.published, kKillTestFrames);
    // Dead readers' pins were reclaimed: the writer never found the ring full.
    EXPECT_EQ(w.drops, 0) << writer.log();
    EXPECT_GT(killed, 3);
    std::printf("killed %d readers while the writer ran (%s)\n", killed, last_line(writer.log(), "published").c_str());
    for (auto& p : alive) p.kill();
    alive.clear();
    // The ring is still healthy: the last frame is readable and intact.
    auto r = Reader::open(prefix_.str(), "kill/readers", type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok());
    auto s = r->latest();
    ASSERT_TRUE(s.has_value());
    uint64_t frame = 0;
    std::string why;
    EXPECT_TRUE(testing::verify_frame(s->data(), &frame, &why)) << why;
    EXPECT_EQ(frame, static_cast<uint64_t>(kKillTestFrames - 1));
}

TEST_F(RingMp, WriterKilledMidFrameNeverDeliversThePartialFrame) {
    create("kill/writer", 1 << 20, 4);
    NodeProcess reader = helper({"read", "kill/writer", "live", "999999", "2000", "--double-check"});
    ASSERT_TRUE(printed(reader, "ready", 5s));
    NodeProcess writer = helper({"write", "kill/writer", "100", "200000", "1048576", "--die-mid-frame", "50"});
    auto wrc = writer.wait(20s);
    ASSERT_FALSE(wrc.running());
    EXPECT_EQ(wrc, ExitStatus::signaled(SIGKILL)) << writer.log();
    auto rrc = reader.wait(20s);
    ASSERT_FALSE(rrc.running());
    ReadResult rr = parse_read(last_line(reader.log(), "delivered"));
    EXPECT_EQ(rr.bad, 0) << reader.log();
    EXPECT_EQ(rr.last, 49) << reader.log();  // frame 50 was half-written, never delivered

    auto r = Reader::open(prefix_.str(), "kill/writer", type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok());
    {
        auto s = r->latest();
        ASSERT_TRUE(s.has_value());
        uint64_t frame = 0;
        EXPECT_TRUE(testing::verify_frame(s->data(), &frame, nullptr));
        EXPECT_EQ(frame, 49u);
        EXPECT_EQ(s->seq(), 50u);
    }
    // Hot restart: a new writer process takes the segment over and the counter continues.
    NodeProcess again = helper({"write", "kill/writer", "20", "1000", "200000", "--start", "50"});
    ASSERT_EQ(again.wait(20s), ExitStatus::exited(0)) << again.log();
    auto s = r->wait(1s);
    ASSERT_TRUE(s.has_value());
    uint64_t frame = 0;
    EXPECT_TRUE(testing::verify_frame(s->data(), &frame, nullptr));
    EXPECT_EQ(frame, 69u);
    EXPECT_EQ(s->seq(), 70u);
}

TEST_F(RingMp, WriterKilledAtRandomPointsNeverTearsAFrame) {
    create("kill/random", 1 << 20, 5);
    NodeProcess r1 = helper({"read", "kill/random", "live", "999999999", "3000", "--double-check"});
    NodeProcess r2 = helper({"read", "kill/random", "copy", "999999999", "3000"});
    ASSERT_TRUE(printed(r1, "ready", 5s));
    ASSERT_TRUE(printed(r2, "ready", 5s));
    std::mt19937 rng(777);
    for (int round = 0; round < 6; ++round) {
        NodeProcess w = helper({"write", "kill/random", "100000", "65536", "1048576", "--start",
                                std::to_string(round * 100000)});
        ASSERT_TRUE(printed(w, "ready", 5s));
        std::this_thread::sleep_for(std::chrono::milliseconds(5 + rng() % 40));
        w.signal(SIGKILL);
        ASSERT_FALSE(w.wait(5s).running());
    }
    auto a = r1.wait(20s), b = r2.wait(20s);
    ASSERT_TRUE(!a.running() && !b.running());
    ReadResult ra = parse_read(last_line(r1.log(), "delivered")), rb = parse_read(last_line(r2.log(), "delivered"));
    EXPECT_EQ(ra.bad, 0) << r1.log();
    EXPECT_EQ(rb.bad, 0) << r2.log();
    EXPECT_GT(ra.delivered, 6);
    EXPECT_GT(rb.delivered, 6);
    EXPECT_GE(ra.last, 500000);  // it saw frames of the last writer
}

TEST_F(RingMp, TypeMismatchRefusedInAnotherProcess) {
    create("cam0/rgbd", 1024, 4);
    NodeProcess reader = helper({"read", "cam0/rgbd", "live", "1", "100", "--type", "mask"});
    EXPECT_EQ(reader.wait(10s), ExitStatus::exited(2));
    EXPECT_NE(reader.log().find("error topic cam0/rgbd holds holo/Blob v1, reader expects "
                                "holo/MaskFrame v1"),
              std::string::npos)
        << reader.log();
}

TEST_F(RingMp, StaleSegmentIsReclaimedLiveOneRefused) {
    const TopicSpec spec{"stale", type_id<msgs::Blob>(), 1024, 4};
    {
        NodeProcess launcher = helper({"create", "stale", "1024", "4"});  // creates, exits: stale
        ASSERT_EQ(launcher.wait(10s), ExitStatus::exited(0)) << launcher.log();
    }
    {
        NodeProcess w = helper({"write", "stale", "3", "200", "200"});
        ASSERT_EQ(w.wait(10s), ExitStatus::exited(0)) << w.log();
    }
    ASSERT_EQ(topic_stats(prefix_.str(), "stale")->published, 3u);
    auto r = create_segment(prefix_.str(), spec);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(topic_stats(prefix_.str(), "stale")->published, 0u);
    EXPECT_EQ(topic_stats(prefix_.str(), "stale")->owner_pid, ::getpid());
    ASSERT_TRUE(remove_segment(prefix_.str(), "stale").ok());

    NodeProcess live = helper({"create", "stale", "1024", "4", "--sleep"});
    ASSERT_TRUE(printed(live, "created", 10s));
    r = create_segment(prefix_.str(), spec);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(fmt::format("owned by live launcher pid {}", live.pid())),
              std::string::npos)
        << r.error().message;
    // An orphaned writer keeps a dead launcher's segment from being reclaimed under it.
    NodeProcess writer = helper({"write", "stale", "1000000", "200", "200", "--rate-hz", "200"});
    ASSERT_TRUE(printed(writer, "ready", 10s));
    live.signal(SIGKILL);
    ASSERT_FALSE(live.wait(5s).running());
    r = create_segment(prefix_.str(), spec);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(fmt::format("writer pid {} still runs", writer.pid())),
              std::string::npos)
        << r.error().message;
    writer.signal(SIGKILL);
    ASSERT_FALSE(writer.wait(5s).running());
    r = create_segment(prefix_.str(), spec);
    EXPECT_TRUE(r.ok()) << r.error().message;
}

TEST_F(RingMp, LockstepWriterWaitsForSlowReaderProcess) {
    create("lock/slow", 4096, 4);
    NodeProcess reader = helper({"read", "lock/slow", "lockstep", "199", "3000", "--delay-us", "1000"});
    ASSERT_TRUE(printed(reader, "ready", 5s));
    auto w = Writer::open(prefix_.str(), "lock/slow", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    EXPECT_EQ(w->lockstep_readers(), 1u);
    for (uint64_t f = 0; f < 200; ++f) {
        auto slot = w->acquire();
        ASSERT_FALSE(slot.empty()) << "frame " << f;
        w->commit(testing::fill_frame(slot, f, 4096));
    }
    auto rc = reader.wait(20s);
    ASSERT_FALSE(rc.running());
    EXPECT_EQ(rc, ExitStatus::exited(0)) << reader.log();  // every frame, in order (checked by the helper)
    ReadResult rr = parse_read(last_line(reader.log(), "delivered"));
    EXPECT_EQ(rr.delivered, 200);
    EXPECT_EQ(rr.missed, 0);
    EXPECT_EQ(rr.bad, 0);
}

TEST_F(RingMp, KilledLockstepReaderReleasesItsClaim) {
    create("lock/killed", 1024, 4);
    NodeProcess staller = helper({"stall", "lock/killed", "3"});
    ASSERT_TRUE(printed(staller, "ready", 5s));
    auto w = Writer::open(prefix_.str(), "lock/killed", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    for (uint64_t f = 0; f < 3; ++f) {
        auto slot = w->acquire();
        ASSERT_FALSE(slot.empty());
        w->commit(testing::fill_frame(slot, f, 512));
    }
    ASSERT_TRUE(printed(staller, "stalled", 5s));
    auto slot = w->acquire();
    ASSERT_FALSE(slot.empty());  // frame 2 was taken before the stall
    w->commit(testing::fill_frame(slot, 3, 512));
    EXPECT_TRUE(w->acquire(100ms).empty());  // frame 3 is owed to the stalled reader: wait
    EXPECT_EQ(w->lockstep_readers(), 1u);
    staller.signal(SIGKILL);
    ASSERT_FALSE(staller.wait(5s).running());
    EXPECT_FALSE(w->acquire(10s).empty());  // its claim went with it
    EXPECT_EQ(w->lockstep_readers(), 0u);
}

TEST_F(RingMp, LateJoinerAndRestartedReaderGetTheLatestFrame) {
    create("late/topic", 4096, 4);
    NodeProcess w = helper({"write", "late/topic", "10", "1000", "4000"});
    ASSERT_EQ(w.wait(10s), ExitStatus::exited(0)) << w.log();
    for (int start = 0; start < 2; ++start) {  // the second is a restarted reader
        NodeProcess r = helper({"read", "late/topic", "live", "9", "200"});
        ASSERT_EQ(r.wait(10s), ExitStatus::exited(0)) << r.log();
        ReadResult rr = parse_read(last_line(r.log(), "delivered"));
        EXPECT_EQ(rr.delivered, 1);
        EXPECT_EQ(rr.last, 9);
        EXPECT_EQ(rr.bad, 0);
    }
}

}  // namespace
}  // namespace holo::ring
