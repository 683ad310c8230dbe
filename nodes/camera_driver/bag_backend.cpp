#include "nodes/camera_driver/bag_backend.hpp"

#include <cstring>

#include <fmt/format.h>

#include "shared/bag/bag.hpp"

namespace holo::camera_driver {
namespace {
constexpr size_t kQueueDepth = 4;
}

BagBackend::~BagBackend() {
    {
        std::lock_guard lk(mu_);
        stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
}

Result<void> BagBackend::open() {
    auto reader = bag::mcap::Reader::open(cfg_.path);
    if (!reader) return make_error("{}: {}", cfg_.path, reader.error().message);
    // The first slot of the topic gives the calibration and size (and proves the topic exists).
    const auto want = bag::slot_type_of<msgs::RgbdFrame>();
    bool found = false;
    std::string other_type;
    auto r = bag::read_slots(*reader, [&](const bag::SlotMessage& m) {
        if (m.topic != cfg_.topic) return true;
        if (!(m.type == want)) {
            other_type = fmt::format("{} v{}", m.type.name, m.type.version);
            return false;
        }
        if (m.slot.size() < sizeof(msgs::RgbdFrame)) return true;
        msgs::RgbdFrame f;
        std::memcpy(&f, m.slot.data(), sizeof(f));
        info_ = f.info;
        frame_bytes_ = std::max<size_t>(bag::slot_bytes(*m.channel), msgs::rgbd_frame_size(f.info.width, f.info.height));
        found = true;
        return false;
    });
    if (!r) return make_error("{}: {}", cfg_.path, r.error().message);
    if (!other_type.empty())
        return make_error("{}: topic {} holds {}, not {} v{}", cfg_.path, cfg_.topic, other_type, want.name, want.version);
    if (!found) return make_error("{}: no RgbdFrame slots on topic {}", cfg_.path, cfg_.topic);
    thread_ = std::thread([this] { reader_loop(); });
    return ok();
}

void BagBackend::reader_loop() {
    bool restart = false;
    for (;;) {
        auto reader = bag::mcap::Reader::open(cfg_.path);
        if (!reader) {
            std::lock_guard lk(mu_);
            reader_error_ = reader.error().message;
            queue_.push_back(Item{0, {}, false, true});
            cv_.notify_all();
            return;
        }
        auto r = bag::read_slots(*reader, [&](const bag::SlotMessage& m) {
            if (m.topic != cfg_.topic) return true;
            Item it;
            it.log_time = m.log_time;
            it.bytes.resize(m.slot.size());
            std::memcpy(it.bytes.data(), m.slot.data(), m.slot.size());
            it.restart = restart;
            restart = false;
            std::unique_lock lk(mu_);
            cv_.wait(lk, [&] { return stop_ || queue_.size() < kQueueDepth; });
            if (stop_) return false;
            queue_.push_back(std::move(it));
            cv_.notify_all();
            return true;
        });
        std::lock_guard lk(mu_);
        if (stop_) return;
        if (!r) reader_error_ = r.error().message;
        if (!r || !cfg_.loop) {
            queue_.push_back(Item{0, {}, false, true});
            cv_.notify_all();
            return;
        }
        restart = true;
    }
}

GrabOutcome BagBackend::grab(std::span<std::byte> slot, std::chrono::milliseconds timeout) {
    GrabOutcome out;
    Item it;
    if (pending_) {
        it = std::move(*pending_);
        pending_.reset();
    } else {
        std::unique_lock lk(mu_);
        if (!cv_.wait_for(lk, timeout, [&] { return !queue_.empty(); })) return out;  // kNoFrame
        it = std::move(queue_.front());
        queue_.pop_front();
        lk.unlock();
        cv_.notify_all();
        // A new pass (the first frame, or the first after a loop restart) re-anchors the pacing.
        if (cfg_.realtime && (!have_origin_ || it.restart)) {
            have_origin_ = true;
            origin_log_ = it.log_time;
            origin_wall_ = std::chrono::steady_clock::now();
        }
    }
    if (it.end) {
        out.status = GrabStatus::kEnd;
        out.message = reader_error_;
        return out;
    }
    if (it.bytes.size() < sizeof(msgs::RgbdFrame) || it.bytes.size() > slot.size()) {
        out.status = GrabStatus::kDropped;
        out.message = fmt::format("{}: a {}-byte slot does not fit the {}-byte ring slot", cfg_.topic, it.bytes.size(),
                                  slot.size());
        return out;
    }
    if (cfg_.realtime) {
        auto due = origin_wall_ + std::chrono::nanoseconds(static_cast<int64_t>(
                                      static_cast<double>(it.log_time - origin_log_) / std::max(cfg_.speed, 1e-3)));
        // Never sleep past the timeout: a long gap in the recording must not keep the node from
        // seeing SIGTERM. The frame waits in pending_ for the next grab().
        if (due > std::chrono::steady_clock::now() + timeout) {
            std::this_thread::sleep_for(timeout);
            pending_ = std::move(it);
            return out;  // kNoFrame
        }
        std::this_thread::sleep_until(due);
    }
    std::memcpy(slot.data(), it.bytes.data(), it.bytes.size());
    if (it.restart) {
        msgs::RgbdFrame f;
        std::memcpy(&f, slot.data(), sizeof(f));
        f.flags |= msgs::kFlagRestart;
        std::memcpy(slot.data(), &f, sizeof(f));
    }
    out.status = GrabStatus::kFrame;
    out.bytes = it.bytes.size();
    ++frames_;
    return out;
}

std::string BagBackend::describe() const {
    return fmt::format("bag {} topic {} ({}, {})", cfg_.path, cfg_.topic, cfg_.loop ? "loop" : "once",
                       cfg_.realtime ? "real time" : "node rate");
}

}  // namespace holo::camera_driver
