// Single-process tests of segments and rings (threads stand in for processes where it matters;
// the fork/exec tests with SIGKILL live in tests/ring).

#include "shared/ring/ring.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "msgs/camera.hpp"
#include "msgs/foreground.hpp"
#include "msgs/render.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/ring/layout.hpp"
#include "shared/ring/test_frames.hpp"

namespace holo::ring {
namespace {

using namespace std::chrono_literals;
using testing::fill_frame;
using testing::verify_frame;

// A pid that cannot exist (above the kernel's pid_max limit of 2^22).
constexpr int32_t kDeadPid = 0x7ffffff0;

class RingTest : public ::testing::Test {
protected:
    void SetUp() override {
        static int counter = 0;
        prefix_ = "ut" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    }
    void TearDown() override {
        for (const auto& t : topics_) (void)remove_segment(prefix_, t);
    }
    TopicSpec spec(std::string topic, size_t slot_size = 4096, uint32_t slots = 4,
                   TypeId type = type_id<msgs::Blob>()) {
        topics_.push_back(topic);
        return TopicSpec{std::move(topic), std::move(type), slot_size, slots};
    }
    void create(const TopicSpec& s) {
        auto r = create_segment(prefix_, s);
        ASSERT_TRUE(r.ok()) << r.error().message;
    }
    detail::Header* header(const std::string& topic) {
        auto seg = detail::attach(prefix_, topic, nullptr, "test");
        EXPECT_TRUE(seg.ok());
        maps_.push_back(std::move(seg->map));
        return reinterpret_cast<detail::Header*>(maps_.back().data());
    }
    std::string prefix_;
    std::vector<std::string> topics_;
    std::vector<shm::Mapping> maps_;
};

TEST_F(RingTest, SegmentNameMapsSlashesAndRejectsBadCharacters) {
    auto n = segment_name("run7", "cam0/rgbd");
    ASSERT_TRUE(n.ok());
    EXPECT_EQ(*n, "/holo.run7.cam0.rgbd");
    EXPECT_FALSE(segment_name("run.7", "cam0/rgbd").ok());
    EXPECT_FALSE(segment_name("run7", "cam0.rgbd").ok());
    EXPECT_FALSE(segment_name("run7", "/cam0").ok());
    EXPECT_FALSE(segment_name("run7", "cam0//rgbd").ok());
    EXPECT_FALSE(segment_name("", "cam0").ok());
    EXPECT_NE(segment_name("run7", "x y").error().message.find("' '"), std::string::npos);
}

TEST_F(RingTest, SpecLimitsAreChecked) {
    auto too_few = spec("a", 64, 2);
    auto r = create_segment(prefix_, too_few);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("slot_count must be in [3, 1024], got 2"), std::string::npos)
        << r.error().message;
    EXPECT_FALSE(create_segment(prefix_, spec("b", 0, 4)).ok());
    EXPECT_EQ(recommended_slot_count(1), 3u);
    EXPECT_EQ(recommended_slot_count(4, 2), 10u);
}

TEST_F(RingTest, PublishAndReceiveZeroCopyAndCopy) {
    auto s = spec("demo/blob", 8192, 4);
    create(s);
    auto w = Writer::open(prefix_, "demo/blob", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok()) << w.error().message;
    auto r = Reader::open(prefix_, "demo/blob", type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->latest().has_value());
    EXPECT_FALSE(r->wait(1ms).has_value());

    auto slot = w->acquire();
    ASSERT_EQ(slot.size(), 8192u);
    size_t n = fill_frame(slot, 41, 5000);
    EXPECT_EQ(w->commit(n), 1u);

    auto got = r->wait(100ms);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->size(), 5000u);
    EXPECT_EQ(got->seq(), 1u);
    EXPECT_GT(got->publish_ns(), 0);
    uint64_t frame = 0;
    std::string why;
    EXPECT_TRUE(verify_frame(got->data(), &frame, &why)) << why;
    EXPECT_EQ(frame, 41u);
    got->release();

