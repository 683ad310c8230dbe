#pragma once
// Decides when a stream's temporal state must be thrown away: the frame size changed, the camera
// restarted (msgs::kFlagRestart), or the sequence jumped (seq went backwards, as when a bag loops,
// or skipped more than `max_gap` frames). A small skip is normal in live mode (a ring reader
// that falls behind gets the newest frame) and keeps the state: the flow bridges it.
// Used by every node that keeps per-stream temporal state (background_subtractor,
// temporal_depth_filter). Header-only, no logging: the caller logs the reason.

#include <cstdint>
#include <string_view>

namespace holo::seq {

enum class Reinit : uint8_t { kNone, kFirst, kSize, kRestart, kSeqJump };

inline std::string_view reinit_name(Reinit r) {
    switch (r) {
        case Reinit::kNone: return "none";
        case Reinit::kFirst: return "first frame";
        case Reinit::kSize: return "frame size changed";
        case Reinit::kRestart: return "camera restarted";
        case Reinit::kSeqJump: return "sequence jumped";
    }
    return "?";
}

class SequenceGuard {
public:
    explicit SequenceGuard(uint64_t max_gap = 30) : max_gap_(max_gap) {}
    /// Call once per frame; returns why the state must be reset before processing it.
    Reinit check(int width, int height, uint64_t seq, bool restart_flag) {
        Reinit r = Reinit::kNone;
        if (!started_) {
            r = Reinit::kFirst;
        } else if (width != width_ || height != height_) {
            r = Reinit::kSize;
        } else if (seq <= seq_ || seq - seq_ > max_gap_) {
            r = Reinit::kSeqJump;
        } else if (restart_flag) {
            r = Reinit::kRestart;
        }
        started_ = true;
        width_ = width;
        height_ = height;
        seq_ = seq;
        return r;
    }
    /// The next check() reports kFirst.
    void forget() { started_ = false; }

private:
    uint64_t max_gap_;
    bool started_ = false;
    int width_ = 0, height_ = 0;
    uint64_t seq_ = 0;
};

}  // namespace holo::seq
