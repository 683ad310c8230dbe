#pragma once
// Shared-memory rings: one POSIX shm segment per topic, one writer, many readers, newest wins.
//
// A segment ("/holo.<prefix>.<topic with '/' -> '.'>" in /dev/shm) holds a header (magic, layout
// version, type name/version/hash, slot size and count, owner and writer pids), a reader table and
// `slot_count` slots. The launcher creates it (create_segment), one Writer and any number of
// Readers attach to it. Anyone who disagrees on the type, its version, its hash or the layout
// refuses to attach with a message naming both sides.
//
// How a frame travels (the index arithmetic, see ring.cpp for the proofs in comments):
//
//     control.latest = (seq << 16) | slot        seq = publish counter, 1, 2, 3, ... (never reused)
//
//     slot:     0        1        2        3        4
//     seq:    [ 7 ]    [ W ]    [ 9 ]    [ 5 ]    [ 8 ]        W = being written (kWriting)
//     pins:    r1                 r0,r2                        reader pins (a slot index each)
//                        ^writer           ^free    ^free
//     latest = (9 << 16) | 2
//
//   Writer (acquire): pick a slot that is neither `latest` nor pinned (the most recently written
//   such slot, whose pages are still in cache), store seq = W, then look at the pins again; if a
//   reader pinned it in between, put the old seq back and try another.
//   commit: slot.seq = ++published; latest = (seq, slot); bump the futex word; wake sleepers.
//   Reader: read latest (S, s), pin s, then check slot[s].seq == S. Pin-then-check on the reader
//   and mark-then-check on the writer (both seq_cst) mean at least one side sees the other: the
//   writer never writes a slot a reader is reading, and a reader never delivers a slot that is
//   being written (torn frames are impossible, not merely detected). A writer killed mid-frame
//   leaves seq = W and `latest` unchanged, so that frame is never delivered.
//
// Slot count rule: slot_count >= 2 + (the number of Samples all readers hold at the same time).
// One slot is `latest`, one is being written, every held Sample pins one. With a reader holding
// one Sample at a time that is readers + 2 (recommended_slot_count()); note `s = r.wait(...)` on a
// held `s` holds two while wait() runs (destroy or release() the old one first, or count it).
// If the rule is broken the live writer still never blocks: acquire() returns an empty span and
// counts a drop. A dead reader's pins cost a slot until the writer sweeps them (at once when it
// finds no free slot, else every 250 ms).
//
// Live mode: the writer never waits for readers; a reader that falls behind gets the newest frame
// and missed() counts the frames it skipped. Lockstep mode (deterministic replay): before the
// writer fills frame N+1, every attached lockstep reader must have taken frame N (wait() delivered
// it); the reader may keep processing N under its pin while the writer fills N+1 (one frame of
// pipelining, no frame ever dropped). Dead readers (pid gone, or pid reused: the process start time
// is recorded too) lose their pins and lockstep claims; the writer sweeps them.
//
// Wake-up: readers sleep in FUTEX_WAIT (shared, not PRIVATE) on a 32-bit word the writer bumps on
// every commit; the writer only makes the FUTEX_WAKE syscall when some reader is asleep.
//
// Corrupt segments: attach() checks every header field (magic, layout version, header size,
// slot count, size, stride, offsets, total size against the mapping, topic, type) and keeps its
// own copy of the geometry, so a header overwritten later cannot move a slot. Every take checks
// the header against that copy, `latest` (slot index < slot count, seq <= published), the slot's
// seq and size, and the reader's own table entry (owner, mode, pins) before it touches a slot;
// what fails is a Fault (fault(), counted in faults(), logged with a throttle). The reader
// delivers nothing and sleeps until the next commit or its deadline; its own entry is repaired.
// No corrupt value makes a reader index out of bounds, spin, or outlive its deadline. A writer
// that takes a segment over continues the publish counter from the seq `latest` and its slot
// record agree on (else from `published`) and clears slot records beyond it; its own counter,
// not `published`, numbers its frames. An entry without an owner holds no lockstep claim.
//
// Deadlines: every wait here has one (Reader::wait's timeout, WriterOptions::lockstep_timeout).
// An expired lockstep wait is counted (Writer::lockstep_timeouts(), TopicStats::writer_timeouts)
// and logged with a throttle naming the topic and the lockstep reader(s) it waited for; an
// expired reader wait is counted (Reader::timeouts(), TopicStats::reader_timeouts), and logged
// with a throttle when it lasted at least kLogWaitsFrom (shorter waits are polls by design).
//
// Failure policy: resource problems (no segment, type mismatch, no space) come back as Result;
// misuse of the API (commit without acquire, committing more bytes than the slot) is a HOLO_CHECK.
// Nothing here throws or exits.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "msgs/message.hpp"
#include "shared/core/result.hpp"
#include "shared/shm/shm.hpp"