    std::vector<std::byte> buf(3000);
    fill_frame(buf, 42, buf.size());
    ASSERT_TRUE(w->publish(buf.data(), buf.size()));
    std::vector<std::byte> out;
    auto info = r->wait_copy(out, 100ms);
    ASSERT_TRUE(info.has_value());
    EXPECT_EQ(info->seq, 2u);
    EXPECT_EQ(out, buf);
    EXPECT_EQ(r->delivered(), 2u);
    EXPECT_EQ(r->missed(), 0u);

    std::vector<std::byte> big(9000);
    EXPECT_FALSE(w->publish(big.data(), big.size()));
    EXPECT_EQ(w->drops(), 1u);
}

TEST_F(RingTest, TypeMismatchRefusalNamesBothSides) {
    create(spec("cam0/rgbd", 4096, 4, type_id<msgs::RgbdFrame>()));
    auto r = Reader::open(prefix_, "cam0/rgbd", type_id<msgs::MaskFrame>());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message,
              "topic cam0/rgbd holds holo/RgbdFrame v1, reader expects holo/MaskFrame v1");
    auto w = Writer::open(prefix_, "cam0/rgbd", type_id<msgs::MaskFrame>());
    ASSERT_FALSE(w.ok());
    EXPECT_EQ(w.error().message,
              "topic cam0/rgbd holds holo/RgbdFrame v1, writer expects holo/MaskFrame v1");

    TypeId v2 = type_id<msgs::RgbdFrame>();
    v2.version = 2;
    r = Reader::open(prefix_, "cam0/rgbd", v2);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message,
              "topic cam0/rgbd holds holo/RgbdFrame v1, reader expects holo/RgbdFrame v2");

    TypeId rehashed = type_id<msgs::RgbdFrame>();
    rehashed.hash ^= 1;
    r = Reader::open(prefix_, "cam0/rgbd", rehashed);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("holds holo/RgbdFrame v1 (layout hash 0x"), std::string::npos)
        << r.error().message;
    EXPECT_NE(r.error().message.find("reader expects holo/RgbdFrame v1 (layout hash 0x"),
              std::string::npos);
}

TEST_F(RingTest, LayoutVersionMismatchIsRefused) {
    create(spec("a/b"));
    header("a/b")->layout_version = kLayoutVersion + 1;
    auto r = Reader::open(prefix_, "a/b", type_id<msgs::Blob>());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(fmt::format("has ring layout v{}, this reader speaks v{}",
                                                 kLayoutVersion + 1, kLayoutVersion)),
              std::string::npos)
        << r.error().message;
}

TEST_F(RingTest, CorruptHeaderIsRefused) {
    create(spec("corrupt"));
    detail::Header* h = header("corrupt");
    h->slot_count = 1000;  // would index past the mapping
    auto r = Reader::open(prefix_, "corrupt", type_id<msgs::Blob>());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("corrupt header: stride"), std::string::npos) << r.error().message;
    h->slot_count = 4;
    h->magic.store(0);
    r = Reader::open(prefix_, "corrupt", type_id<msgs::Blob>());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("is not an initialised ring: magic 0x0000000000000000"), std::string::npos)
        << r.error().message;
}

TEST_F(RingTest, MissingSegmentIsAnError) {
    auto r = Reader::open(prefix_, "nobody/here", type_id<msgs::Blob>());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("no ring segment /holo." + prefix_ + ".nobody.here"),
              std::string::npos)
        << r.error().message;
}

TEST_F(RingTest, CreateIsIdempotentForItsOwnerOnly) {
    auto s = spec("x", 1024, 4);
    create(s);
    EXPECT_TRUE(create_segment(prefix_, s).ok());
    auto other = s;
    other.slot_count = 5;
    auto r = create_segment(prefix_, other);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("created topic x already"), std::string::npos);
}

TEST_F(RingTest, StaleSegmentOfDeadOwnerIsReclaimed) {
    auto s = spec("stale/topic", 1024, 4);
    create(s);
    {
        auto w = Writer::open(prefix_, "stale/topic", s.type);
        ASSERT_TRUE(w.ok());
        ASSERT_TRUE(w->publish("abc", 3));
    }
    detail::Header* h = header("stale/topic");
    h->owner = detail::pack_owner(shm::ProcessId{kDeadPid, 0});
    EXPECT_EQ(topic_stats(prefix_, "stale/topic")->published, 1u);
    auto r = create_segment(prefix_, s);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto st = topic_stats(prefix_, "stale/topic");
    ASSERT_TRUE(st.ok());
    EXPECT_EQ(st->published, 0u);  // a fresh segment
    EXPECT_EQ(st->owner_pid, ::getpid());
}

