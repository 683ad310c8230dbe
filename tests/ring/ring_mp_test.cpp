// Multi-process ring tests: real processes (ring_helper, fork + exec) writing and reading
// self-checking frames, SIGKILLed at random points. Every test uses its own shm prefix and
// bounded waits; a hung helper is killed and fails the test instead of hanging it.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"

namespace holo::ring {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Sanitizer builds run the helpers 20-50x slower; the counts shrink so the bounds still hold.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr long kKillTestFrames = 100000;
#else
constexpr long kKillTestFrames = 1000000;
#endif

/// A ring_helper child whose stdout/stderr we capture.
class Proc {
public:
    explicit Proc(std::vector<std::string> args) {
        int fds[2];
        EXPECT_EQ(::pipe2(fds, O_CLOEXEC), 0);
        pid_ = ::fork();
        if (pid_ == 0) {
            ::dup2(fds[1], STDOUT_FILENO);
            ::dup2(fds[1], STDERR_FILENO);
            std::vector<char*> argv;
            static std::string helper = RING_HELPER;
            argv.push_back(helper.data());
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(helper.c_str(), argv.data());
            ::_exit(127);
        }
        ::close(fds[1]);
        fd_ = fds[0];
        ::fcntl(fd_, F_SETFL, O_NONBLOCK);
    }
    Proc(const Proc&) = delete;
    ~Proc() {
        if (running()) {
            kill9();
            (void)wait(5s);
        }
        if (fd_ >= 0) ::close(fd_);
    }
    pid_t pid() const { return pid_; }
    bool running() const { return pid_ > 0 && !status_; }
    void kill9() {
        if (running()) ::kill(pid_, SIGKILL);
    }
    /// Waits for a line of output that starts with `start`.
    std::optional<std::string> expect_line(const std::string& start,
                                           std::chrono::milliseconds timeout) {
        auto deadline = Clock::now() + timeout;
        for (;;) {
            size_t at = 0;
            while (true) {
                size_t nl = out_.find('\n', at);
                if (nl == std::string::npos) break;
                std::string l = out_.substr(at, nl - at);
                if (l.rfind(start, 0) == 0 && seen_.insert(l + std::to_string(at)).second)
                    return l;
                at = nl + 1;
            }
            if (Clock::now() >= deadline) return std::nullopt;
            pollfd p{fd_, POLLIN, 0};
            ::poll(&p, 1, 10);
            drain();
        }
    }
    /// Exit code, or 128 + signal; nullopt (and the child is killed) after `timeout`.
    std::optional<int> wait(std::chrono::milliseconds timeout) {
        auto deadline = Clock::now() + timeout;
        while (!status_) {
            drain();
            int st = 0;
            pid_t r = ::waitpid(pid_, &st, WNOHANG);
            if (r == pid_) {
                status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
                break;
            }
            if (Clock::now() >= deadline) {
                ::kill(pid_, SIGKILL);
                ::waitpid(pid_, &st, 0);
                status_ = -1;
                return std::nullopt;
            }
            std::this_thread::sleep_for(2ms);
        }
        drain();
        return *status_;
    }
    /// Exit code if the child has ended, without waiting or killing it.
    std::optional<int> poll_exit() {
        drain();
        if (status_) return status_;
        int st = 0;
        if (::waitpid(pid_, &st, WNOHANG) == pid_)
            status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return status_;
    }
    const std::string& output() {
        drain();
        return out_;
    }
    /// The last output line that starts with `start` (after the process ended).
    std::string result(const std::string& start) {
        drain();
        std::string found;
        size_t at = 0;
        for (size_t nl; (nl = out_.find('\n', at)) != std::string::npos; at = nl + 1) {
            std::string l = out_.substr(at, nl - at);
            if (l.rfind(start, 0) == 0) found = l;
        }
        return found;
    }

private:
    void drain() {
        char buf[4096];
        ssize_t n;
        while ((n = ::read(fd_, buf, sizeof(buf))) > 0) out_.append(buf, n);
    }
    pid_t pid_ = -1;
    int fd_ = -1;
    std::optional<int> status_;
    std::string out_;
    std::set<std::string> seen_;
};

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
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        prefix_ = fmt::format("mp{}_{}", ::getpid(), info->name());
    }
    void TearDown() override {
        for (const auto& t : topics_) (void)remove_segment(prefix_, t);
    }
    void create(const std::string& topic, size_t slot_size, uint32_t slots) {
        topics_.push_back(topic);
        auto r = create_segment(prefix_, TopicSpec{topic, type_id<msgs::Blob>(), slot_size, slots});
        ASSERT_TRUE(r.ok()) << r.error().message;
    }
    std::vector<std::string> args(std::initializer_list<std::string> a) {
        std::vector<std::string> v(a);
        v.insert(v.begin() + 1, prefix_);
        return v;
    }
    std::string prefix_;
    std::vector<std::string> topics_;
};

