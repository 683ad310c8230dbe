#pragma once
// The bytes of a ring segment (private to shared/ring; tests include it to corrupt and inspect).
//
//   offset 0            Header: identity (immutable once magic is set) + control words +
//                       reader table, every hot word on its own cache line
//   meta_offset         SlotMeta[slot_count], 64 bytes each: seq, size, publish time
//   data_offset (4 KiB) slot 0 payload | slot 1 payload | ...   (slot_stride bytes apart)
//
// Bump kLayoutVersion (ring.hpp) on ANY change here. magic and layout_version stay at offsets 0
// and 8 forever, so a binary of another layout can still say which version it found.
//
// Process identities are packed into one 64-bit word, (start_ticks & 0xffffffff) << 32 | pid, so
// claiming a role is one CAS and a reused pid (different start time) reads as dead.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace holo::ring::detail {

inline constexpr uint64_t kMagic = 0x474e49524f4c4f48ull;  // "HOLORING" little-endian
/// SlotMeta::seq of a slot the writer is filling. Never a published seq.
inline constexpr uint64_t kWriting = ~uint64_t{0};
/// Reader entry owner while another process clears it.
inline constexpr uint64_t kReclaiming = ~uint64_t{0};
inline constexpr uint32_t kSlotBits = 16;
inline constexpr uint64_t kSlotMask = (uint64_t{1} << kSlotBits) - 1;

static_assert(std::atomic<uint64_t>::is_always_lock_free);
static_assert(std::atomic<uint32_t>::is_always_lock_free);
static_assert(sizeof(std::atomic<uint64_t>) == 8 && sizeof(std::atomic<uint32_t>) == 4);
static_assert(kMaxSlots <= kSlotMask);

constexpr uint64_t pack_latest(uint64_t seq, uint32_t slot) { return (seq << kSlotBits) | slot; }
constexpr uint64_t latest_seq(uint64_t v) { return v >> kSlotBits; }
constexpr uint32_t latest_slot(uint64_t v) { return static_cast<uint32_t>(v & kSlotMask); }

inline uint64_t pack_owner(const shm::ProcessId& p) {
    return (uint64_t{static_cast<uint32_t>(p.start_ticks)} << 32) | static_cast<uint32_t>(p.pid);
}
inline int32_t owner_pid(uint64_t o) { return static_cast<int32_t>(o & 0xffffffffu); }
/// Alive when the pid runs and its start time matches the low 32 bits recorded.
bool owner_alive(uint64_t owner);

struct alignas(64) ReaderEntry {
    std::atomic<uint64_t> owner;    ///< 0 free, pack_owner() of the reader, kReclaiming
    std::atomic<uint32_t> active;   ///< 1 once mode/taken are valid (set after owner)
    std::atomic<uint32_t> mode;     ///< Mode
    std::atomic<uint32_t> waiting;  ///< 1 while asleep on Header::futex_word
    std::atomic<uint32_t> pins[kPinsPerReader];  ///< slot + 1 of a held Sample, 0 = unused
    std::atomic<uint64_t> taken;    ///< seq of the newest frame delivered (lockstep claim)
    // Statistics on their own cache line: the reader bumps them every frame, the writer never
    // reads them, so they do not bounce the line the writer scans (pins, waiting, taken).
    alignas(64) std::atomic<uint64_t> delivered;
    std::atomic<uint64_t> missed;
    std::atomic<uint64_t> torn;
    std::atomic<uint64_t> timeouts;  ///< wait() deadlines that expired
    std::atomic<uint64_t> faults;    ///< corrupt records refused
};
static_assert(sizeof(ReaderEntry) == 128);

/// Clears an entry's pins, wait flag, lockstep claim and counters (relaxed stores; the caller
/// owns the entry and publishes it with `active` or `owner`).
inline void clear_reader_entry(ReaderEntry& e) {
    for (auto& p : e.pins) p.store(0, std::memory_order_relaxed);
    e.waiting.store(0, std::memory_order_relaxed);
    e.taken.store(0, std::memory_order_relaxed);
    for (auto* c : {&e.delivered, &e.missed, &e.torn, &e.timeouts, &e.faults}) c->store(0, std::memory_order_relaxed);
}

