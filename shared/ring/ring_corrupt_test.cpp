// Corrupt segments and writer hand-over: every header field a reader relies on is overwritten,
// before attach (Reader::open must refuse, naming the field) and under an attached reader (wait()
// must return by its deadline with a Fault naming the field, and deliver again once a writer
// rewrites what it can). Also: the capture seq a respawned writer continues (continue_seq), the
// publish counter a writer takes over, and the mode of segments.
//
// Each case prints one line, "corrupt-ring | <when> | <field> | <outcome> | <ms>", the rows of
// the table in docs/reliability.md ("Rings and bags").

#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/ring/layout.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"

namespace holo::ring {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using detail::Header;
using testing::fill_frame;

constexpr int32_t kDeadPid = 0x7ffffff0;
constexpr auto kWait = 200ms;      // the deadline given to each wait()
constexpr auto kSlack = 300ms;     // what a loaded 2-core machine may add to it
constexpr size_t kSlot = 4096;
constexpr uint32_t kSlots = 4;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void row(const char* when, const std::string& field, const std::string& outcome, double ms) {
    std::printf("corrupt-ring | %s | %s | %s | %.1f\n", when, field.c_str(), outcome.c_str(), ms);
}

class RingCorrupt : public ::testing::Test {
protected:
    void SetUp() override {
        static int counter = 0;
        prefix_ = "rc" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    }
    void TearDown() override {
        for (const auto& t : topics_) (void)remove_segment(prefix_, t);
    }
    std::string create(const std::string& topic) {
        topics_.push_back(topic);
        auto r = create_segment(prefix_, TopicSpec{topic, type_id<msgs::Blob>(), kSlot, kSlots});
        EXPECT_TRUE(r.ok()) << r.error().message;
        return topic;
    }
    /// The segment's header through a mapping of the test's own (kept until the test ends).
    Header* header(const std::string& topic) {
        auto name = segment_name(prefix_, topic);
        auto m = shm::Mapping::open(*name);
        EXPECT_TRUE(m.ok());
        maps_.push_back(std::move(m).value());
        return reinterpret_cast<Header*>(maps_.back().data());
    }
    detail::SlotMeta* meta(Header* h) {
        return reinterpret_cast<detail::SlotMeta*>(reinterpret_cast<std::byte*>(h) + h->meta_offset);
    }
    static void publish(Writer& w, uint64_t frame) {
        auto slot = w.acquire();
        ASSERT_FALSE(slot.empty());
        w.commit(fill_frame(slot, frame, 512));
    }
    std::string prefix_;
    std::vector<std::string> topics_;
    std::vector<shm::Mapping> maps_;
};

struct Overwrite {
    std::string field;
    std::function<void(Header*)> apply;
    std::string expect;  ///< a part of the error message
};

// ---------------------------------------------------------------------------------------------
TEST_F(RingCorrupt, EveryHeaderFieldIsCheckedAtAttach) {
    const std::vector<Overwrite> cases = {
        {"magic", [](Header* h) { h->magic.store(0x1234); },
         "is not an initialised ring: magic 0x0000000000001234 (expected 0x474e49524f4c4f48)"},
        {"layout_version", [](Header* h) { h->layout_version = 99; }, "has ring layout v99"},
        {"header_bytes", [](Header* h) { h->header_bytes = 7; }, "corrupt header: header_bytes 7"},
        {"slot_count = 0", [](Header* h) { h->slot_count = 0; }, "corrupt header: slot_count 0 (expected 3..1024)"},
        {"slot_count = 2^31", [](Header* h) { h->slot_count = 1u << 31; }, "corrupt header: slot_count 2147483648"},
        {"slot_count = 5 (past the mapping)", [](Header* h) { h->slot_count = 5; }, "corrupt header: stride"},
        {"slot_size = 0", [](Header* h) { h->slot_size = 0; }, "corrupt header: slot_size 0 (expected 1.."},
        {"slot_size = 2^40", [](Header* h) { h->slot_size = uint64_t{1} << 40; }, "corrupt header: slot_size 1099511627776"},
        {"slot_size = 8192 (past the mapping)", [](Header* h) { h->slot_size = 8192; }, "corrupt header: stride"},
        {"slot_stride", [](Header* h) { h->slot_stride = 64; }, "corrupt header: stride 64"},
        {"meta_offset", [](Header* h) { h->meta_offset = ~uint64_t{0}; }, "meta at 18446744073709551615"},
        {"data_offset", [](Header* h) { h->data_offset = 1u << 20; }, "data at 1048576"},
        {"total_bytes", [](Header* h) { h->total_bytes = 1u << 30; }, "total 1073741824 bytes"},
        {"topic", [](Header* h) { std::memcpy(h->topic, "evil", 5); }, "corrupt header: topic 'evil'"},
        {"type_name", [](Header* h) { std::memcpy(h->type_name, "holo/Evil", 10); }, "holds holo/Evil v"},
        {"type_version", [](Header* h) { h->type_version = 77; }, " v77"},
        {"type_hash", [](Header* h) { h->type_hash ^= 1; }, "layout hash"},
    };
    int i = 0;
    for (const auto& c : cases) {
        const std::string topic = create("attach/f" + std::to_string(i++));
        c.apply(header(topic));
        const auto t0 = Clock::now();
        auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>());
        const double ms = ms_since(t0);
        ASSERT_FALSE(r.ok()) << c.field << ": a corrupt header was accepted";
        const std::string& msg = r.error().message;
        EXPECT_NE(msg.find(c.expect), std::string::npos) << c.field << ": " << msg;
        EXPECT_NE(msg.find(topic), std::string::npos) << c.field << ": the topic is not named: " << msg;
        EXPECT_LT(ms, 1000.0) << c.field;
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        EXPECT_FALSE(w.ok()) << c.field << ": a writer attached to a corrupt header";
        if (c.field.rfind("type_", 0) != 0) {  // a monitor expects no type; it checks the rest
            auto st = topic_stats(prefix_, topic);
            EXPECT_FALSE(st.ok()) << c.field << ": topic_stats read a corrupt header";
        }
        row("open", c.field, "refused: " + msg, ms);
    }
}

