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
#include <cstring>
#include <mutex>

#include "shared/core/check.hpp"
#include "shared/ring/layout.hpp"

namespace holo::ring {
namespace detail {

constexpr int64_t kSweepPeriodNs = 250'000'000;
constexpr std::chrono::nanoseconds kWaitSlice = std::chrono::milliseconds(20);

struct WriterState {
    Segment seg;
    WriterOptions options;
    uint64_t me = 0;
    int64_t cur = -1;          // acquired slot, -1 = none
    uint64_t cur_old_seq = 0;  // its seq before we marked it (restored if abandoned)
    int64_t last_commit_ns = 0;  // doubles as the clock of the periodic sweep (saves a clock read)
    int64_t next_sweep_ns = 0;
    uint64_t drops = 0;
    std::atomic<bool> stop{false};
    std::vector<uint8_t> pinned;
    ~WriterState();
};

struct ReaderState {
    Segment seg;
    ReaderEntry* e = nullptr;
    uint32_t index = 0;
    Mode mode = Mode::kLive;
    uint64_t last_seq = 0;
    uint64_t delivered = 0, missed = 0, torn = 0;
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

// Lowest seq a live lockstep reader has taken, or UINT64_MAX when there is none.
uint64_t min_lockstep_taken(const Header* h, uint32_t* count) {
    uint64_t lo = ~uint64_t{0};
    uint32_t n = 0;
    uint32_t high = reader_high(h);
    for (uint32_t i = 0; i < high; ++i) {
        const ReaderEntry& e = h->readers[i];
        if (!e.active.load(std::memory_order_seq_cst)) continue;
        if (e.mode.load(std::memory_order_relaxed) != static_cast<uint32_t>(Mode::kLockstep))
            continue;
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

// Lockstep: waits until every attached lockstep reader has taken the last published frame.
bool wait_lockstep(WriterState& w, std::chrono::nanoseconds timeout) {
    Header* h = w.seg.h;
    const uint64_t need = h->published.load(std::memory_order_relaxed);
    if (need == 0 || min_lockstep_taken(h, nullptr) >= need) return true;
    const int64_t deadline = shm::now_ns() + timeout.count();
    for (;;) {
        if (w.stop.load() || (w.options.stop_flag && w.options.stop_flag->load())) return false;
        int64_t now = shm::now_ns();
        if (now >= deadline) return false;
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
        // One write(2), like holo::log (not linked here so that ring depends on core alone).
        std::string line = fmt::format("WARN  ring {}: Reader destroyed while {} Sample(s) are "
                                       "still held; keeping its mapping until they are released\n",
                                       seg.topic, held);
        (void)!::write(STDERR_FILENO, line.data(), line.size());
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
    if (w.cur >= 0) return {w.seg.slot(static_cast<uint32_t>(w.cur)), h->slot_size};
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
    return {w.seg.slot(static_cast<uint32_t>(s)), h->slot_size};
}

uint64_t Writer::commit(size_t bytes) {
    WriterState& w = *s_;
    Header* h = w.seg.h;
    HOLO_CHECK(w.cur >= 0, "ring %s: commit() without a successful acquire()", w.seg.topic.c_str());
    HOLO_CHECK(bytes <= h->slot_size, "ring %s: commit(%zu) exceeds the slot size %zu",
               w.seg.topic.c_str(), bytes, static_cast<size_t>(h->slot_size));
    const uint32_t s = static_cast<uint32_t>(w.cur);
    const uint64_t seq = h->published.load(std::memory_order_relaxed) + 1;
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
    if (size > s_->seg.h->slot_size) {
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

uint64_t Writer::published() const { return s_->seg.h->published.load(); }
uint64_t Writer::drops() const { return s_->drops; }
uint32_t Writer::lockstep_readers() const {
    uint32_t n = 0;
    min_lockstep_taken(s_->seg.h, &n);
    return n;
}
size_t Writer::slot_size() const { return s_->seg.h->slot_size; }
uint32_t Writer::slot_count() const { return s_->seg.count(); }
const TypeId& Writer::type() const { return s_->seg.type; }
const std::string& Writer::topic() const { return s_->seg.topic; }

// ---------------------------------------------------------------------------------------------
Result<Reader> Reader::open(std::string_view prefix, std::string_view topic, const TypeId& type,
                            Mode mode) {
    auto seg = attach(prefix, topic, &type, "reader");
    if (!seg) return seg.error();
    Header* h = seg->h;
    sweep_dead_readers(h);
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
        e.mode.store(static_cast<uint32_t>(mode), std::memory_order_relaxed);
        // Frames before the attach are not owed to a lockstep reader.
        e.taken.store(h->published.load(), std::memory_order_relaxed);
        e.active.store(1, std::memory_order_seq_cst);
        auto st = std::make_unique<ReaderState>();
        st->seg = std::move(seg).value();
        st->e = &e;
        st->index = i;
        st->mode = mode;
        return Reader(std::move(st));
    }
    return make_error("topic {}: reader table full ({} readers attached)", topic, kMaxReaders);
}

Reader::Reader(std::unique_ptr<ReaderState> s) : s_(std::move(s)) {}
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::~Reader() = default;

std::optional<Sample> Reader::take(bool block, std::chrono::nanoseconds timeout, bool any) {
    ReaderState& r = *s_;
    Header* h = r.seg.h;
    ReaderEntry& e = *r.e;
    const int64_t deadline = block ? shm::now_ns() + std::max<int64_t>(0, timeout.count()) : 0;
    int races = 0;
    for (;;) {
        const uint64_t l = h->latest.load(std::memory_order_seq_cst);
        const uint64_t seq = latest_seq(l);
        if (seq != 0 && (seq > r.last_seq || any)) {
            const uint32_t s = latest_slot(l);
            std::atomic<uint32_t>* pin = nullptr;
            for (auto& p : e.pins)
                if (p.load(std::memory_order_relaxed) == 0) {
                    pin = &p;
                    break;
                }
            HOLO_CHECK(pin != nullptr, "ring %s: a Reader may hold at most %u Samples at once",
                       r.seg.topic.c_str(), kPinsPerReader);
            pin->store(s + 1, std::memory_order_seq_cst);                   // R1
            if (r.seg.meta[s].seq.load(std::memory_order_seq_cst) != seq) {  // R2
                pin->store(0, std::memory_order_release);
                ++r.torn;
                e.torn.store(r.torn, std::memory_order_relaxed);
                // Only a writer lapping the whole ring between R1 and R2 gets here repeatedly.
                if (!block && ++races > 1000) return std::nullopt;
                continue;
            }
            FrameInfo info;
            info.seq = seq;
            info.size = r.seg.meta[s].size.load(std::memory_order_relaxed);
            info.publish_ns = r.seg.meta[s].publish_ns.load(std::memory_order_relaxed);
            if (seq > r.last_seq) {
                if (r.last_seq != 0 && seq > r.last_seq + 1) r.missed += seq - r.last_seq - 1;
                r.last_seq = seq;
                ++r.delivered;
                e.delivered.store(r.delivered, std::memory_order_relaxed);
                e.missed.store(r.missed, std::memory_order_relaxed);
                if (r.mode == Mode::kLockstep) {
                    e.taken.store(seq, std::memory_order_seq_cst);
                    wake_writer_if_waiting(h);
                }
            }
            return Sample(r.seg.slot(s), info, pin);
        }
        if (!block) return std::nullopt;
        const int64_t now = shm::now_ns();
        if (now >= deadline) return std::nullopt;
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
size_t Reader::slot_size() const { return s_->seg.h->slot_size; }
uint32_t Reader::slot_count() const { return s_->seg.count(); }
Mode Reader::mode() const { return s_->mode; }
const TypeId& Reader::type() const { return s_->seg.type; }
const std::string& Reader::topic() const { return s_->seg.topic; }

}  // namespace holo::ring