TEST_F(RingTest, SegmentOfLiveOwnerIsRefused) {
    auto s = spec("live/topic", 1024, 4);
    create(s);
    detail::Header* h = header("live/topic");
    h->owner = detail::pack_owner(shm::ProcessId{::getppid(), shm::start_ticks(::getppid())});
    auto r = create_segment(prefix_, s);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(fmt::format("owned by live launcher pid {}", ::getppid())),
              std::string::npos)
        << r.error().message;
}

TEST_F(RingTest, SecondWriterRefusedDeadWriterTakenOver) {
    create(spec("w"));
    auto w1 = Writer::open(prefix_, "w", type_id<msgs::Blob>());
    ASSERT_TRUE(w1.ok());
    auto w2 = Writer::open(prefix_, "w", type_id<msgs::Blob>());
    ASSERT_FALSE(w2.ok());
    EXPECT_NE(w2.error().message.find("already has a live writer"), std::string::npos);
    ASSERT_TRUE(w1->publish("hello", 5));
    // Pretend w1's process died mid-frame: a slot marked kWriting and a dead writer pid.
    auto slot = w1->acquire();
    ASSERT_FALSE(slot.empty());
    detail::Header* h = header("w");
    h->writer.store(detail::pack_owner(shm::ProcessId{kDeadPid, 0}));
    auto w3 = Writer::open(prefix_, "w", type_id<msgs::Blob>());
    ASSERT_TRUE(w3.ok()) << w3.error().message;
    ASSERT_TRUE(w3->publish("again", 5));
    EXPECT_EQ(w3->published(), 2u);  // the counter continues
    auto r = Reader::open(prefix_, "w", type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok());
    auto s = r->latest();
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->seq(), 2u);
    EXPECT_EQ(std::memcmp(s->data().data(), "again", 5), 0);
}

TEST_F(RingTest, LateJoinerGetsLatestAtOnceAndNewestWins) {
    create(spec("late", 4096, 4));
    auto w = Writer::open(prefix_, "late", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    for (uint64_t i = 0; i < 3; ++i) ASSERT_TRUE(w->publish(&i, sizeof(i)));
    auto r = Reader::open(prefix_, "late", type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok());
    auto s = r->wait(0ns);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->seq(), 3u);
    s->release();
    EXPECT_FALSE(r->wait(1ms).has_value());
    EXPECT_EQ(r->latest()->seq(), 3u);  // latest() re-delivers
    for (uint64_t i = 3; i < 8; ++i) ASSERT_TRUE(w->publish(&i, sizeof(i)));
    s = r->wait(10ms);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->seq(), 8u);
    uint64_t v = 0;
    std::memcpy(&v, s->data().data(), 8);
    EXPECT_EQ(v, 7u);
    EXPECT_EQ(r->missed(), 4u);
    EXPECT_EQ(r->delivered(), 2u);
}

TEST_F(RingTest, PinnedSampleIsNeverOverwritten) {
    create(spec("pin", 4096, 4));
    auto w = Writer::open(prefix_, "pin", type_id<msgs::Blob>());
    auto r = Reader::open(prefix_, "pin", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok() && r.ok());
    fill_frame(w->acquire(), 0, 4096);
    w->commit(4096);
    auto held = r->wait(10ms);
    ASSERT_TRUE(held.has_value());
    for (uint64_t f = 1; f < 200; ++f) {
        auto slot = w->acquire();
        ASSERT_FALSE(slot.empty());
        EXPECT_NE(slot.data(), held->data().data());
        w->commit(fill_frame(slot, f, 4096));
    }
    uint64_t frame = 99;
    std::string why;
    EXPECT_TRUE(verify_frame(held->data(), &frame, &why)) << why;
    EXPECT_EQ(frame, 0u);
    EXPECT_EQ(w->drops(), 0u);
}