TEST_F(RingCorrupt, ListingNamesTheCorruptSegment) {
    create("list/good");
    const std::string bad = create("list/bad");
    header(bad)->slot_count = 0;
    auto quiet = list_topics(prefix_);
    ASSERT_TRUE(quiet.ok());
    ASSERT_EQ(quiet->size(), 1u);
    EXPECT_EQ((*quiet)[0].topic, "list/good");
    auto all = list_topics(prefix_, true);
    ASSERT_TRUE(all.ok());
    ASSERT_EQ(all->size(), 2u);
    EXPECT_EQ((*all)[0].topic, "list/bad");
    EXPECT_NE((*all)[0].problem.find("slot_count 0"), std::string::npos) << (*all)[0].problem;
    EXPECT_TRUE((*all)[1].problem.empty());
}

// ---------------------------------------------------------------------------------------------
// Under an attached reader: what it meets on its next take, and whether a commit heals it.
struct Live {
    std::string field;
    std::function<void(Header*, detail::SlotMeta*, uint32_t latest_slot)> apply;
    FaultKind kind;
    std::string expect;
    bool heals;  ///< the writer's next commit rewrites it: the reader delivers again
};

TEST_F(RingCorrupt, EveryFieldUnderAnAttachedReaderFailsByTheDeadline) {
    const std::vector<Live> cases = {
        {"magic", [](Header* h, auto*, uint32_t) { h->magic.store(0); }, FaultKind::kHeader,
         "corrupt header: magic 0x0000000000000000", false},
        {"layout_version", [](Header* h, auto*, uint32_t) { h->layout_version = 1; }, FaultKind::kHeader,
         "corrupt header: layout_version 1 (expected 2)", false},
        {"header_bytes", [](Header* h, auto*, uint32_t) { h->header_bytes = 0; }, FaultKind::kHeader,
         "corrupt header: header_bytes 0", false},
        {"slot_count", [](Header* h, auto*, uint32_t) { h->slot_count = 1u << 20; }, FaultKind::kHeader,
         "corrupt header: slot_count 1048576 (expected 4)", false},
        {"slot_size", [](Header* h, auto*, uint32_t) { h->slot_size = 1; }, FaultKind::kHeader,
         "corrupt header: slot_size 1 (expected 4096)", false},
        {"slot_stride", [](Header* h, auto*, uint32_t) { h->slot_stride = 1u << 30; }, FaultKind::kHeader,
         "corrupt header: slot_stride 1073741824", false},
        {"meta_offset", [](Header* h, auto*, uint32_t) { h->meta_offset = 3; }, FaultKind::kHeader,
         "corrupt header: meta_offset 3", false},
        {"data_offset", [](Header* h, auto*, uint32_t) { h->data_offset = 3; }, FaultKind::kHeader,
         "corrupt header: data_offset 3", false},
        {"total_bytes", [](Header* h, auto*, uint32_t) { h->total_bytes = 3; }, FaultKind::kHeader,
         "corrupt header: total_bytes 3", false},
        {"type_name", [](Header* h, auto*, uint32_t) { h->type_name[0] = 'X'; }, FaultKind::kHeader,
         "corrupt header: type_name 'Xolo/Blob'", false},
        {"type_version", [](Header* h, auto*, uint32_t) { h->type_version = 9; }, FaultKind::kHeader,
         "corrupt header: type_version 9", false},
        {"type_hash", [](Header* h, auto*, uint32_t) { h->type_hash = 0; }, FaultKind::kHeader,
         "corrupt header: type_hash 0x0000000000000000", false},
        {"latest: slot >= slot_count", [](Header* h, auto*, uint32_t) {
             h->latest.store(detail::pack_latest(h->published.load(), 70)); },
         FaultKind::kLatest, "corrupt latest: slot 70 (the ring has slots 0..3)", true},
        {"latest: slot 65535", [](Header* h, auto*, uint32_t) {
             h->latest.store(detail::pack_latest(h->published.load(), 65535)); },
         FaultKind::kLatest, "corrupt latest: slot 65535", true},
        {"latest: seq beyond published", [](Header* h, auto*, uint32_t s) {
             h->latest.store(detail::pack_latest(h->published.load() + 1000, s)); },
         FaultKind::kLatest, "beyond published", true},
        {"published (lowered)", [](Header* h, auto*, uint32_t) { h->published.store(0); },
         FaultKind::kLatest, "beyond published 0", true},
        {"slot seq", [](Header*, detail::SlotMeta* m, uint32_t s) { m[s].seq.store(12345); },
         FaultKind::kSlot, "seq 12345 (latest says", true},
        {"slot seq = writing", [](Header*, detail::SlotMeta* m, uint32_t s) { m[s].seq.store(detail::kWriting); },
         FaultKind::kSlot, "(latest says", true},
        {"slot size", [](Header*, detail::SlotMeta* m, uint32_t s) { m[s].size.store(uint64_t{1} << 40); },
         FaultKind::kSlot, "size 1099511627776 (slot size 4096)", true},
    };
    int i = 0;
    for (const auto& c : cases) {
        SCOPED_TRACE(c.field);
        const std::string topic = create("live/f" + std::to_string(i++));
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok() && r.ok());
        publish(*w, 1);
        ASSERT_TRUE(r->wait(1s).has_value());
        publish(*w, 2);  // a frame the reader has not taken: its next wait looks at it
        Header* h = header(topic);
        c.apply(h, meta(h), detail::latest_slot(h->latest.load()));
        const auto t0 = Clock::now();
        auto s = r->wait(kWait);
        const double ms = ms_since(t0);
        EXPECT_FALSE(s.has_value()) << "delivered from a corrupt segment";
        EXPECT_EQ(r->fault().kind, c.kind) << fault_kind_name(r->fault().kind) << ": " << r->fault().message;
        EXPECT_NE(r->fault().message.find(c.expect), std::string::npos) << r->fault().message;
        EXPECT_NE(r->fault().message.find(topic), std::string::npos) << r->fault().message;
        EXPECT_EQ(r->faults(), 1u);
        EXPECT_GE(ms, 150.0) << "returned before its deadline";
        const double limit_ms = std::chrono::duration<double, std::milli>(kWait + kSlack).count();
        EXPECT_LT(ms, limit_ms) << "outlived its deadline";
        // latest() does not block at all.
        const auto t1 = Clock::now();
        EXPECT_FALSE(r->latest().has_value());
        EXPECT_LT(ms_since(t1), 50.0);
        std::string outcome = fmt::format("{} fault: {}", fault_kind_name(r->fault().kind), r->fault().message);
        if (c.heals) {
            publish(*w, 3);
            auto again = r->wait(1s);
            ASSERT_TRUE(again.has_value()) << "the next commit did not heal it: " << r->fault().message;
            EXPECT_FALSE(r->fault());
            uint64_t frame = 0;
            EXPECT_TRUE(testing::verify_frame(again->data(), &frame, nullptr));
            EXPECT_EQ(frame, 3u);
            outcome += "; the next commit heals it";
        }
        row("attached", c.field, outcome, ms);
    }
}