TEST_F(RingMp, TornFramesAreNeverDeliveredAcrossProcesses) {
    create("torn/frames", 65536, 6);  // 3 readers, the zero-copy ones may hold 2 pins at a swap
    std::vector<std::unique_ptr<Proc>> readers;
    for (const char* how : {"live", "live", "copy"}) {
        readers.push_back(std::make_unique<Proc>(
            args({"read", "torn/frames", how, "29999", "10000", "--double-check"})));
        ASSERT_TRUE(readers.back()->expect_line("ready", 5s)) << readers.back()->output();
    }
    Proc writer(args({"write", "torn/frames", "30000", "1024", "65536"}));
    auto wrc = writer.wait(30s);
    ASSERT_TRUE(wrc.has_value()) << "writer hung: " << writer.output();
    EXPECT_EQ(*wrc, 0) << writer.output();
    WriteResult w = parse_write(writer.result("published"));
    EXPECT_EQ(w.published, 30000);
    EXPECT_EQ(w.drops, 0);
    for (auto& r : readers) {
        auto rc = r->wait(10s);
        ASSERT_TRUE(rc.has_value()) << r->output();
        EXPECT_EQ(*rc, 0) << r->output();  // reached the last frame, nothing bad
        ReadResult rr = parse_read(r->result("delivered"));
        EXPECT_EQ(rr.bad, 0) << r->output();
        EXPECT_EQ(rr.last, 29999);
        EXPECT_GT(rr.delivered, 0);
    }
}

TEST_F(RingMp, SigkilledReadersNeverStallTheWriter) {
    create("kill/readers", 4096, 8);
    Proc writer(args({"write", "kill/readers", std::to_string(kKillTestFrames), "512", "4096"}));
    ASSERT_TRUE(writer.expect_line("ready", 5s));
    std::mt19937 rng(12345);
    int killed = 0;
    const auto deadline = Clock::now() + 40s;
    std::vector<std::unique_ptr<Proc>> alive;
    while (!writer.poll_exit() && Clock::now() < deadline) {
        const char* kinds[] = {"live", "copy", "hold"};
        const char* kind = kinds[rng() % 3];
        if (std::string(kind) == "hold")
            alive.push_back(std::make_unique<Proc>(args({"hold", "kill/readers"})));
        else
            alive.push_back(std::make_unique<Proc>(
                args({"read", "kill/readers", kind, "999999999", "2000", "--double-check"})));
        std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 25));
        // Kill the older one at a random point (in a wait, mid-verify, holding a pin).
        if (alive.size() >= 2) {
            alive.front()->kill9();
            (void)alive.front()->wait(5s);
            alive.erase(alive.begin());
            ++killed;
        }
        if (writer.poll_exit()) break;
    }
    auto rc = writer.wait(std::chrono::duration_cast<std::chrono::milliseconds>(
        std::max<Clock::duration>(deadline - Clock::now(), 1s)));
    ASSERT_TRUE(rc.has_value()) << "writer did not finish its count in time: " << writer.output();
    EXPECT_EQ(*rc, 0) << writer.output();
    WriteResult w = parse_write(writer.result("published"));
    EXPECT_EQ(w.published, kKillTestFrames);
    // Dead readers' pins were reclaimed: the writer never found the ring full.
    EXPECT_EQ(w.drops, 0) << writer.output();
    EXPECT_GT(killed, 3);
    std::printf("killed %d readers while the writer ran (%s)\n", killed, writer.result("published").c_str());
    for (auto& p : alive) p->kill9();
    alive.clear();
    // The ring is still healthy: the last frame is readable and intact.
    auto r = Reader::open(prefix_, "kill/readers", type_id<msgs::Blob>());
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
    Proc reader(args({"read", "kill/writer", "live", "999999", "2000", "--double-check"}));
    ASSERT_TRUE(reader.expect_line("ready", 5s));
    Proc writer(args({"write", "kill/writer", "100", "200000", "1048576", "--die-mid-frame", "50"}));
    auto wrc = writer.wait(20s);
    ASSERT_TRUE(wrc.has_value());
    EXPECT_EQ(*wrc, 128 + SIGKILL) << writer.output();
    auto rrc = reader.wait(20s);
    ASSERT_TRUE(rrc.has_value());
    ReadResult rr = parse_read(reader.result("delivered"));
    EXPECT_EQ(rr.bad, 0) << reader.output();
    EXPECT_EQ(rr.last, 49) << reader.output();  // frame 50 was half-written, never delivered

    auto r = Reader::open(prefix_, "kill/writer", type_id<msgs::Blob>());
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
    Proc again(args({"write", "kill/writer", "20", "1000", "200000", "--start", "50"}));
    ASSERT_EQ(again.wait(20s).value_or(-1), 0) << again.output();
    auto s = r->wait(1s);
    ASSERT_TRUE(s.has_value());
    uint64_t frame = 0;
    EXPECT_TRUE(testing::verify_frame(s->data(), &frame, nullptr));
    EXPECT_EQ(frame, 69u);
    EXPECT_EQ(s->seq(), 70u);
}

