#pragma once
// The bag backend: replays the msgs::RgbdFrame slots of one recorded topic (a holo bag, shared/bag)
// byte for byte, so the recorded seq, stamps and calibration reach the pipeline unchanged. A reader
// thread walks the bag (shared/bag read_slots) into a small bounded queue; grab() pops and, in
// real-time mode, waits until the frame's recorded log time (relative to the first) has come.
// Looping restarts the walk; the first frame after a restart carries msgs::kFlagRestart.

#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "nodes/camera_driver/camera_backend.hpp"

namespace holo::camera_driver {

struct BagConfig {
    std::string path;
    std::string topic = "cam0/rgbd";  ///< recorded ring topic to replay
    bool loop = true;
    bool realtime = true;             ///< pace by recorded log times; false: as fast as the node's rate_hz
    double speed = 1.0;               ///< real-time factor
};

class BagBackend final : public CameraBackend {
public:
    explicit BagBackend(BagConfig cfg) : cfg_(std::move(cfg)) {}
    ~BagBackend() override;
    Result<void> open() override;
    msgs::CameraInfo camera_info() const override { return info_; }
    size_t frame_bytes() const override { return frame_bytes_; }
    bool self_paced() const override { return cfg_.realtime; }
    GrabOutcome grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) override;
    std::string describe() const override;

private:
    struct Item {
        uint64_t log_time = 0;
        std::vector<std::byte> bytes;
        bool restart = false;
        bool end = false;
    };
    void reader_loop();
    BagConfig cfg_;
    msgs::CameraInfo info_{};
    size_t frame_bytes_ = 0;
    std::thread thread_;
    std::mutex mu_;
    std::condition_variable cv_;
    std::deque<Item> queue_;
    bool stop_ = false;
    std::string reader_error_;
    std::optional<Item> pending_;  ///< popped but not yet due (real-time pacing across grab() calls)
    // Pacing: the wall time that corresponds to the first frame of the current pass.
    bool have_origin_ = false;
    uint64_t origin_log_ = 0;
    std::chrono::steady_clock::time_point origin_wall_{};
    uint64_t frames_ = 0;
};

}  // namespace holo::camera_driver