TEST_F(RingCorrupt, ReaderTableOverwritesAreRepairedNotFatal) {
    const std::string topic = create("table");
    auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
    auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok() && r.ok());
    Header* h = header(topic);
    detail::ReaderEntry& e = h->readers[0];
    ASSERT_EQ(e.owner.load(), detail::pack_owner(shm::self()));

    // Pins: values this reader never stored would use up its kPinsPerReader (a HOLO_CHECK abort)
    // and name slots that do not exist.
    for (auto& p : e.pins) p.store(999);
    publish(*w, 1);
    auto t0 = Clock::now();
    auto s = r->wait(kWait);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(r->fault().kind, FaultKind::kReaderTable);
    EXPECT_NE(r->fault().message.find("pin 3 holds 999"), std::string::npos) << r->fault().message;
    row("attached", "reader pins = 999", "reader table fault, cleared: " + r->fault().message, ms_since(t0));
    s.reset();
    for (auto& p : e.pins) p.store(2);  // look like slots, but this reader did not pin them
    publish(*w, 2);
    t0 = Clock::now();
    s = r->wait(kWait);
    ASSERT_TRUE(s.has_value());
    EXPECT_NE(r->fault().message.find("holds 2 (this reader stored"), std::string::npos) << r->fault().message;
    row("attached", "reader pins = 2", "reader table fault, cleared: " + r->fault().message, ms_since(t0));
    s.reset();

    // Mode: a live reader marked lockstep would make the writer wait lockstep_timeout per frame.
    publish(*w, 3);
    e.mode.store(static_cast<uint32_t>(Mode::kLockstep));
    t0 = Clock::now();
    s = r->wait(kWait);
    ASSERT_TRUE(s.has_value());
    EXPECT_NE(r->fault().message.find("mode 1 (this reader is"), std::string::npos) << r->fault().message;
    EXPECT_EQ(e.mode.load(), static_cast<uint32_t>(Mode::kLive));
    EXPECT_EQ(w->lockstep_readers(), 0u);
    row("attached", "reader mode", "reader table fault, repaired: " + r->fault().message, ms_since(t0));
    s.reset();

    // Owner: a dead owner's entry is swept (and may be claimed by another reader); this one moves.
    e.owner.store(detail::pack_owner(shm::ProcessId{kDeadPid, 0}));
    publish(*w, 4);
    t0 = Clock::now();
    s = r->wait(kWait);
    ASSERT_TRUE(s.has_value());
    EXPECT_NE(r->fault().message.find("moved to entry"), std::string::npos) << r->fault().message;
    row("attached", "reader owner", "reader table fault, moved: " + r->fault().message, ms_since(t0));
    s.reset();

    // reader_high and the futex word are bounded or only compared: nothing to report.
    h->reader_high.store(~0u);
    h->futex_word.store(0xdeadbeef);
    publish(*w, 5);
    t0 = Clock::now();
    s = r->wait(kWait);
    ASSERT_TRUE(s.has_value());
    EXPECT_FALSE(r->fault()) << r->fault().message;
    row("attached", "reader_high = 2^32-1, futex_word", "delivered (bounded by kMaxReaders; a wake-up word only)",
        ms_since(t0));
}

