// Writer, Reader and Sample: the hand-off protocol described in ring.hpp.
//
// Why a frame is never delivered torn (memory orders are seq_cst where it matters):
//
//   writer, acquire slot s:                 reader, take latest (S, s):
//     W1 meta[s].seq = kWriting               R1 pins[k] = s + 1
//     W2 scan every pin; s pinned? -> undo    R2 v = meta[s].seq; v != S? -> unpin, retry
//     W3 fill the payload                     R3 read the payload
//
//   In the single total order of seq_cst operations either W1 precedes R2 (the reader sees
//   kWriting, or a newer seq, and retries) or R2 precedes W1, so R1 precedes W2 and the writer
//   sees the pin and leaves the slot alone (it restores the old seq, nothing was written).
//   Both can back off at once; neither can proceed into the same slot.
//
// Why a sleeping reader never misses a wake-up:
//
//   writer, commit:                         reader, nothing new:
//     C1 latest = (S, s)                      S1 waiting = 1
//     C2 futex_word += 1                      S2 w = futex_word; L = latest; new? -> deliver
//     C3 any waiting? -> FUTEX_WAKE all       S3 FUTEX_WAIT(futex_word, w)
//
//   If C3 misses the flag, S1 follows C3, so S2 sees C1/C2; if S2 ran before C2, FUTEX_WAIT
//   returns at once because the word changed, or C3 wakes it. The same pattern with ack_word
//   and writer_waiting hands lockstep claims back to the writer.

#include "shared/ring/ring.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <thread>

#include "shared/core/check.hpp"
#include "shared/log/log.hpp"
#include "shared/ring/layout.hpp"