namespace holo::ring {

/// Layout version of the segment; bump on any change to the header, reader table or slot records.
inline constexpr uint32_t kLayoutVersion = 2;
/// Reader table size (attached readers per topic, across all processes).
inline constexpr uint32_t kMaxReaders = 32;
/// How many Samples one Reader may hold at the same time (e.g. previous + current frame).
inline constexpr uint32_t kPinsPerReader = 4;
inline constexpr uint32_t kMinSlots = 3;
inline constexpr uint32_t kMaxSlots = 1024;
/// Expired reader waits at least this long are logged (throttled); shorter ones only counted.
inline constexpr std::chrono::milliseconds kLogWaitsFrom{1000};

/// Identity of the message type a topic carries.
struct TypeId {
    std::string name;      ///< e.g. "holo/RgbdFrame" (msgs::*::kTypeName)
    uint32_t version = 0;  ///< msgs::*::kVersion
    uint64_t hash = 0;     ///< msgs::type_hash<M>()
    bool operator==(const TypeId&) const = default;
    /// "holo/RgbdFrame v1"
    std::string str() const;
};

template <msgs::Message M>
TypeId type_id() {
    return TypeId{std::string(M::kTypeName), uint32_t{M::kVersion}, msgs::type_hash<M>()};
}

/// What the launcher creates for one topic.
struct TopicSpec {
    std::string topic;        ///< "cam0/rgbd": [A-Za-z0-9_-] and '/', no leading/trailing '/'
    TypeId type;
    size_t slot_size = 0;     ///< payload bytes per slot (>= the largest message published)
    uint32_t slot_count = 0;  ///< kMinSlots..kMaxSlots, see the slot count rule above
};

/// readers * samples_held_per_reader + 2, at least kMinSlots.
uint32_t recommended_slot_count(uint32_t readers, uint32_t samples_held_per_reader = 1);

/// "/holo.<prefix>.<topic, '/' -> '.'>"; an error names a bad character or a too-long name.
/// prefix: [A-Za-z0-9_-], unique per launch (or per test) so concurrent launches never collide.
Result<std::string> segment_name(std::string_view prefix, std::string_view topic);

/// Bytes the segment of `spec` occupies in /dev/shm (header, tables and slots, page-rounded).
uint64_t segment_bytes(const TopicSpec& spec);

/// Creates (and initialises) the segment for `spec`, owned by the calling process (the launcher).
/// An existing segment whose owner and writer are dead (stale, from a crashed launch) is reclaimed;
/// one whose owner or writer is alive is refused, naming the pid; an existing one owned by this
/// process with the same spec is accepted as is. Checks the size against free space in /dev/shm.
/// `access`: owner-only (0600, whatever the umask) by default, or shared with one group (0660),
/// see shm::ShmAccess.
/// Thread-safety: any thread; concurrent creates of one topic: one wins, the others are refused.
Result<void> create_segment(std::string_view prefix, const TopicSpec& spec,
                            const shm::ShmAccess& access = {});

/// Unlinks the segment (processes that have it mapped keep their mapping). A missing one is ok.
Result<void> remove_segment(std::string_view prefix, std::string_view topic);

/// Free bytes in /dev/shm (statvfs, for unprivileged users).
Result<uint64_t> shm_free_bytes();

/// Fails, with the totals, when the segments of `specs` do not fit into free /dev/shm space.
Result<void> check_shm_space(std::span<const TopicSpec> specs);

/// Snapshot of a topic for `holo topic list/hz` (read-only; does not attach).
struct TopicStats {
    std::string topic;
    std::string segment;            ///< shm name
    TypeId type;
    size_t slot_size = 0;
    uint32_t slot_count = 0;
    int32_t owner_pid = 0;          ///< launcher that created it
    int32_t writer_pid = 0;         ///< 0 = no writer attached
    bool writer_alive = false;
    uint64_t published = 0;         ///< frames committed since creation (survives writer restarts)
    int64_t last_publish_ns = 0;    ///< CLOCK_MONOTONIC of the last commit, 0 = none yet
    uint64_t writer_drops = 0;      ///< live acquire() found no free slot (slot count rule broken)
    uint32_t readers_attached = 0;  ///< live entries in the reader table
    uint32_t lockstep_readers = 0;
    uint64_t delivered = 0;         ///< sums over attached readers
    uint64_t missed = 0;
    uint64_t torn_discarded = 0;
    uint64_t writer_timeouts = 0;   ///< lockstep waits of the writer that expired
    uint64_t reader_timeouts = 0;   ///< sums over attached readers: waits that expired
    uint64_t reader_faults = 0;     ///< sums over attached readers: corrupt records refused
    /// list_topics(prefix, true) only: non-empty when the segment cannot be attached (a corrupt
    /// header, another layout version): the error, naming the field. Only topic and segment are
    /// set then (owner_pid 0 does not mean that the owner is gone).
    std::string problem;
};
Result<TopicStats> topic_stats(std::string_view prefix, std::string_view topic);
/// Every segment of `prefix` found in /dev/shm (sorted by topic). One that cannot be attached is
/// left out, or with `unreadable` listed with `problem` saying why (`holo topic list`).
Result<std::vector<TopicStats>> list_topics(std::string_view prefix, bool unreadable = false);

enum class Mode { kLive, kLockstep };

/// What a reader found wrong with a segment it is attached to.
enum class FaultKind : uint32_t {
    kNone = 0,
    kHeader,       ///< an immutable header field changed after attach (slot count, size, ...)
    kLatest,       ///< `latest` names a slot >= slot count, or a seq beyond `published`
    kSlot,         ///< the slot's record disagrees with `latest` (seq) or is out of range (size)
    kReaderTable,  ///< this reader's entry was overwritten (pins, owner, mode, reader_high); repaired
};
/// "header", "latest", "slot", "reader table" ("none" for kNone).
const char* fault_kind_name(FaultKind k);

/// A corrupt record, as the reader saw it: the kind and a message naming the topic, the field,
/// what was expected and what was found.
struct Fault {
    FaultKind kind = FaultKind::kNone;
    std::string message;
    explicit operator bool() const { return kind != FaultKind::kNone; }
};

namespace detail {
struct Segment;  // a mapped segment (ring.cpp)
struct ReaderState;
struct WriterState;
}  // namespace detail

/// Publish-side record of a frame, as a reader sees it.
struct FrameInfo {
    uint64_t seq = 0;         ///< ring publish counter (1 = first frame ever on this segment)
    int64_t publish_ns = 0;   ///< CLOCK_MONOTONIC at commit
    size_t size = 0;          ///< bytes committed
};

class Sample;
namespace detail {
Sample make_sample(const std::byte* data, FrameInfo info, std::atomic<uint32_t>* pin);
}  // namespace detail

/// A delivered frame, read in place (zero-copy). The slot stays pinned, so the writer does not
/// reuse it, until the Sample is destroyed or release()d. Move-only. Release Samples before
/// their Reader; one that outlives it stays valid, but then the Reader's mapping and table entry
/// are kept until the process exits (and a warning is logged).
/// Thread-safety: a Sample may be read and released from any thread, one at a time.
class Sample {
public:
    Sample() = default;
    Sample(Sample&& o) noexcept;
    Sample& operator=(Sample&& o) noexcept;
    Sample(const Sample&) = delete;
    Sample& operator=(const Sample&) = delete;
    ~Sample() { release(); }