TEST_F(RingCorrupt, WriterTakeOverContinuesFromTheRecordsThatAgree) {
    const std::string topic = create("takeover");
    {
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok());
        for (uint64_t f = 1; f <= 5; ++f) publish(*w, f);
    }
    Header* h = header(topic);
    auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>());
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->wait(1s)->seq(), 5u);

    // `published` lowered: `latest` and its slot still agree on 5, so seqs do not repeat.
    h->published.store(1);
    // A slot record far ahead of both: garbage, cleared rather than jumped to.
    const uint32_t latest = detail::latest_slot(h->latest.load());
    const uint32_t other = (latest + 1) % kSlots;
    meta(h)[other].seq.store(1'000'000);
    {
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok()) << w.error().message;
        EXPECT_EQ(w->published(), 5u);
        EXPECT_EQ(meta(h)[other].seq.load(), 0u);
        publish(*w, 6);
        EXPECT_EQ(w->published(), 6u);
    }
    auto s = r->wait(1s);
    ASSERT_TRUE(s.has_value()) << r->fault().message;
    EXPECT_EQ(s->seq(), 6u);
    EXPECT_EQ(r->missed(), 0u);
    s.reset();

    // `published` raised far ahead: the writer goes by what `latest` and its slot agree on (6),
    // so the readers see no jump (one would count a billion missed frames).
    h->published.store(1'000'000'000);
    {
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok()) << w.error().message;
        EXPECT_EQ(w->published(), 6u);
        publish(*w, 7);
    }
    s = r->wait(1s);
    ASSERT_TRUE(s.has_value()) << r->fault().message;
    EXPECT_EQ(s->seq(), 7u);
    EXPECT_EQ(r->missed(), 0u);
    s.reset();

    // A writer killed after its slot record, before `latest`: the slot's seq (latest + 1) counts.
    {
        const uint32_t now_latest = detail::latest_slot(h->latest.load());
        const uint32_t next = (now_latest + 1) % kSlots;
        meta(h)[next].seq.store(8);
        h->published.store(8);
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok()) << w.error().message;
        EXPECT_EQ(w->published(), 8u);
    }

    // Without an agreeing `latest`, a counter at the end of the 48-bit seq space cannot go on:
    // refused, naming it.
    h->latest.store(0);
    h->published.store(uint64_t{1} << 50);
    auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.error().message.find("corrupt header: published 1125899906842624"), std::string::npos)
        << w.error().message;
    EXPECT_EQ(h->writer.load(), 0u) << "the refused writer kept its claim";
}

