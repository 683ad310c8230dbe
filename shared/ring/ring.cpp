// Writer and Sample, and the hand-off protocol described in ring.hpp (the Reader side is in
// reader.cpp).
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

#include "shared/core/check.hpp"
#include "shared/log/log.hpp"
#include "shared/ring/layout.hpp"

namespace holo::ring {
namespace detail {

constexpr int64_t kSweepPeriodNs = 250'000'000;
constexpr std::chrono::nanoseconds kWaitSlice = std::chrono::milliseconds(20);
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

}  // namespace holo::ring