    std::span<const std::byte> data() const { return {data_, info_.size}; }
    size_t size() const { return info_.size; }
    uint64_t seq() const { return info_.seq; }
    int64_t publish_ns() const { return info_.publish_ns; }
    const FrameInfo& info() const { return info_; }
    bool valid() const { return pin_ != nullptr; }
    /// Unpins the slot now (idempotent).
    void release();

private:
    friend class Reader;
    friend Sample detail::make_sample(const std::byte*, FrameInfo, std::atomic<uint32_t>*);
    Sample(const std::byte* data, FrameInfo info, std::atomic<uint32_t>* pin)
        : data_(data), info_(info), pin_(pin) {}
    const std::byte* data_ = nullptr;
    FrameInfo info_;
    std::atomic<uint32_t>* pin_ = nullptr;
};

/// One attached reader (one entry in the segment's reader table).
/// Thread-safety: one thread at a time per Reader (wait/latest/copy_* are not concurrent-safe on
/// the same object); different Readers, in any threads or processes, are independent.
class Reader {
public:
    /// Attaches to an existing segment. Fails when it is missing, when the type/version/hash or
    /// the layout version disagree ("topic cam0/rgbd holds holo/RgbdFrame v1, reader expects
    /// holo/MaskFrame v1"), or when the reader table is full (dead entries are swept first).
    static Result<Reader> open(std::string_view prefix, std::string_view topic, const TypeId& type,
                               Mode mode = Mode::kLive);
    Reader(Reader&&) noexcept;
    Reader& operator=(Reader&&) noexcept;
    ~Reader();  ///< detaches (frees the table entry and any lockstep claim, see Sample)

