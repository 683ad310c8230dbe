#pragma once
// Capture-set assembly for live cameras (`sync: stamp`): which camera frames make one merged
// cloud, and when. Pure logic on stamps and arrival times (no rings, no clock), so the policy is
// tested with synthetic stamps (tests/stamp_sync_test.cpp).
//
// Policy:
// - The first frame that arrives while no set is open opens one: its stamp s0 is the set's
//   capture time, its arrival t0 starts the deadline (t0 + deadline). Later frames never move
//   the deadline, so a streaming camera cannot hold a set open.
// - A camera's frame belongs to the open set when its stamp is not older than s0 - tolerance
//   (a frame captured earlier belongs to a capture already merged or given up: stale, dropped).
//   A camera that delivers again before the set is merged replaces its member with the newer
//   frame (the freshest view of the same set).
// - The set is merged as soon as every live camera has a member (complete), or when the
//   deadline expires (then with what is there; every expected camera without a member counts
//   as missing once). A partial set is therefore never published while a complete one can
//   still form within the deadline.
// - A camera is live while it delivered a frame within `dead_after` (cameras never seen count
//   from the assembler's start). The set does not wait for a dead camera, but it is still
//   counted missing in every set it is absent from.

#include <array>
#include <cstddef>
#include <cstdint>

namespace holo::merger {

struct StampSyncOptions {
    std::array<bool, 4> expected{true, true, true, true};
    int64_t deadline_ns = 25'000'000;
    int64_t tolerance_ns = 20'000'000;
    int64_t dead_after_ns = 2'000'000'000;
};

/// Thread-safety: one thread.
class StampSync {
public:
    enum class Offer {
        kOpened,    ///< the frame opened a new set
        kJoined,    ///< the frame joined (or refreshed its camera in) the open set
        kStale,     ///< captured before the open set (stamp < s0 - tolerance): do not keep it
        kIgnored,   ///< camera not expected
    };
    struct Decision {
        bool merge = false;
        bool complete = false;              ///< every expected camera has a member
        std::array<bool, 4> chosen{};       ///< members to merge
        std::array<bool, 4> missing{};      ///< expected cameras without a member
    };

    StampSync(const StampSyncOptions& o, int64_t start_ns);

    /// A frame of `camera` captured at `stamp_ns` arrived at `arrived_ns`.
    Offer offer(int camera, int64_t stamp_ns, int64_t arrived_ns);
    /// At `now_ns`: merge the open set now? On merge the set is closed (its members are used;
    /// the missing counters grow).
    Decision poll(int64_t now_ns);

    bool open() const { return open_; }
    /// Would a frame captured at `stamp_ns` be stale for the open set (see offer())?
    bool stale(int64_t stamp_ns) const { return open_ && stamp_ns < s0_ - o_.tolerance_ns; }
    /// When the open set's deadline expires (INT64_MAX when none is open).
    int64_t deadline_at_ns() const;
    /// An expected, live camera without a member in the open set (the one to wait on), or -1
    /// (also when no set is open).
    int first_missing(int64_t now_ns) const;
    bool live(int camera, int64_t now_ns) const;
    uint64_t missing_count(int camera) const { return missing_[size_t(camera)]; }
    uint64_t stale_count() const { return stale_; }
    uint64_t complete_sets() const { return complete_sets_; }
    uint64_t partial_sets() const { return partial_sets_; }

private:
    StampSyncOptions o_;
    std::array<int64_t, 4> last_seen_{};
    std::array<bool, 4> member_{};
    bool open_ = false;
    int64_t s0_ = 0;
    int64_t t0_ = 0;
    std::array<uint64_t, 4> missing_{};
    uint64_t stale_ = 0;
    uint64_t complete_sets_ = 0;
    uint64_t partial_sets_ = 0;
};

}  // namespace holo::merger
