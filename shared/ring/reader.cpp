// Reader: the take side of the hand-off (the protocol and why a frame is never delivered torn
// are at the top of ring.cpp), and the checks that keep a corrupt segment from making a reader
// index out of bounds, spin or outlive its deadline (ring.hpp, "Corrupt segments").

#include "shared/ring/ring.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <mutex>
#include <thread>
#include <vector>

#include "shared/core/check.hpp"
#include "shared/log/log.hpp"
#include "shared/ring/layout.hpp"

namespace holo::ring {
namespace detail {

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
        clear_reader_entry(e);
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