TEST_F(RingTest, BrokenSlotRuleDropsInsteadOfBlocking) {
    create(spec("tight", 256, 3));
    auto w = Writer::open(prefix_, "tight", type_id<msgs::Blob>());
    auto r = Reader::open(prefix_, "tight", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok() && r.ok());
    ASSERT_TRUE(w->publish("1", 1));
    auto a = r->wait(1ms);
    ASSERT_TRUE(w->publish("2", 1));
    auto b = r->wait(1ms);
    ASSERT_TRUE(a && b);
    ASSERT_TRUE(w->publish("3", 1));   // the only slot neither pinned nor latest
    EXPECT_FALSE(w->publish("4", 1));  // 2 pinned + latest: nothing free, and no blocking
    EXPECT_EQ(w->drops(), 1u);
    a->release();
    EXPECT_TRUE(w->publish("5", 1));
    EXPECT_EQ(topic_stats(prefix_, "tight")->writer_drops, 1u);
}

TEST_F(RingTest, DeadReadersPinIsReclaimed) {
    create(spec("deadpin", 256, 3));
    auto w = Writer::open(prefix_, "deadpin", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->publish("1", 1));
    // A reader entry of a dead process that pins the one slot the writer could use.
    detail::Header* h = header("deadpin");
    uint32_t latest = detail::latest_slot(h->latest.load());
    uint32_t other = (latest + 1) % 3, third = (latest + 2) % 3;
    h->readers[5].owner.store(detail::pack_owner(shm::ProcessId{kDeadPid, 0}));
    h->readers[5].pins[0].store(other + 1);
    h->readers[5].pins[1].store(third + 1);
    h->readers[5].active.store(1);
    h->reader_high.store(6);
    EXPECT_TRUE(w->publish("2", 1));  // swept: the dead reader's pins went away
    EXPECT_EQ(h->readers[5].owner.load(), 0u);
    EXPECT_EQ(w->drops(), 0u);
}

TEST_F(RingTest, AbandonedAcquireLeavesNoFrame) {
    create(spec("abandon"));
    {
        auto w = Writer::open(prefix_, "abandon", type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok());
        auto slot = w->acquire();
        std::memset(slot.data(), 0xAB, slot.size());
    }
    auto r = Reader::open(prefix_, "abandon", type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->latest().has_value());
    auto w = Writer::open(prefix_, "abandon", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok()) << w.error().message;
}

TEST_F(RingTest, WaitWakesOnPublishFromAnotherThread) {
    create(spec("wake"));
    auto w = Writer::open(prefix_, "wake", type_id<msgs::Blob>());
    auto r = Reader::open(prefix_, "wake", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok() && r.ok());
    std::thread t([&] {
        std::this_thread::sleep_for(20ms);
        w->publish("x", 1);
    });
    auto s = r->wait(5s);
    t.join();
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->seq(), 1u);
}