    /// The next unread frame, sleeping (futex) up to `timeout` for one. If frames were published
    /// since the last delivery, the newest wins and missed() grows by the ones skipped. The first
    /// call after open() returns the latest frame at once if there is one (late joiner). nullopt on
    /// timeout. HOLO_CHECK: more than kPinsPerReader Samples held.
    std::optional<Sample> wait(std::chrono::nanoseconds timeout);
    /// The newest frame, delivered before or not, without blocking (nullopt only before the first
    /// publish, or in the rare case every retry lost a race with a fast writer). Counts as a
    /// delivery: missed() and, in lockstep, the claim advance as for wait().
    std::optional<Sample> latest();
    /// Copy-out variants: the frame is copied into `out` (resized to the frame size) and unpinned
    /// before returning. Same semantics as wait()/latest().
    std::optional<FrameInfo> wait_copy(std::vector<std::byte>& out,
                                       std::chrono::nanoseconds timeout);
    std::optional<FrameInfo> copy_latest(std::vector<std::byte>& out);

    /// Frames skipped because a newer one had arrived (live mode; 0 in lockstep unless attached
    /// mid-stream or the writer timed out on this reader).
    uint64_t missed() const;
    uint64_t delivered() const;
    /// Pin attempts that lost a race with the writer and were retried (a frame is never delivered
    /// torn; this counts the discarded attempts).
    uint64_t torn_discarded() const;
    /// Seq of the last delivered frame (0 = none yet).
    uint64_t last_seq() const;
    /// The corrupt record the last wait()/latest() found (kind kNone when it found none). A wait
    /// that meets one sleeps until the next commit or its deadline and returns nullopt.
    const Fault& fault() const;
    /// Takes that met a corrupt record (each counted once per wait()/latest() call).
    uint64_t faults() const;
    /// wait() calls whose deadline expired without a frame.
    uint64_t timeouts() const;

    size_t slot_size() const;
    uint32_t slot_count() const;
    Mode mode() const;
    const TypeId& type() const;
    const std::string& topic() const;

private:
    explicit Reader(std::unique_ptr<detail::ReaderState> s);
    std::optional<Sample> take(bool block, std::chrono::nanoseconds timeout, bool any);
    std::unique_ptr<detail::ReaderState> s_;
};

struct WriterOptions {
    /// Lockstep only: how long acquire() waits for lockstep readers before giving up (empty span).
    std::chrono::nanoseconds lockstep_timeout = std::chrono::seconds(5);
    /// Optional external stop flag (e.g. the node's stop request), polled while acquire() waits.
    const std::atomic<bool>* stop_flag = nullptr;
    /// Continue the capture seq (msgs::Header::seq, the first field of every message) of a writer
    /// that took the segment over: when the first frame this writer commits carries a seq below
    /// the newest one on the segment (a respawned source counting from 0 again), every frame it
    /// commits gets seq + (newest + 1 - first), so seq pairing never sees a seq twice. A first
    /// frame at or past the newest (a filter passing the seq of its newest input on, which its
    /// previous instance may have published already) is left as it is.
    bool continue_seq = false;
};

/// The single writer of a topic. A second live writer is refused (naming its pid); a dead
/// writer's segment is taken over (hot restart: the publish counter continues, a frame the dead
/// writer left half-written is discarded).
/// Thread-safety: one thread at a time, except request_stop() (any thread, async-signal-safe).
class Writer {
public:
    static Result<Writer> open(std::string_view prefix, std::string_view topic, const TypeId& type,
                               WriterOptions options = {});
    Writer(Writer&&) noexcept;
    Writer& operator=(Writer&&) noexcept;
    ~Writer();  ///< abandons an uncommitted slot and detaches (the segment and latest frame stay)

    /// A free slot to fill in place, slot_size() bytes. Live mode never blocks: empty span when
    /// every other slot is pinned (counted in drops()). With lockstep readers attached, waits
    /// (futex) until each took the previous frame; empty span on timeout or stop. Calling it
    /// again before commit() returns the same slot.
    std::span<std::byte> acquire();
    std::span<std::byte> acquire(std::chrono::nanoseconds lockstep_timeout);
    /// Publishes the first `bytes` of the acquired slot; returns the frame's seq.
    /// HOLO_CHECK: no slot acquired, or bytes > slot_size().
    uint64_t commit(size_t bytes);
    /// Copy path: acquire + memcpy + commit. False when no slot (see acquire) or size > slot_size().
    bool publish(const void* data, size_t size);