TEST_F(RingMp, WriterKilledAtRandomPointsNeverTearsAFrame) {
    create("kill/random", 1 << 20, 5);
    Proc r1(args({"read", "kill/random", "live", "999999999", "3000", "--double-check"}));
    Proc r2(args({"read", "kill/random", "copy", "999999999", "3000"}));
    ASSERT_TRUE(r1.expect_line("ready", 5s) && r2.expect_line("ready", 5s));
    std::mt19937 rng(777);
    for (int round = 0; round < 6; ++round) {
        Proc w(args({"write", "kill/random", "100000", "65536", "1048576", "--start",
                     std::to_string(round * 100000)}));
        ASSERT_TRUE(w.expect_line("ready", 5s)) << w.output();
        std::this_thread::sleep_for(std::chrono::milliseconds(5 + rng() % 40));
        w.kill9();
        ASSERT_TRUE(w.wait(5s).has_value());
    }
    auto a = r1.wait(20s), b = r2.wait(20s);
    ASSERT_TRUE(a && b);
    ReadResult ra = parse_read(r1.result("delivered")), rb = parse_read(r2.result("delivered"));
    EXPECT_EQ(ra.bad, 0) << r1.output();
    EXPECT_EQ(rb.bad, 0) << r2.output();
    EXPECT_GT(ra.delivered, 6);
    EXPECT_GT(rb.delivered, 6);
    EXPECT_GE(ra.last, 500000);  // it saw frames of the last writer
}

TEST_F(RingMp, TypeMismatchRefusedInAnotherProcess) {
    create("cam0/rgbd", 1024, 4);
    Proc reader(args({"read", "cam0/rgbd", "live", "1", "100", "--type", "mask"}));
    EXPECT_EQ(reader.wait(10s).value_or(-1), 2);
    EXPECT_NE(reader.output().find("error topic cam0/rgbd holds holo/Blob v1, reader expects "
                                   "holo/MaskFrame v1"),
              std::string::npos)
        << reader.output();
}