TEST_F(RingTest, ConcurrentThreadsNeverSeeTornFrames) {
    create(spec("torn", 16384, 5));  // readers + 2: the tightest legal ring
    auto w = Writer::open(prefix_, "torn", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    std::atomic<bool> done{false};
    std::atomic<uint64_t> bad{0}, good{0};
    std::vector<std::thread> readers;
    for (int k = 0; k < 3; ++k) {
        readers.emplace_back([&, k] {
            auto r = Reader::open(prefix_, "torn", type_id<msgs::Blob>());
            if (!r.ok()) {
                ++bad;
                return;
            }
            std::vector<std::byte> out;
            while (!done.load()) {
                uint64_t f = 0;
                if (k == 2) {
                    if (!r->wait_copy(out, 10ms)) continue;
                    if (verify_frame(out, &f, nullptr)) ++good; else ++bad;
                } else {
                    auto s = r->wait(10ms);
                    if (!s) continue;
                    // Hold the pin across a yield and verify twice: a writer that ignored pins
                    // would overwrite the slot in between.
                    bool intact = verify_frame(s->data(), &f, nullptr);
                    std::this_thread::yield();
                    uint64_t again = ~f;
                    intact = intact && verify_frame(s->data(), &again, nullptr) && again == f;
                    if (intact) ++good; else ++bad;
                }
            }
        });
    }
    for (uint64_t f = 0; f < 20000; ++f) {
        auto slot = w->acquire();
        ASSERT_FALSE(slot.empty());
        w->commit(fill_frame(slot, f, 1024 + (f * 37) % 15000));
    }
    done = true;
    for (auto& t : readers) t.join();
    EXPECT_EQ(bad.load(), 0u);
    EXPECT_GT(good.load(), 0u);
    EXPECT_EQ(w->drops(), 0u);
}

TEST_F(RingTest, LockstepReaderGetsEveryFrame) {
    create(spec("lock", 1024, 4));
    auto w = Writer::open(prefix_, "lock", type_id<msgs::Blob>());
    auto r = Reader::open(prefix_, "lock", type_id<msgs::Blob>(), Mode::kLockstep);
    ASSERT_TRUE(w.ok() && r.ok());
    EXPECT_EQ(w->lockstep_readers(), 1u);
    constexpr uint64_t kFrames = 300;
    std::vector<uint64_t> seen;
    std::thread t([&] {
        while (seen.size() < kFrames) {
            auto s = r->wait(2s);
            if (!s) break;
            uint64_t v;
            std::memcpy(&v, s->data().data(), 8);
            seen.push_back(v);
            if (seen.size() % 50 == 0) std::this_thread::sleep_for(2ms);  // a slow step
        }
    });
    for (uint64_t i = 0; i < kFrames; ++i) ASSERT_TRUE(w->publish(&i, 8)) << i;
    t.join();
    ASSERT_EQ(seen.size(), kFrames);
    for (uint64_t i = 0; i < kFrames; ++i) EXPECT_EQ(seen[i], i);
    EXPECT_EQ(r->missed(), 0u);
}

TEST_F(RingTest, LockstepWriterWaitsTimesOutAndStops) {
    create(spec("lockwait", 1024, 4));
    auto w = Writer::open(prefix_, "lockwait", type_id<msgs::Blob>());
    auto r = Reader::open(prefix_, "lockwait", type_id<msgs::Blob>(), Mode::kLockstep);
    ASSERT_TRUE(w.ok() && r.ok());
    ASSERT_TRUE(w->publish("1", 1));          // nothing owed yet
    EXPECT_TRUE(w->acquire(30ms).empty());    // frame 1 not taken
    auto s = r->wait(10ms);
    ASSERT_TRUE(s.has_value());
    EXPECT_FALSE(w->acquire(30ms).empty());   // taken (still pinned: the writer uses another slot)
    w->commit(1);
    // A live reader never holds the writer back; only the lockstep one does.
    auto live = Reader::open(prefix_, "lockwait", type_id<msgs::Blob>());
    ASSERT_TRUE(live.ok());
    std::thread stopper([&] {
        std::this_thread::sleep_for(20ms);
        w->request_stop();
    });
    auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(w->acquire(std::chrono::seconds(20)).empty());  // stop ends the wait
    stopper.join();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

TEST_F(RingTest, DetachingLockstepReaderReleasesTheWriter) {
    create(spec("lockgone", 1024, 4));
    auto w = Writer::open(prefix_, "lockgone", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    auto r = std::make_unique<Reader>(
        std::move(Reader::open(prefix_, "lockgone", type_id<msgs::Blob>(), Mode::kLockstep).value()));
    ASSERT_TRUE(w->publish("1", 1));
    std::thread t([&] {
        std::this_thread::sleep_for(20ms);
        r.reset();
    });
    EXPECT_FALSE(w->acquire(std::chrono::seconds(20)).empty());
    t.join();
    EXPECT_EQ(w->lockstep_readers(), 0u);
}

TEST_F(RingTest, SampleOutlivingItsReaderStaysValid) {
    create(spec("outlive", 4096, 4));
    auto w = Writer::open(prefix_, "outlive", type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok());
    w->commit(fill_frame(w->acquire(), 5, 4096));
    auto r = std::make_unique<Reader>(
        std::move(Reader::open(prefix_, "outlive", type_id<msgs::Blob>(), Mode::kLockstep).value()));
    auto s = r->latest();
    ASSERT_TRUE(s.has_value());
    r.reset();
    EXPECT_EQ(topic_stats(prefix_, "outlive")->readers_attached, 0u);
    for (uint64_t f = 6; f < 20; ++f) {  // no lockstep claim left; the held slot is skipped
        auto slot = w->acquire(10ms);
        ASSERT_FALSE(slot.empty());
        w->commit(fill_frame(slot, f, 4096));
    }
    uint64_t frame = 0;
    EXPECT_TRUE(verify_frame(s->data(), &frame, nullptr));
    EXPECT_EQ(frame, 5u);
    s->release();
}

TEST_F(RingTest, TypedWrappersCarryTheStruct) {
    create(spec("typed/eye", 256, 4, type_id<msgs::EyePosition>()));
    auto w = TypedWriter<msgs::EyePosition>::open(prefix_, "typed/eye");
    ASSERT_TRUE(w.ok()) << w.error().message;
    auto r = TypedReader<msgs::EyePosition>::open(prefix_, "typed/eye");
    ASSERT_TRUE(r.ok()) << r.error().message;
    msgs::EyePosition* m = w->acquire();
    ASSERT_NE(m, nullptr);
    m->header.seq = 12;
    m->position_world[1] = 1.5f;
    w->commit();
    auto s = r->wait(10ms);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->msg().header.seq, 12u);
    EXPECT_FLOAT_EQ((*s)->position_world[1], 1.5f);
    auto wrong = TypedReader<msgs::Blob>::open(prefix_, "typed/eye");
    EXPECT_FALSE(wrong.ok());
}

TEST_F(RingTest, StatsAndListing) {
    create(spec("st/a", 512, 4));
    create(spec("st/b", 512, 5));
    auto w = Writer::open(prefix_, "st/a", type_id<msgs::Blob>());
    auto r1 = Reader::open(prefix_, "st/a", type_id<msgs::Blob>());
    auto r2 = Reader::open(prefix_, "st/a", type_id<msgs::Blob>(), Mode::kLockstep);
    ASSERT_TRUE(w.ok() && r1.ok() && r2.ok());
    ASSERT_TRUE(w->publish("abc", 3));
    ASSERT_TRUE(r1->wait(1ms));
    auto st = topic_stats(prefix_, "st/a");
    ASSERT_TRUE(st.ok());
    EXPECT_EQ(st->topic, "st/a");
    EXPECT_EQ(st->type, type_id<msgs::Blob>());
    EXPECT_EQ(st->published, 1u);
    EXPECT_EQ(st->readers_attached, 2u);
    EXPECT_EQ(st->lockstep_readers, 1u);
    EXPECT_EQ(st->delivered, 1u);
    EXPECT_EQ(st->writer_pid, ::getpid());
    EXPECT_TRUE(st->writer_alive);
    EXPECT_GT(st->last_publish_ns, 0);
    auto all = list_topics(prefix_);
    ASSERT_TRUE(all.ok());
    ASSERT_EQ(all->size(), 2u);
    EXPECT_EQ((*all)[0].topic, "st/a");
    EXPECT_EQ((*all)[1].topic, "st/b");
    EXPECT_EQ((*all)[1].slot_count, 5u);
}

TEST_F(RingTest, SpaceCheck) {
    auto free = shm_free_bytes();
    ASSERT_TRUE(free.ok());
    EXPECT_GT(*free, 0u);
    std::vector<TopicSpec> ok_specs{TopicSpec{"a", type_id<msgs::Blob>(), 1024, 4}};
    EXPECT_TRUE(check_shm_space(ok_specs).ok());
    std::vector<TopicSpec> huge{TopicSpec{"a", type_id<msgs::Blob>(), size_t{1} << 30, 1024}};
    auto r = check_shm_space(huge);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("MiB free"), std::string::npos);
    EXPECT_GE(segment_bytes(ok_specs[0]), 4u * 1024u);
}

TEST_F(RingTest, RemoveSegment) {
    create(spec("gone"));
    EXPECT_TRUE(remove_segment(prefix_, "gone").ok());
    EXPECT_TRUE(remove_segment(prefix_, "gone").ok());
    EXPECT_FALSE(Reader::open(prefix_, "gone", type_id<msgs::Blob>()).ok());
}

}  // namespace
}  // namespace holo::ring