TEST_F(RingCorrupt, RandomBytesOverwrittenNeverHangCrashOrTearAFrame) {
    // 3000 rounds: one random byte of the header, reader table or slot records overwritten with a
    // random value, then one publish and one wait. Identity bytes are put back after the round
    // (a header that stays corrupt only repeats the cases above); control words stay as the
    // round left them, for the next commit to rewrite. Every wait and acquire must return by its
    // deadline, and every frame delivered must be intact.
    const std::string topic = create("random");
    WriterOptions wopt;
    wopt.lockstep_timeout = 100ms;
    auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>(), wopt);
    auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>());
    ASSERT_TRUE(w.ok() && r.ok());
    Header* h = header(topic);
    auto* bytes = reinterpret_cast<unsigned char*>(h);
    const size_t identity_end = offsetof(Header, writer);
    const size_t region = h->data_offset;  // header, reader table, slot records
    std::mt19937_64 rng(20261223);
    uint64_t delivered = 0, faults = 0, timeouts = 0, drops = 0, frame = 0;
    double max_wait_ms = 0, max_acquire_ms = 0;
    for (int round = 0; round < 3000; ++round) {
        const size_t at = rng() % region;
        const unsigned char old = bytes[at];
        bytes[at] = static_cast<unsigned char>(rng());
        auto t0 = Clock::now();
        auto slot = w->acquire();
        max_acquire_ms = std::max(max_acquire_ms, ms_since(t0));
        if (slot.empty()) {
            ++drops;
        } else {
            w->commit(fill_frame(slot, ++frame, 512));
        }
        t0 = Clock::now();
        auto s = r->wait(20ms);
        max_wait_ms = std::max(max_wait_ms, ms_since(t0));
        if (s) {
            ++delivered;
            std::string why;
            ASSERT_TRUE(testing::verify_frame(s->data(), nullptr, &why)) << "round " << round << ": " << why;
        } else if (r->fault()) {
            ++faults;
        } else {
            ++timeouts;
        }
        if (at < identity_end) bytes[at] = old;
    }
    EXPECT_LT(max_wait_ms, 20.0 + 300.0);
    EXPECT_LT(max_acquire_ms, 100.0 + 300.0);
    EXPECT_GT(delivered, 1000u) << "the ring did not recover between rounds";
    // Healed: a clean round delivers.
    for (int i = 0; i < 3; ++i) publish(*w, ++frame);
    auto s = r->wait(1s);
    ASSERT_TRUE(s.has_value()) << r->fault().message;
    row("attached", "3000 random bytes of header, table and slot records",
        fmt::format("{} delivered intact, {} faults, {} timeouts, {} writer drops; longest wait {:.1f} ms "
                    "(deadline 20), longest acquire {:.1f} ms (lockstep timeout 100)",
                    delivered, faults, timeouts, drops, max_wait_ms, max_acquire_ms),
        max_wait_ms);
}