    /// Makes a waiting acquire() return an empty span now and every later one too.
    void request_stop();

    uint64_t published() const;  ///< seq of the last committed frame (segment-wide counter)
    uint64_t drops() const;      ///< acquire() calls that returned empty (no slot, timeout, stop)
    /// Lockstep waits whose deadline expired (each also counted in drops()).
    uint64_t lockstep_timeouts() const;
    /// The newest frame committed on the segment (by this writer or one before it, e.g. a node
    /// that was respawned), read-only; valid until this writer's next commit(). Empty before the
    /// first publish or when the segment's record of it is corrupt.
    std::span<const std::byte> last_frame() const;
    /// msgs::Header::seq of last_frame(); nullopt when there is none or it is shorter than a Header.
    std::optional<uint64_t> last_header_seq() const;
    /// What continue_seq adds to every committed frame's seq (0 until it decided, or when off).
    uint64_t seq_offset() const;
    uint32_t lockstep_readers() const;  ///< attached lockstep readers right now
    size_t slot_size() const;
    uint32_t slot_count() const;
    const TypeId& type() const;
    const std::string& topic() const;

private:
    explicit Writer(std::unique_ptr<detail::WriterState> s);
    std::unique_ptr<detail::WriterState> s_;
};

/// Typed wrappers: the slot starts with the fixed struct M (planes follow, see msgs/message.hpp).
template <msgs::Message M>
class TypedSample {
public:
    explicit TypedSample(Sample s) : s_(std::move(s)) {}
    const M& msg() const { return *reinterpret_cast<const M*>(s_.data().data()); }
    const M* operator->() const { return &msg(); }
    const void* base() const { return s_.data().data(); }  ///< for msgs::plane_row
    const Sample& sample() const { return s_; }
    Sample& sample() { return s_; }

private:
    Sample s_;
};

/// Thread-safety: as Reader.
template <msgs::Message M>
class TypedReader {
public:
    static Result<TypedReader> open(std::string_view prefix, std::string_view topic,
                                    Mode mode = Mode::kLive) {
        auto r = Reader::open(prefix, topic, type_id<M>(), mode);
        if (!r) return r.error();
        return TypedReader(std::move(r).value());
    }
    /// Frames shorter than sizeof(M) are dropped (counted in short_frames()).
    std::optional<TypedSample<M>> wait(std::chrono::nanoseconds timeout) {
        return typed(r_.wait(timeout));
    }
    std::optional<TypedSample<M>> latest() { return typed(r_.latest()); }
    uint64_t short_frames() const { return short_frames_; }
    Reader& raw() { return r_; }

private:
    explicit TypedReader(Reader r) : r_(std::move(r)) {}
    std::optional<TypedSample<M>> typed(std::optional<Sample> s) {
        if (!s) return std::nullopt;
        if (s->size() < sizeof(M)) {
            ++short_frames_;
            return std::nullopt;
        }
        return TypedSample<M>(std::move(*s));
    }
    Reader r_;
    uint64_t short_frames_ = 0;
};

/// Thread-safety: as Writer.
template <msgs::Message M>
class TypedWriter {
public:
    static Result<TypedWriter> open(std::string_view prefix, std::string_view topic,
                                    WriterOptions options = {}) {
        auto w = Writer::open(prefix, topic, type_id<M>(), options);
        if (!w) return w.error();
        if (w->slot_size() < sizeof(M))
            return make_error("topic {}: slot size {} is smaller than {} ({} bytes)", topic,
                              w->slot_size(), M::kTypeName, sizeof(M));
        return TypedWriter(std::move(w).value());
    }
    /// The slot as an M followed by free bytes for planes; nullptr when acquire() is empty.
    /// The fixed struct is zeroed. Fill it, lay planes out, then commit(total bytes).
    M* acquire() {
        slot_ = w_.acquire();
        if (slot_.empty()) return nullptr;
        std::memset(slot_.data(), 0, sizeof(M));
        return reinterpret_cast<M*>(slot_.data());
    }
    std::span<std::byte> slot() const { return slot_; }
    uint64_t commit(size_t bytes = sizeof(M)) { return w_.commit(bytes); }
    /// Copy path for messages without planes.
    bool publish(const M& m) { return w_.publish(&m, sizeof(M)); }
    Writer& raw() { return w_; }

private:
    explicit TypedWriter(Writer w) : w_(std::move(w)) {}
    Writer w_;
    std::span<std::byte> slot_;
};

}  // namespace holo::ring
