#pragma once
// A node's status segment: a small shm object the launcher creates per node
// ("/holo-node.<prefix>.<node>") and the node fills: readiness, a heartbeat, frame and drop
// counters, per-step timings and per-port counters. The launcher reads it for `holo node list`
// and readiness waits; the node never reads it back.
//
// Every field the node updates while running is an atomic written with relaxed order (one
// writer); step and port names are written before the count that makes them visible (release),
// so a reader that loads the count with acquire sees whole names. Values of different fields may
// come from different frames; that is fine for a status display.
// Layout rule: bump kStatusVersion on any change below.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "shared/core/result.hpp"

namespace holo::node_status {

inline constexpr uint32_t kStatusMagic = 0x484e5354;  // "HNST"
inline constexpr uint32_t kStatusVersion = 4;
inline constexpr int kMaxSteps = 12;
inline constexpr int kMaxPorts = 16;

/// kFailed: the node's constructor declared that its start-up failed (NodeContext::fail_start);
/// fail_reason says why, and the process exits with kExitStartFailed.
enum class State : uint32_t { kStarting = 0, kReady = 1, kStopping = 2, kFailed = 3 };
inline constexpr size_t kFailReasonBytes = 256;
inline constexpr size_t kNoteBytes = 128;

struct PortCounters {
    char name[32];
    char topic[96];
    uint32_t direction;               ///< 0 in, 1 out
    uint32_t reserved;
    std::atomic<uint64_t> count;      ///< frames received (in) or published (out)
    std::atomic<uint64_t> missed;     ///< in: skipped by newest-wins; out: no free slot
    std::atomic<uint64_t> rejected;   ///< in: shorter than the fixed struct
};

struct Status {
    uint32_t magic;
    uint32_t version;
    /// The `holo launch` that created the segment (pid and shm::ProcessId start time), written
    /// before any node starts: a segment whose launcher is gone is stale, and any later start
    /// of a launch removes it (launch::reclaim_stale_launches).
    int32_t launcher_pid;
    uint32_t reserved0;
    uint64_t launcher_start_ticks;
    std::atomic<int32_t> pid;
    std::atomic<uint32_t> state;          ///< State
    std::atomic<int64_t> heartbeat_ns;    ///< CLOCK_MONOTONIC of the last loop iteration or wait slice
    /// While the node blocks in a bounded wait it cannot beat in (a lockstep publisher waiting for
    /// its readers): the wait's end, CLOCK_MONOTONIC; 0 otherwise. The watchdog counts silence
    /// from the later of this and heartbeat_ns, so a legitimate wait is no stall and a node
    /// frozen inside one is still caught.
    std::atomic<int64_t> busy_until_ns;
    std::atomic<int64_t> ready_ns;
    std::atomic<uint64_t> frames;         ///< spin_once() calls that did work
    std::atomic<uint64_t> dropped;        ///< NodeContext::count_dropped + rejected inputs
    std::atomic<uint64_t> exceptions;     ///< exceptions that escaped spin_once()
    std::atomic<uint32_t> step_count;
    std::atomic<uint32_t> port_count;
    char step_name[kMaxSteps][24];
    std::atomic<double> step_last_ms[kMaxSteps];
    std::atomic<double> step_mean_ms[kMaxSteps];  ///< exponential mean, alpha 0.1
    std::atomic<double> total_last_ms;
    std::atomic<double> total_mean_ms;
    PortCounters ports[kMaxPorts];
    /// NUL-terminated, written before state becomes kFailed (release).
    char fail_reason[kFailReasonBytes];
    /// The node's own one-line status (NodeContext::set_note, e.g. the tracer's quality level),
    /// NUL-terminated. A seqlock: note_seq is odd while the node writes the text, so a reader that
    /// sees the same even value before and after copying it has whole text.
    std::atomic<uint32_t> note_seq;
    char note[kNoteBytes];
};

/// "/holo-node.<prefix>.<node>"
std::string segment_name(std::string_view prefix, std::string_view node);
/// The node's note (NodeContext::set_note), read under its seqlock; "" when none was set or the
/// node was writing it at each of three tries.
std::string read_note(const Status& st);
/// Zeroes the record for the next process of the node (a spawn or respawn), all but the note's
/// seqlock count, which moves on to its next even value.
void clear_for_start(Status& st);
/// Bytes of the object (page-rounded sizeof(Status)).
size_t segment_bytes();

}  // namespace holo::node_status