// ---------------------------------------------------------------------------------------------
// continue_seq: msgs::Header::seq across a writer that went away and came back.
void publish_seq(Writer& w, uint64_t header_seq) {
    auto slot = w.acquire();
    ASSERT_FALSE(slot.empty());
    msgs::Blob b{};
    b.header.seq = header_seq;
    std::memcpy(slot.data(), &b, sizeof b);
    w.commit(sizeof b);
}

uint64_t header_seq(const Sample& s) {
    msgs::Blob b;
    std::memcpy(&b, s.data().data(), sizeof b);
    return b.header.seq;
}

TEST_F(RingCorrupt, RespawnedWriterContinuesTheCaptureSeq) {
    const std::string topic = create("seq/cam");
    WriterOptions cont;
    cont.continue_seq = true;
    auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>(), Mode::kLockstep);
    ASSERT_TRUE(r.ok());
    std::vector<uint64_t> seen;
    auto take = [&] {
        auto s = r->wait(1s);
        ASSERT_TRUE(s.has_value());
        seen.push_back(header_seq(*s));
    };
    {
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>(), cont);
        ASSERT_TRUE(w.ok());
        for (uint64_t q = 0; q < 10; ++q) {
            publish_seq(*w, q);
            take();
        }
        EXPECT_EQ(w->seq_offset(), 0u);  // the first writer on a fresh ring starts where it likes
    }
    {   // A respawned driver counts from 0 again: continued after 9.
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>(), cont);
        ASSERT_TRUE(w.ok());
        EXPECT_EQ(w->last_header_seq(), 9u);
        for (uint64_t q = 0; q < 3; ++q) {
            publish_seq(*w, q);
            take();
        }
        EXPECT_EQ(w->seq_offset(), 10u);
    }
    {   // A filter passes its input's seq on: a first frame past the newest is kept as it is.
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>(), cont);
        ASSERT_TRUE(w.ok());
        publish_seq(*w, 40);
        take();
        EXPECT_EQ(w->seq_offset(), 0u);
    }
    {   // Without the option the bytes are the writer's own (bag replay is byte for byte).
        auto w = Writer::open(prefix_, topic, type_id<msgs::Blob>());
        ASSERT_TRUE(w.ok());
        publish_seq(*w, 0);
        take();
    }
    const std::vector<uint64_t> expect = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 40, 0};
    EXPECT_EQ(seen, expect);
    std::string got;
    for (uint64_t q : seen) got += std::to_string(q) + " ";
    row("reopen", "header.seq across 3 writer reopens", "seqs " + got, 0.0);
}