TEST_F(RingMp, StaleSegmentIsReclaimedLiveOneRefused) {
    topics_.push_back("stale");
    const TopicSpec spec{"stale", type_id<msgs::Blob>(), 1024, 4};
    {
        Proc launcher(args({"create", "stale", "1024", "4"}));  // creates, exits: stale
        ASSERT_EQ(launcher.wait(10s).value_or(-1), 0) << launcher.output();
    }
    {
        Proc w(args({"write", "stale", "3", "200", "200"}));
        ASSERT_EQ(w.wait(10s).value_or(-1), 0) << w.output();
    }
    ASSERT_EQ(topic_stats(prefix_, "stale")->published, 3u);
    auto r = create_segment(prefix_, spec);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(topic_stats(prefix_, "stale")->published, 0u);
    EXPECT_EQ(topic_stats(prefix_, "stale")->owner_pid, ::getpid());
    ASSERT_TRUE(remove_segment(prefix_, "stale").ok());

    Proc live(args({"create", "stale", "1024", "4", "--sleep"}));
    ASSERT_TRUE(live.expect_line("created", 10s)) << live.output();
    r = create_segment(prefix_, spec);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(fmt::format("owned by live launcher pid {}", live.pid())),
              std::string::npos)
        << r.error().message;
    // An orphaned writer keeps a dead launcher's segment from being reclaimed under it.
    Proc writer(args({"write", "stale", "1000000", "200", "200", "--rate-hz", "200"}));
    ASSERT_TRUE(writer.expect_line("ready", 10s)) << writer.output();
    live.kill9();
    ASSERT_TRUE(live.wait(5s).has_value());
    r = create_segment(prefix_, spec);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(fmt::format("writer pid {} still runs", writer.pid())),
              std::string::npos)
        << r.error().message;
    writer.kill9();
    ASSERT_TRUE(writer.wait(5s).has_value());
    r = create_segment(prefix_, spec);
    EXPECT_TRUE(r.ok()) << r.error().message;
}

TEST_F(RingMp, LockstepWriterWaitsForSlowReaderProcess) {
    create("lock/slow", 4096, 4);
    Proc reader(args({"read", "lock/slow", "lockstep", "199", "3000", "--delay-us", "1000"}));
    ASSERT_TRUE(reader.expect_line("ready", 5s));
    auto w = Writer::open(prefix_, "lock/slow", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    EXPECT_EQ(w->lockstep_readers(), 1u);
    for (uint64_t f = 0; f < 200; ++f) {
        auto slot = w->acquire();
        ASSERT_FALSE(slot.empty()) << "frame " << f;
        w->commit(testing::fill_frame(slot, f, 4096));
    }
    auto rc = reader.wait(20s);
    ASSERT_TRUE(rc.has_value());
    EXPECT_EQ(*rc, 0) << reader.output();  // every frame, in order (checked by the helper)
    ReadResult rr = parse_read(reader.result("delivered"));
    EXPECT_EQ(rr.delivered, 200);
    EXPECT_EQ(rr.missed, 0);
    EXPECT_EQ(rr.bad, 0);
}

TEST_F(RingMp, KilledLockstepReaderReleasesItsClaim) {
    create("lock/killed", 1024, 4);
    Proc staller(args({"stall", "lock/killed", "3"}));
    ASSERT_TRUE(staller.expect_line("ready", 5s));
    auto w = Writer::open(prefix_, "lock/killed", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    for (uint64_t f = 0; f < 3; ++f) {
        auto slot = w->acquire();
        ASSERT_FALSE(slot.empty());
        w->commit(testing::fill_frame(slot, f, 512));
    }
    ASSERT_TRUE(staller.expect_line("stalled", 5s));
    auto slot = w->acquire();
    ASSERT_FALSE(slot.empty());  // frame 2 was taken before the stall
    w->commit(testing::fill_frame(slot, 3, 512));
    EXPECT_TRUE(w->acquire(100ms).empty());  // frame 3 is owed to the stalled reader: wait
    EXPECT_EQ(w->lockstep_readers(), 1u);
    staller.kill9();
    ASSERT_TRUE(staller.wait(5s).has_value());
    EXPECT_FALSE(w->acquire(10s).empty());  // its claim went with it
    EXPECT_EQ(w->lockstep_readers(), 0u);
}

TEST_F(RingMp, LateJoinerAndRestartedReaderGetTheLatestFrame) {
    create("late/topic", 4096, 4);
    Proc w(args({"write", "late/topic", "10", "1000", "4000"}));
    ASSERT_EQ(w.wait(10s).value_or(-1), 0) << w.output();
    for (int start = 0; start < 2; ++start) {  // the second is a restarted reader
        Proc r(args({"read", "late/topic", "live", "9", "200"}));
        ASSERT_EQ(r.wait(10s).value_or(-1), 0) << r.output();
        ReadResult rr = parse_read(r.result("delivered"));
        EXPECT_EQ(rr.delivered, 1);
        EXPECT_EQ(rr.last, 9);
        EXPECT_EQ(rr.bad, 0);
    }
}

}  // namespace
}  // namespace holo::ring