struct alignas(64) SlotMeta {
    std::atomic<uint64_t> seq;  ///< seq of the frame in the slot, 0 = empty, kWriting = filling
    std::atomic<uint64_t> size;
    std::atomic<int64_t> publish_ns;
};
static_assert(sizeof(SlotMeta) == 64);

struct Header {
    std::atomic<uint64_t> magic;  ///< kMagic, stored last (release) when the segment is ready
    uint32_t layout_version;
    uint32_t header_bytes;
    char type_name[64];
    uint32_t type_version;
    uint32_t slot_count;
    uint64_t type_hash;
    char topic[128];
    uint64_t slot_size;
    uint64_t slot_stride;
    uint64_t meta_offset;
    uint64_t data_offset;
    uint64_t total_bytes;
    uint64_t owner;  ///< pack_owner() of the creator (the launcher)

    alignas(64) std::atomic<uint64_t> writer;  ///< pack_owner() of the attached writer, 0 = none
    std::atomic<uint64_t> writer_drops;
    std::atomic<uint64_t> writer_timeouts;  ///< lockstep waits that expired
    std::atomic<uint32_t> reader_high;  ///< 1 + highest reader entry index ever claimed

    alignas(64) std::atomic<uint64_t> latest;  ///< pack_latest(seq, slot); seq 0 = nothing yet
    std::atomic<uint64_t> published;
    std::atomic<int64_t> last_publish_ns;
    std::atomic<uint32_t> futex_word;          ///< bumped on every commit; readers FUTEX_WAIT here

    alignas(64) std::atomic<uint32_t> ack_word;  ///< bumped by lockstep readers; the writer waits
    std::atomic<uint32_t> writer_waiting;

    alignas(64) ReaderEntry readers[kMaxReaders];
};

/// A mapped, validated segment. The geometry is copied at attach (after it was checked against
/// the mapping), so a header overwritten later cannot move a slot out of the mapping.
struct Segment {
    shm::Mapping map;
    Header* h = nullptr;
    SlotMeta* meta = nullptr;
    std::byte* data = nullptr;
    TypeId type;
    std::string topic;
    uint32_t slot_count = 0;
    uint64_t slot_size = 0;
    uint64_t slot_stride = 0;
    uint64_t meta_offset = 0;  ///< also what header_bytes holds
    uint64_t data_offset = 0;
    uint64_t total_bytes = 0;
    /// The header's identity bytes (magic .. owner, everything before `writer`) as attach()
    /// checked them: a reader compares them on every take.
    std::array<std::byte, offsetof(Header, writer)> identity{};

    std::byte* slot(uint32_t i) const { return data + size_t{i} * slot_stride; }
    uint32_t count() const { return slot_count; }
};

/// How often a throttled ring warning (a lockstep timeout, a fault, an expired wait) is logged.
inline constexpr std::chrono::milliseconds kLogPeriod{10000};

/// A lockstep writer asleep on ack_word is woken (a reader took a frame or left).
inline void wake_writer_if_waiting(Header* h) {
    if (h->writer_waiting.load(std::memory_order_seq_cst)) {
        h->ack_word.fetch_add(1, std::memory_order_seq_cst);
        shm::futex_wake(&h->ack_word);
    }
}

/// Maps the segment of `topic` and checks magic, layout and (unless `expect` is null) the type.
/// `role` ("reader", "writer") names the other side in mismatch messages.
Result<Segment> attach(std::string_view prefix, std::string_view topic, const TypeId* expect,
                       std::string_view role, bool writable = true);

/// Clears reader entries whose process is gone (pins, lockstep claims). Returns how many.
/// Safe from any process at any time.
uint32_t sweep_dead_readers(Header* h);

}  // namespace holo::ring::detail
