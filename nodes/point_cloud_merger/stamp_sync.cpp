#include "nodes/point_cloud_merger/stamp_sync.hpp"

#include <climits>

namespace holo::merger {

StampSync::StampSync(const StampSyncOptions& o, int64_t start_ns) : o_(o) { last_seen_.fill(start_ns); }

StampSync::Offer StampSync::offer(int camera, int64_t stamp_ns, int64_t arrived_ns) {
    if (camera < 0 || camera > 3 || !o_.expected[size_t(camera)]) return Offer::kIgnored;
    last_seen_[size_t(camera)] = arrived_ns;
    if (!open_) {
        open_ = true;
        s0_ = stamp_ns;
        t0_ = arrived_ns;
        member_ = {};
        member_[size_t(camera)] = true;
        return Offer::kOpened;
    }
    if (stamp_ns < s0_ - o_.tolerance_ns) {
        ++stale_;
        return Offer::kStale;
    }
    member_[size_t(camera)] = true;
    return Offer::kJoined;
}

bool StampSync::live(int camera, int64_t now_ns) const {
    return o_.expected[size_t(camera)] && now_ns - last_seen_[size_t(camera)] <= o_.dead_after_ns;
}

int64_t StampSync::deadline_at_ns() const { return open_ ? t0_ + o_.deadline_ns : INT64_MAX; }

int StampSync::first_missing(int64_t now_ns) const {
    if (!open_) return -1;
    for (int c = 0; c < 4; ++c)
        if (live(c, now_ns) && !member_[size_t(c)]) return c;
    return -1;
}

StampSync::Decision StampSync::poll(int64_t now_ns) {
    Decision d;
    if (!open_) return d;
    bool live_complete = true, all = true;
    for (int c = 0; c < 4; ++c) {
        if (!o_.expected[size_t(c)]) continue;
        const bool m = member_[size_t(c)];
        all = all && m;
        if (!m && live(c, now_ns)) live_complete = false;
    }
    if (!live_complete && now_ns < t0_ + o_.deadline_ns) return d;
    d.merge = true;
    d.complete = all;
    for (int c = 0; c < 4; ++c) {
        if (!o_.expected[size_t(c)]) continue;
        d.chosen[size_t(c)] = member_[size_t(c)];
        d.missing[size_t(c)] = !member_[size_t(c)];
        if (d.missing[size_t(c)]) ++missing_[size_t(c)];
    }
    ++(all ? complete_sets_ : partial_sets_);
    open_ = false;
    member_ = {};
    return d;
}

}  // namespace holo::merger