namespace holo::ring {
namespace detail {

constexpr int64_t kSweepPeriodNs = 250'000'000;
constexpr std::chrono::nanoseconds kWaitSlice = std::chrono::milliseconds(20);
constexpr std::chrono::milliseconds kLogPeriod = std::chrono::seconds(10);
constexpr uint64_t kMaxSeq = (uint64_t{1} << (64 - kSlotBits)) - 1;  // what `latest` can hold

struct WriterState {
    Segment seg;
    WriterOptions options;
    uint64_t me = 0;
    int64_t cur = -1;          // acquired slot, -1 = none
    uint64_t cur_old_seq = 0;  // its seq before we marked it (restored if abandoned)
    int64_t last_commit_ns = 0;  // doubles as the clock of the periodic sweep (saves a clock read)
    int64_t next_sweep_ns = 0;
    uint64_t drops = 0;
    uint64_t seq = 0;               // last committed seq: the writer's own copy of `published`
    uint64_t lockstep_timeouts = 0;
    std::optional<uint64_t> resume_header_seq;  // header seq of the newest frame at open
    bool seq_decided = false;
    uint64_t seq_offset = 0;
    std::atomic<bool> stop{false};
    std::vector<uint8_t> pinned;
    log::Throttle wait_log{kLogPeriod};
    ~WriterState();
};

struct ReaderState {
    Segment seg;
    ReaderEntry* e = nullptr;
    uint32_t index = 0;
    uint64_t me = 0;  // pack_owner() of this process, as claimed (shm::self() costs a getpid)
    Mode mode = Mode::kLive;
    uint64_t last_seq = 0;
    uint64_t delivered = 0, missed = 0, torn = 0, timeouts = 0, faults = 0;
    // What this reader last stored in each of its pins (slot + 1). A pin that holds anything else
    // but 0 was not written by this reader: corruption, not a held Sample.
    uint32_t given[kPinsPerReader] = {};
    Fault fault;
    log::Throttle fault_log{kLogPeriod};
    log::Throttle wait_log{kLogPeriod};
    ~ReaderState();
};

namespace {

uint32_t reader_high(const Header* h) {
    return std::min(h->reader_high.load(std::memory_order_acquire), kMaxReaders);
}

bool slot_pinned(const Header* h, uint32_t slot) {
    uint32_t high = reader_high(h);
    for (uint32_t i = 0; i < high; ++i)
        for (const auto& p : h->readers[i].pins)
            if (p.load(std::memory_order_seq_cst) == slot + 1) return true;
    return false;
}

// True for an entry that holds a lockstep claim. An entry without an owner holds none whatever
// its other words say (a stray `active` must not hold the writer back; a stray owner is swept).
bool lockstep_claim(const ReaderEntry& e) {
    if (!e.active.load(std::memory_order_seq_cst)) return false;
    const uint64_t o = e.owner.load(std::memory_order_relaxed);
    return o != 0 && o != kReclaiming &&
           e.mode.load(std::memory_order_relaxed) == static_cast<uint32_t>(Mode::kLockstep);
}

// Lowest seq a live lockstep reader has taken, or UINT64_MAX when there is none.
uint64_t min_lockstep_taken(const Header* h, uint32_t* count) {
    uint64_t lo = ~uint64_t{0};
    uint32_t n = 0;
    uint32_t high = reader_high(h);
    for (uint32_t i = 0; i < high; ++i) {
        const ReaderEntry& e = h->readers[i];
        if (!lockstep_claim(e)) continue;
        ++n;
        lo = std::min(lo, e.taken.load(std::memory_order_seq_cst));
    }
    if (count) *count = n;
    return lo;
}

void wake_writer_if_waiting(Header* h) {
    if (h->writer_waiting.load(std::memory_order_seq_cst)) {
        h->ack_word.fetch_add(1, std::memory_order_seq_cst);
        shm::futex_wake(&h->ack_word);
    }
}

int64_t pick_slot(WriterState& w) {
    Segment& seg = w.seg;
    Header* h = seg.h;
    const uint32_t n = seg.count();
    std::fill(w.pinned.begin(), w.pinned.end(), 0);
    uint32_t high = reader_high(h);
    for (uint32_t i = 0; i < high; ++i)
        for (const auto& p : h->readers[i].pins) {
            uint32_t v = p.load(std::memory_order_relaxed);
            if (v != 0 && v <= n) w.pinned[v - 1] = 1;
        }
    uint64_t latest = h->latest.load(std::memory_order_relaxed);
    int64_t latest_s = latest_seq(latest) != 0 ? latest_slot(latest) : -1;
    // Prefer the free slot written most recently: with no reader holding anything the writer
    // alternates between two slots, whose pages stay in cache (a 6 MiB frame ring of 4 slots
    // would otherwise stream 24 MiB through the cache). Empty and abandoned slots count as old.
    for (uint32_t tries = 0; tries < n; ++tries) {
        int64_t best = -1;
        uint64_t best_seq = 0;
        for (uint32_t s = 0; s < n; ++s) {
            if (s == latest_s || w.pinned[s]) continue;
            uint64_t q = seg.meta[s].seq.load(std::memory_order_relaxed);
            if (q == kWriting) q = 0;
            if (best < 0 || q > best_seq) {
                best = s;
                best_seq = q;
            }
        }
        if (best < 0) return -1;
        const uint32_t s = static_cast<uint32_t>(best);
        uint64_t old = seg.meta[s].seq.load(std::memory_order_relaxed);
        seg.meta[s].seq.store(kWriting, std::memory_order_seq_cst);  // W1
        if (slot_pinned(h, s)) {                                     // W2
            seg.meta[s].seq.store(old, std::memory_order_release);
            w.pinned[s] = 1;
            continue;
        }
        w.cur_old_seq = old == kWriting ? 0 : old;
        return s;
    }
    return -1;
}

// "reader 2 (pid 4711) has seq 40" for every lockstep reader that has not taken `need`.
std::string lagging_readers(const Header* h, uint64_t need) {
    std::string out;
    const uint32_t high = reader_high(h);
    for (uint32_t i = 0; i < high; ++i) {
        const ReaderEntry& e = h->readers[i];
        if (!lockstep_claim(e)) continue;
        const uint64_t taken = e.taken.load();
        if (taken >= need) continue;
        if (!out.empty()) out += ", ";
        out += fmt::format("reader {} (pid {}) has seq {}", i, owner_pid(e.owner.load()), taken);
    }
    return out.empty() ? "no lockstep reader left" : out;
}

void lockstep_timed_out(WriterState& w, uint64_t need, std::chrono::nanoseconds timeout) {
    ++w.lockstep_timeouts;
    w.seg.h->writer_timeouts.fetch_add(1, std::memory_order_relaxed);
    log::warn_throttled(w.wait_log, "ring {}: lockstep writer waited {:.3f} s for frame {} to be "
                        "taken, giving up on it: {} (timeouts so far: {})", w.seg.topic,
                        std::chrono::duration<double>(timeout).count(), need,
                        lagging_readers(w.seg.h, need), w.lockstep_timeouts);
}

// Lockstep: waits until every attached lockstep reader has taken the last published frame.
bool wait_lockstep(WriterState& w, std::chrono::nanoseconds timeout) {
    Header* h = w.seg.h;
    const uint64_t need = w.seq;
    if (need == 0 || min_lockstep_taken(h, nullptr) >= need) return true;
    const int64_t deadline = shm::now_ns() + std::max<int64_t>(0, timeout.count());
    for (;;) {
        if (w.stop.load() || (w.options.stop_flag && w.options.stop_flag->load())) return false;
        int64_t now = shm::now_ns();
        if (now >= deadline) {
            h->writer_waiting.store(0, std::memory_order_relaxed);
            lockstep_timed_out(w, need, timeout);
            return false;
        }
        h->writer_waiting.store(1, std::memory_order_seq_cst);
        uint32_t word = h->ack_word.load(std::memory_order_seq_cst);
        if (min_lockstep_taken(h, nullptr) >= need) break;
        bool woke = shm::futex_wait(&h->ack_word, word,
                                    std::min(kWaitSlice, std::chrono::nanoseconds(deadline - now)));
        h->writer_waiting.store(0, std::memory_order_relaxed);
        if (min_lockstep_taken(h, nullptr) >= need) break;
        // A lockstep reader that died holds its claim until swept; do it whenever a slice passes.
        if (!woke) sweep_dead_readers(h);
    }
    h->writer_waiting.store(0, std::memory_order_relaxed);
    return true;
}

// The newest committed frame, when its records agree (slot in range, seq and size consistent).
std::span<const std::byte> newest_frame(const Segment& seg) {
    const uint64_t l = seg.h->latest.load(std::memory_order_seq_cst);
    const uint64_t seq = latest_seq(l);
    const uint32_t s = latest_slot(l);
    if (seq == 0 || s >= seg.count()) return {};
    if (seg.meta[s].seq.load(std::memory_order_acquire) != seq) return {};
    const uint64_t size = seg.meta[s].size.load(std::memory_order_relaxed);
    if (size > seg.slot_size) return {};
    return {seg.slot(s), static_cast<size_t>(size)};
}

std::optional<uint64_t> header_seq_of(std::span<const std::byte> frame) {
    if (frame.size() < sizeof(msgs::Header)) return std::nullopt;
    uint64_t seq = 0;
    static_assert(offsetof(msgs::Header, seq) == 0);
    std::memcpy(&seq, frame.data(), sizeof(seq));
    return seq;
}

// continue_seq: shifts the capture seq of the frame about to be committed (see WriterOptions).
void continue_header_seq(WriterState& w, std::byte* slot, size_t bytes) {
    if (!w.options.continue_seq || bytes < sizeof(msgs::Header)) return;
    uint64_t seq = 0;
    std::memcpy(&seq, slot, sizeof(seq));
    if (!w.seq_decided) {
        w.seq_decided = true;
        if (w.resume_header_seq && seq < *w.resume_header_seq)
            w.seq_offset = *w.resume_header_seq + 1 - seq;
    }
    seq += w.seq_offset;
    std::memcpy(slot, &seq, sizeof(seq));
}

}  // namespace

WriterState::~WriterState() {
    if (cur >= 0)
        seg.meta[cur].seq.store(cur_old_seq, std::memory_order_release);
    uint64_t mine = me;
    seg.h->writer.compare_exchange_strong(mine, 0);
}

ReaderState::~ReaderState() {
    uint32_t held = 0;
    for (auto& p : e->pins) held += p.load(std::memory_order_relaxed) != 0;
    e->active.store(0, std::memory_order_seq_cst);  // no lockstep claim from here on
    e->waiting.store(0, std::memory_order_relaxed);
    wake_writer_if_waiting(seg.h);
    if (held > 0) {
        // Samples outlive their Reader. Releasing them must stay valid, so the mapping is kept
        // (leaked on purpose) and the table entry stays ours until this process exits, when the
        // sweep of whoever looks next frees it. The slots they pin stay pinned until then.
        log::warn("ring {}: Reader destroyed while {} Sample(s) are still held; keeping its "
                  "mapping until they are released", seg.topic, held);
        static std::mutex mu;
        static std::vector<Segment>* kept = new std::vector<Segment>();
        std::lock_guard lock(mu);
        kept->push_back(std::move(seg));
        return;
    }
    e->owner.store(0, std::memory_order_release);
}

}  // namespace detail

using namespace detail;

Sample detail::make_sample(const std::byte* data, FrameInfo info, std::atomic<uint32_t>* pin) {
    return Sample(data, info, pin);
}

const char* fault_kind_name(FaultKind k) {
    switch (k) {
        case FaultKind::kNone: return "none";
        case FaultKind::kHeader: return "header";
        case FaultKind::kLatest: return "latest";
        case FaultKind::kSlot: return "slot";
        case FaultKind::kReaderTable: return "reader table";
    }
    return "?";
}

// ---------------------------------------------------------------------------------------------
Sample::Sample(Sample&& o) noexcept : data_(o.data_), info_(o.info_), pin_(o.pin_) {
    o.pin_ = nullptr;
    o.data_ = nullptr;
}

Sample& Sample::operator=(Sample&& o) noexcept {
    if (this != &o) {
        release();
        data_ = o.data_;
        info_ = o.info_;
        pin_ = o.pin_;
        o.pin_ = nullptr;
        o.data_ = nullptr;
    }
    return *this;
}

void Sample::release() {
    if (pin_) {
        pin_->store(0, std::memory_order_release);
        pin_ = nullptr;
    }
}

// ---------------------------------------------------------------------------------------------
Result<Writer> Writer::open(std::string_view prefix, std::string_view topic, const TypeId& type,
                            WriterOptions options) {
    auto seg = attach(prefix, topic, &type, "writer");
    if (!seg) return seg.error();
    Header* h = seg->h;
    const uint64_t me = pack_owner(shm::self());
    uint64_t cur = h->writer.load();
    for (;;) {
        if (cur != 0 && owner_alive(cur))
            return make_error("topic {} already has a live writer (pid {}){}", topic,
                              owner_pid(cur), owner_pid(cur) == shm::self().pid ? ": this process" : "");
        if (h->writer.compare_exchange_strong(cur, me)) break;
    }
    // The publish counter continues from `latest` when it and its slot record agree on a seq S
    // (two records beat one; `published` may have been overwritten either way), else from
    // `published`. A slot seq one past that is a writer killed between its slot record and
    // `latest`, and counts; one further ahead is a corrupt record and is cleared. So this writer
    // neither repeats seqs readers delivered (they would skip them) nor jumps ahead by garbage.
    uint64_t published = h->published.load();
    const uint64_t latest = h->latest.load();
    const uint32_t latest_s = latest_slot(latest);
    if (const uint64_t agreed = latest_seq(latest);
        agreed != 0 && latest_s < seg->count() && seg->meta[latest_s].seq.load() == agreed)
        published = agreed;
    if (published >= kMaxSeq) {
        uint64_t mine = me;
        h->writer.compare_exchange_strong(mine, 0);
        return make_error("topic {}: corrupt header: published {} (seqs end at {}); remove the "
                          "segment (restart the launch)", topic, published, kMaxSeq);
    }
    const uint64_t base = published;
    for (uint32_t s = 0; s < seg->count(); ++s) {
        uint64_t q = seg->meta[s].seq.load();
        if (q == kWriting) continue;
        if (q > base + 1) {
            seg->meta[s].seq.compare_exchange_strong(q, 0);
            continue;
        }
        published = std::max(published, q);
    }
    // Hot restart: a previous writer killed mid-frame left its slot marked; nobody else marks.
    for (uint32_t s = 0; s < seg->count(); ++s) {
        uint64_t v = kWriting;
        seg->meta[s].seq.compare_exchange_strong(v, 0);
    }
    auto st = std::make_unique<WriterState>();
    st->seg = std::move(seg).value();
    st->options = options;
    st->me = me;
    st->pinned.assign(st->seg.count(), 0);
    st->last_commit_ns = shm::now_ns();
    st->seq = published;
    st->resume_header_seq = header_seq_of(newest_frame(st->seg));
    return Writer(std::move(st));
}

Writer::Writer(std::unique_ptr<WriterState> s) : s_(std::move(s)) {}
Writer::Writer(Writer&&) noexcept = default;
Writer& Writer::operator=(Writer&&) noexcept = default;
Writer::~Writer() = default;

std::span<std::byte> Writer::acquire() { return acquire(s_->options.lockstep_timeout); }

std::span<std::byte> Writer::acquire(std::chrono::nanoseconds lockstep_timeout) {
    WriterState& w = *s_;
    Header* h = w.seg.h;
    if (w.cur >= 0) return {w.seg.slot(static_cast<uint32_t>(w.cur)), w.seg.slot_size};
    auto drop = [&]() {
        ++w.drops;
        h->writer_drops.fetch_add(1, std::memory_order_relaxed);
        return std::span<std::byte>{};
    };
    if (w.stop.load(std::memory_order_relaxed)) return drop();
    if (w.last_commit_ns >= w.next_sweep_ns) {
        sweep_dead_readers(h);
        w.next_sweep_ns = w.last_commit_ns + kSweepPeriodNs;
    }
    if (!wait_lockstep(w, lockstep_timeout)) return drop();
    int64_t s = pick_slot(w);
    if (s < 0) {
        // Every other slot is pinned: maybe by the dead. Otherwise the slot rule is broken.
        if (sweep_dead_readers(h) > 0) s = pick_slot(w);
        if (s < 0) return drop();
    }
    w.cur = s;
    return {w.seg.slot(static_cast<uint32_t>(s)), w.seg.slot_size};
}

uint64_t Writer::commit(size_t bytes) {
    WriterState& w = *s_;
    Header* h = w.seg.h;
    HOLO_CHECK(w.cur >= 0, "ring %s: commit() without a successful acquire()", w.seg.topic.c_str());
    HOLO_CHECK(bytes <= w.seg.slot_size, "ring %s: commit(%zu) exceeds the slot size %zu",
               w.seg.topic.c_str(), bytes, static_cast<size_t>(w.seg.slot_size));
    const uint32_t s = static_cast<uint32_t>(w.cur);
    continue_header_seq(w, w.seg.slot(s), bytes);
    // The writer's own counter, not `published`: a corrupt header cannot change the seq it commits.
    const uint64_t seq = w.seq + 1;
    w.seq = seq;
    const int64_t t = shm::now_ns();
    w.last_commit_ns = t;
    SlotMeta& m = w.seg.meta[s];
    m.size.store(bytes, std::memory_order_relaxed);
    m.publish_ns.store(t, std::memory_order_relaxed);
    m.seq.store(seq, std::memory_order_release);
    h->published.store(seq, std::memory_order_release);
    h->last_publish_ns.store(t, std::memory_order_relaxed);
    h->latest.store(pack_latest(seq, s), std::memory_order_seq_cst);  // C1
    h->futex_word.fetch_add(1, std::memory_order_seq_cst);           // C2
    w.cur = -1;
    uint32_t high = reader_high(h);
    for (uint32_t i = 0; i < high; ++i)                                // C3
        if (h->readers[i].waiting.load(std::memory_order_seq_cst)) {
            shm::futex_wake(&h->futex_word);
            break;
        }
    return seq;
}

bool Writer::publish(const void* data, size_t size) {
    if (size > s_->seg.slot_size) {
        ++s_->drops;
        s_->seg.h->writer_drops.fetch_add(1, std::memory_order_relaxed);
        return false;
    }
    auto slot = acquire();
    if (slot.empty()) return false;
    if (size > 0) std::memcpy(slot.data(), data, size);
    commit(size);
    return true;
}

void Writer::request_stop() {
    s_->stop.store(true);
    s_->seg.h->ack_word.fetch_add(1);
    shm::futex_wake(&s_->seg.h->ack_word);
}

uint64_t Writer::published() const { return s_->seq; }
uint64_t Writer::drops() const { return s_->drops; }
uint64_t Writer::lockstep_timeouts() const { return s_->lockstep_timeouts; }
std::span<const std::byte> Writer::last_frame() const { return newest_frame(s_->seg); }
std::optional<uint64_t> Writer::last_header_seq() const { return header_seq_of(last_frame()); }
uint64_t Writer::seq_offset() const { return s_->seq_offset; }
uint32_t Writer::lockstep_readers() const {
    uint32_t n = 0;
    min_lockstep_taken(s_->seg.h, &n);
    return n;
}
size_t Writer::slot_size() const { return s_->seg.slot_size; }
uint32_t Writer::slot_count() const { return s_->seg.count(); }
const TypeId& Writer::type() const { return s_->seg.type; }
const std::string& Writer::topic() const { return s_->seg.topic; }

// ---------------------------------------------------------------------------------------------
namespace {

// Claims a free reader entry for this process and sets it up; nullptr when the table is full.
ReaderEntry* claim_entry(Header* h, Mode mode, uint64_t taken, uint32_t* index) {
    const uint64_t me = pack_owner(shm::self());
    for (uint32_t i = 0; i < kMaxReaders; ++i) {
        ReaderEntry& e = h->readers[i];
        uint64_t expected = 0;
        if (!e.owner.compare_exchange_strong(expected, me)) continue;
        uint32_t high = h->reader_high.load();
        while (high < i + 1 && !h->reader_high.compare_exchange_weak(high, i + 1)) {
        }
        for (auto& p : e.pins) p.store(0, std::memory_order_relaxed);
        e.waiting.store(0, std::memory_order_relaxed);
        e.delivered.store(0, std::memory_order_relaxed);
        e.missed.store(0, std::memory_order_relaxed);
        e.torn.store(0, std::memory_order_relaxed);
        e.timeouts.store(0, std::memory_order_relaxed);
        e.faults.store(0, std::memory_order_relaxed);
        e.mode.store(static_cast<uint32_t>(mode), std::memory_order_relaxed);
        e.taken.store(taken, std::memory_order_relaxed);
        e.active.store(1, std::memory_order_seq_cst);
        *index = i;
        return &e;
    }
    return nullptr;
}

}  // namespace

Result<Reader> Reader::open(std::string_view prefix, std::string_view topic, const TypeId& type,
                            Mode mode) {
    auto seg = attach(prefix, topic, &type, "reader");
    if (!seg) return seg.error();
    Header* h = seg->h;
    sweep_dead_readers(h);
    uint32_t index = 0;
    // Frames before the attach are not owed to a lockstep reader.
    ReaderEntry* e = claim_entry(h, mode, h->published.load(), &index);
    if (!e) return make_error("topic {}: reader table full ({} readers attached)", topic, kMaxReaders);
    auto st = std::make_unique<ReaderState>();
    st->seg = std::move(seg).value();
    st->e = e;
    st->index = index;
    st->me = e->owner.load(std::memory_order_relaxed);
    st->mode = mode;
    return Reader(std::move(st));
}

Reader::Reader(std::unique_ptr<ReaderState> s) : s_(std::move(s)) {}
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::~Reader() = default;

namespace {

// Every identity and geometry field of the header, against the copy attach() checked. take()
// indexes with the copy only; a field that changed means someone wrote over the header, and
// nothing the segment says can be trusted until it is recreated.
Fault header_fault(const Segment& seg) {
    const Header* h = seg.h;
    auto bad = [&](std::string_view field, auto found, auto expected) {
        return Fault{FaultKind::kHeader, fmt::format("ring {}: corrupt header: {} {} (expected {})",
                                                     seg.topic, field, found, expected)};
    };
    if (const uint64_t m = h->magic.load(std::memory_order_relaxed); m != kMagic)
        return bad("magic", fmt::format("{:#018x}", m), fmt::format("{:#018x}", kMagic));
    if (h->layout_version != kLayoutVersion)
        return bad("layout_version", h->layout_version, kLayoutVersion);
    if (h->header_bytes != seg.meta_offset) return bad("header_bytes", h->header_bytes, seg.meta_offset);
    if (h->slot_count != seg.slot_count) return bad("slot_count", h->slot_count, seg.slot_count);
    if (h->slot_size != seg.slot_size) return bad("slot_size", h->slot_size, seg.slot_size);
    if (h->slot_stride != seg.slot_stride) return bad("slot_stride", h->slot_stride, seg.slot_stride);
    if (h->meta_offset != seg.meta_offset) return bad("meta_offset", h->meta_offset, seg.meta_offset);
    if (h->data_offset != seg.data_offset) return bad("data_offset", h->data_offset, seg.data_offset);
    if (h->total_bytes != seg.total_bytes) return bad("total_bytes", h->total_bytes, seg.total_bytes);
    if (h->type_hash != seg.type.hash)
        return bad("type_hash", fmt::format("{:#018x}", h->type_hash),
                   fmt::format("{:#018x}", seg.type.hash));
    if (h->type_version != seg.type.version)
        return bad("type_version", h->type_version, seg.type.version);
    const std::string_view name(h->type_name, strnlen(h->type_name, sizeof(h->type_name)));
    if (name != seg.type.name)
        return bad("type_name", fmt::format("'{}'", name), fmt::format("'{}'", seg.type.name));
    const std::string_view topic(h->topic, strnlen(h->topic, sizeof(h->topic)));
    if (topic != seg.topic) return bad("topic", fmt::format("'{}'", topic), fmt::format("'{}'", seg.topic));
    return bad("identity bytes", "changed", "as at attach (the creator's owner word)");
}

// The fast path, on every take: the identity bytes as attach() saw them (one memcmp); the
// field-by-field message only when they differ.
bool check_header(const Segment& seg, Fault* f) {
    if (std::memcmp(seg.h, seg.identity.data(), seg.identity.size()) == 0) return true;
    *f = header_fault(seg);
    return false;
}

bool check_latest(const Segment& seg, uint64_t l, Fault* f) {
    const uint32_t s = latest_slot(l);
    if (s >= seg.count()) {
        *f = Fault{FaultKind::kLatest, fmt::format("ring {}: corrupt latest: slot {} (the ring has "
                                                   "slots 0..{})", seg.topic, s, seg.count() - 1)};
        return false;
    }
    const uint64_t published = seg.h->published.load(std::memory_order_seq_cst);
    if (latest_seq(l) > published) {
        *f = Fault{FaultKind::kLatest, fmt::format("ring {}: corrupt latest: seq {} beyond "
                                                   "published {}", seg.topic, latest_seq(l),
                                                   published)};
        return false;
    }
    return true;
}

// A free pin of this reader, its index in *k. A pin holds 0 (free), the value this reader stored
// (a Sample holds it) or anything else: corruption (nobody else writes this reader's pins), which
// is cleared and reported in *f, so a corrupt table cannot use up the pins or name a slot.
std::atomic<uint32_t>* free_pin(ReaderState& r, uint32_t* k, Fault* f) {
    for (uint32_t i = 0; i < kPinsPerReader; ++i) {
        std::atomic<uint32_t>& p = r.e->pins[i];
        const uint32_t v = p.load(std::memory_order_relaxed);
        if (v == 0) r.given[i] = 0;  // released (or never used)
        if (v == 0 || v == r.given[i]) continue;
        p.store(0, std::memory_order_release);
        *f = Fault{FaultKind::kReaderTable,
                   fmt::format("ring {}: corrupt reader table: reader {} pin {} holds {} (this "
                               "reader stored {}; slots are 1..{}, 0 = unused); cleared",
                               r.seg.topic, r.index, i, v, r.given[i], r.seg.count())};
    }
    for (uint32_t i = 0; i < kPinsPerReader; ++i)
        if (r.e->pins[i].load(std::memory_order_relaxed) == 0) {
            *k = i;
            return &r.e->pins[i];
        }
    return nullptr;
}

// This reader's own entry: owner, active and mode are what open() stored, or the writer would
// wait on a lockstep claim that does not exist (or skip one that does). Repaired and reported;
// an entry that another owner took (a sweep saw the overwritten owner as dead) is given up for a
// fresh one. *lost: not even that worked (the table is full), so nothing may be pinned.
Fault check_entry(ReaderState& r, bool* lost) {
    ReaderEntry& e = *r.e;
    const uint64_t me = r.me;
    const uint64_t owner = e.owner.load(std::memory_order_relaxed);
    const uint32_t active = e.active.load(std::memory_order_relaxed);
    const uint32_t mode = e.mode.load(std::memory_order_relaxed);
    *lost = false;
    // The writer looks at entries below reader_high only: lowered, it would not see this
    // reader's pins (and could fill a slot this reader is reading) nor its lockstep claim.
    Header* h = r.seg.h;
    for (uint32_t high = h->reader_high.load(); high < r.index + 1;)
        if (h->reader_high.compare_exchange_weak(high, r.index + 1)) {
            if (owner == me && active == 1 && mode == static_cast<uint32_t>(r.mode))
                return Fault{FaultKind::kReaderTable,
                             fmt::format("ring {}: corrupt reader table: reader_high {} hides reader "
                                         "{}; raised to {}", r.seg.topic, high, r.index, r.index + 1)};
            break;
        }
    if (owner == me && active == 1 && mode == static_cast<uint32_t>(r.mode)) return {};
    const std::string found = fmt::format("ring {}: corrupt reader table: reader {} has owner "
                                          "{:#x}, active {}, mode {} (this reader is {:#x}, "
                                          "active 1, mode {})", r.seg.topic, r.index, owner,
                                          active, mode, me, static_cast<uint32_t>(r.mode));
    if (owner == me) {
        e.mode.store(static_cast<uint32_t>(r.mode), std::memory_order_relaxed);
        e.active.store(1, std::memory_order_seq_cst);
        return Fault{FaultKind::kReaderTable, found + "; repaired"};
    }
    uint32_t index = 0;
    ReaderEntry* fresh = claim_entry(r.seg.h, r.mode, r.last_seq, &index);
    if (!fresh) {
        *lost = true;
        return Fault{FaultKind::kReaderTable, found + "; no free entry to move to"};
    }
    r.e = fresh;
    r.index = index;
    std::fill(std::begin(r.given), std::end(r.given), 0u);
    return Fault{FaultKind::kReaderTable, found + fmt::format("; moved to entry {}", index)};
}

void note_fault(ReaderState& r, Fault f, bool* counted) {
    if (!*counted) {
        *counted = true;
        ++r.faults;
        r.e->faults.store(r.faults, std::memory_order_relaxed);
    }
    log::warn_throttled(r.fault_log, "{} (faults so far: {})", f.message, r.faults);
    r.fault = std::move(f);
}

void wait_timed_out(ReaderState& r, std::chrono::nanoseconds timeout) {
    ++r.timeouts;
    r.e->timeouts.store(r.timeouts, std::memory_order_relaxed);
    if (timeout < kLogWaitsFrom) return;
    const uint64_t w = r.seg.h->writer.load();
    const std::string writer = w == 0 ? std::string("no writer attached")
                                      : fmt::format("writer pid {} {}", owner_pid(w),
                                                    owner_alive(w) ? "alive" : "gone");
    log::warn_throttled(r.wait_log, "ring {}: reader {} (pid {}) waited {:.3f} s for a frame after "
                        "seq {}: none came ({}; timeouts so far: {})", r.seg.topic, r.index,
                        shm::self().pid, std::chrono::duration<double>(timeout).count(), r.last_seq,
                        writer, r.timeouts);
}

enum class Take { kDelivered, kRaced, kFault };

// One attempt at delivering the frame `latest` = l names (R1, R2, R3 in the comment on top).
Take try_take(ReaderState& r, uint64_t l, std::optional<Sample>* out, Fault* f) {
    const Segment& seg = r.seg;
    if (!check_header(seg, f) || !check_latest(seg, l, f)) return Take::kFault;
    const uint64_t seq = latest_seq(l);
    const uint32_t s = latest_slot(l);
    uint32_t k = 0;
    std::atomic<uint32_t>* pin = free_pin(r, &k, f);
    HOLO_CHECK(pin != nullptr, "ring %s: a Reader may hold at most %u Samples at once",
               seg.topic.c_str(), kPinsPerReader);
    r.given[k] = s + 1;
    pin->store(s + 1, std::memory_order_seq_cst);                 // R1
    const uint64_t have = seg.meta[s].seq.load(std::memory_order_seq_cst);  // R2
    if (have != seq) {
        pin->store(0, std::memory_order_release);
        // The writer reuses a slot only after `latest` moved on: if it did not, the record lies.
        if (seg.h->latest.load(std::memory_order_seq_cst) != l) return Take::kRaced;
        *f = Fault{FaultKind::kSlot, fmt::format("ring {}: corrupt slot {}: seq {} (latest says {})",
                                                 seg.topic, s, have, seq)};
        return Take::kFault;
    }
    FrameInfo info;
    info.seq = seq;
    const uint64_t size = seg.meta[s].size.load(std::memory_order_relaxed);
    if (size > seg.slot_size) {
        pin->store(0, std::memory_order_release);
        *f = Fault{FaultKind::kSlot, fmt::format("ring {}: corrupt slot {}: size {} (slot size {})",
                                                 seg.topic, s, size, seg.slot_size)};
        return Take::kFault;
    }
    info.size = static_cast<size_t>(size);
    info.publish_ns = seg.meta[s].publish_ns.load(std::memory_order_relaxed);
    if (seq > r.last_seq) {
        if (r.last_seq != 0 && seq > r.last_seq + 1) r.missed += seq - r.last_seq - 1;
        r.last_seq = seq;
        ++r.delivered;
        r.e->delivered.store(r.delivered, std::memory_order_relaxed);
        r.e->missed.store(r.missed, std::memory_order_relaxed);
        if (r.mode == Mode::kLockstep) {
            r.e->taken.store(seq, std::memory_order_seq_cst);
            wake_writer_if_waiting(seg.h);
        }
    }
    out->emplace(make_sample(seg.slot(s), info, pin));
    return Take::kDelivered;
}

}  // namespace

std::optional<Sample> Reader::take(bool block, std::chrono::nanoseconds timeout, bool any) {
    ReaderState& r = *s_;
    Header* h = r.seg.h;
    const int64_t deadline = block ? shm::now_ns() + std::max<int64_t>(0, timeout.count()) : 0;
    if (r.fault) r.fault = Fault{};
    bool counted = false;
    bool lost = false;
    if (Fault f = check_entry(r, &lost)) note_fault(r, std::move(f), &counted);
    if (lost) {
        // No entry of its own: no pin, no frame. Sleep out the wait so a caller looping on wait()
        // does not spin; a later call tries again.
        if (block) {
            const int64_t left = deadline - shm::now_ns();
            if (left > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(left));
            ++r.timeouts;
        }
        return std::nullopt;
    }
    ReaderEntry& e = *r.e;
    int races = 0;
    for (;;) {
        const uint64_t l = h->latest.load(std::memory_order_seq_cst);
        const uint64_t seq = latest_seq(l);
        if (seq != 0 && (seq > r.last_seq || any)) {
            std::optional<Sample> out;
            Fault f;
            const Take t = try_take(r, l, &out, &f);
            if (f) note_fault(r, std::move(f), &counted);
            if (t == Take::kDelivered) return out;
            if (t == Take::kRaced) {
                ++r.torn;
                e.torn.store(r.torn, std::memory_order_relaxed);
                // Only a writer lapping the whole ring between R1 and R2 gets here repeatedly.
                if (!block && ++races > 1000) return std::nullopt;
                if (block && shm::now_ns() >= deadline) {
                    wait_timed_out(r, timeout);
                    return std::nullopt;
                }
                continue;
            }
            // A corrupt record: deliver nothing, sleep below until the next commit or the deadline.
        }
        if (!block) return std::nullopt;
        const int64_t now = shm::now_ns();
        if (now >= deadline) {
            wait_timed_out(r, timeout);
            return std::nullopt;
        }
        e.waiting.store(1, std::memory_order_seq_cst);                      // S1
        const uint32_t word = h->futex_word.load(std::memory_order_seq_cst);  // S2
        if (h->latest.load(std::memory_order_seq_cst) == l)
            shm::futex_wait(&h->futex_word, word, std::chrono::nanoseconds(deadline - now));  // S3
        e.waiting.store(0, std::memory_order_relaxed);
    }
}

std::optional<Sample> Reader::wait(std::chrono::nanoseconds timeout) {
    return take(true, timeout, false);
}

std::optional<Sample> Reader::latest() { return take(false, {}, true); }

std::optional<FrameInfo> Reader::wait_copy(std::vector<std::byte>& out,
                                           std::chrono::nanoseconds timeout) {
    auto s = take(true, timeout, false);
    if (!s) return std::nullopt;
    out.resize(s->size());
    if (s->size() > 0) std::memcpy(out.data(), s->data().data(), s->size());
    return s->info();
}

std::optional<FrameInfo> Reader::copy_latest(std::vector<std::byte>& out) {
    auto s = take(false, {}, true);
    if (!s) return std::nullopt;
    out.resize(s->size());
    if (s->size() > 0) std::memcpy(out.data(), s->data().data(), s->size());
    return s->info();
}

uint64_t Reader::missed() const { return s_->missed; }
uint64_t Reader::delivered() const { return s_->delivered; }
uint64_t Reader::torn_discarded() const { return s_->torn; }
uint64_t Reader::last_seq() const { return s_->last_seq; }
const Fault& Reader::fault() const { return s_->fault; }
uint64_t Reader::faults() const { return s_->faults; }
uint64_t Reader::timeouts() const { return s_->timeouts; }
size_t Reader::slot_size() const { return s_->seg.slot_size; }
uint32_t Reader::slot_count() const { return s_->seg.count(); }
Mode Reader::mode() const { return s_->mode; }
const TypeId& Reader::type() const { return s_->seg.type; }
const std::string& Reader::topic() const { return s_->seg.topic; }

}  // namespace holo::ring