TEST_F(RingCorrupt, WriterTakingOverADeadOnesSegmentContinuesTheCaptureSeq) {
    const std::string topic = create("seq/killed");
    WriterOptions cont;
    cont.continue_seq = true;
    auto r = Reader::open(prefix_, topic, type_id<msgs::Blob>(), Mode::kLockstep);
    ASSERT_TRUE(r.ok());
    auto dead = Writer::open(prefix_, topic, type_id<msgs::Blob>(), cont);
    ASSERT_TRUE(dead.ok());
    for (uint64_t q = 0; q < 5; ++q) {
        publish_seq(*dead, q);
        ASSERT_TRUE(r->wait(1s).has_value());
    }
    // SIGKILLed: its claim names a process that is gone; a respawned driver takes the segment over.
    header(topic)->writer.store(detail::pack_owner(shm::ProcessId{kDeadPid, 0}));
    auto again = Writer::open(prefix_, topic, type_id<msgs::Blob>(), cont);
    ASSERT_TRUE(again.ok()) << again.error().message;
    std::vector<uint64_t> seen;
    for (uint64_t q = 0; q < 3; ++q) {
        publish_seq(*again, q);
        auto s = r->wait(1s);
        ASSERT_TRUE(s.has_value());
        seen.push_back(header_seq(*s));
        EXPECT_EQ(s->seq(), 6 + q) << "the ring's publish counter did not continue";
    }
    EXPECT_EQ(seen, (std::vector<uint64_t>{5, 6, 7}));
}

TEST_F(RingCorrupt, SegmentsAreOwnerOnlyUnlessSharedWithAGroup) {
    auto mode_of = [&](const std::string& topic, gid_t* gid) {
        struct stat st {};
        auto name = segment_name(prefix_, topic);
        EXPECT_EQ(::stat((std::string(shm::kShmDir) + *name).c_str(), &st), 0);
        if (gid) *gid = st.st_gid;
        return st.st_mode & 07777;
    };
    const mode_t old = ::umask(0);
    create("mode/private");
    auto access = shm::group_access(std::to_string(::getegid()));
    ASSERT_TRUE(access.ok()) << access.error().message;
    topics_.push_back("mode/shared");
    auto c = create_segment(prefix_, TopicSpec{"mode/shared", type_id<msgs::Blob>(), kSlot, kSlots}, *access);
    ::umask(old);
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(mode_of("mode/private", nullptr), 0600u) << "umask 0 widened a segment";
    gid_t gid = 0;
    EXPECT_EQ(mode_of("mode/shared", &gid), 0660u);
    EXPECT_EQ(gid, ::getegid());
}

}  // namespace
}  // namespace holo::ring
