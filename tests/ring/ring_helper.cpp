// A small process for the multi-process ring tests: writes, reads and verifies self-checking
// frames (shared/ring/test_frames.hpp), holds pins, stalls, dies mid-frame. Each mode prints one
// result line on stdout that ring_mp_test parses.
//
//   ring_helper create <prefix> <topic> <slot_size> <slots> [--sleep]
//   ring_helper write  <prefix> <topic> <frames> <min_bytes> <max_bytes> [--start F]
//                      [--die-mid-frame K] [--rate-hz R] [--lockstep-timeout-ms T]
//   ring_helper read   <prefix> <topic> <live|copy|lockstep> <until_frame> <idle_ms>
//                      [--delay-us D] [--double-check] [--type mask]
//   ring_helper hold   <prefix> <topic>             (pins one sample, then sleeps until killed)
//   ring_helper stall  <prefix> <topic> <n>         (lockstep reader: takes n frames, then sleeps)

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "msgs/foreground.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"

namespace {

using namespace holo;
using namespace std::chrono_literals;

struct Args {
    std::vector<std::string> pos;
    std::vector<std::pair<std::string, std::string>> opt;
    bool flag(const std::string& k) const {
        for (auto& [a, b] : opt)
            if (a == k) return true;
        return false;
    }
    long num(const std::string& k, long def) const {
        for (auto& [a, b] : opt)
            if (a == k) return std::atol(b.c_str());
        return def;
    }
    std::string str(const std::string& k, const std::string& def) const {
        for (auto& [a, b] : opt)
            if (a == k) return b;
        return def;
    }
};

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) == 0) {
            bool takes_value = s != "--sleep" && s != "--double-check";
            std::string v = takes_value && i + 1 < argc ? argv[++i] : "";
            a.opt.emplace_back(s, v);
        } else {
            a.pos.push_back(s);
        }
    }
    return a;
}

void say(const std::string& line) {
    std::string l = line + "\n";
    (void)!::write(STDOUT_FILENO, l.data(), l.size());
}

[[noreturn]] void sleep_forever() {
    for (;;) ::pause();
}

int do_create(const Args& a) {
    ring::TopicSpec spec{a.pos[2], ring::type_id<msgs::Blob>(),
                         static_cast<size_t>(std::atol(a.pos[3].c_str())),
                         static_cast<uint32_t>(std::atol(a.pos[4].c_str()))};
    auto r = ring::create_segment(a.pos[1], spec);
    if (!r) {
        say("error " + r.error().message);
        return 2;
    }
    say("created");
    if (a.flag("--sleep")) sleep_forever();
    return 0;
}

int do_write(const Args& a) {
    ring::WriterOptions opts;
    opts.lockstep_timeout = std::chrono::milliseconds(a.num("--lockstep-timeout-ms", 5000));
    auto w = ring::Writer::open(a.pos[1], a.pos[2], ring::type_id<msgs::Blob>(), opts);
    if (!w) {
        say("error " + w.error().message);
        return 2;
    }
    const uint64_t frames = std::strtoull(a.pos[3].c_str(), nullptr, 10);
    const size_t lo = std::atol(a.pos[4].c_str()), hi = std::atol(a.pos[5].c_str());
    const uint64_t start = a.num("--start", 0);
    const long die_at = a.num("--die-mid-frame", -1);
    const long rate = a.num("--rate-hz", 0);
    std::mt19937_64 rng(start * 7919 + ::getpid());
    say("ready");
    auto t0 = std::chrono::steady_clock::now();
    uint64_t empty = 0;
    for (uint64_t f = start; f < start + frames; ++f) {
        size_t bytes = lo + (hi > lo ? rng() % (hi - lo + 1) : 0);
        std::span<std::byte> slot;
        while ((slot = w->acquire()).empty()) {
            ++empty;
            sched_yield();
        }
        if (die_at >= 0 && f == start + static_cast<uint64_t>(die_at)) {
            holo::ring::testing::fill_half_frame(slot, f, bytes);
            ::raise(SIGKILL);
        }
        w->commit(ring::testing::fill_frame(slot, f, bytes));
        if (rate > 0) std::this_thread::sleep_for(std::chrono::microseconds(1000000 / rate));
    }
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
    say(fmt::format("published {} drops {} ms {:.1f}", frames, empty, ms));
    return 0;
}

int do_read(const Args& a) {
    std::string how = a.pos[3];
    ring::Mode mode = how == "lockstep" ? ring::Mode::kLockstep : ring::Mode::kLive;
    ring::TypeId type = a.str("--type", "") == "mask" ? ring::type_id<msgs::MaskFrame>()
                                                     : ring::type_id<msgs::Blob>();
    auto r = ring::Reader::open(a.pos[1], a.pos[2], type, mode);
    if (!r) {
        say("error " + r.error().message);
        return 2;
    }
    const uint64_t until = std::strtoull(a.pos[4].c_str(), nullptr, 10);
    const auto idle = std::chrono::milliseconds(std::atol(a.pos[5].c_str()));
    const long delay_us = a.num("--delay-us", 0);
    const bool twice = a.flag("--double-check");
    say("ready");
    uint64_t bad = 0, prev = 0, delivered = 0;
    bool have_prev = false, reached = false;
    std::string why;
    std::vector<std::byte> buf;
    for (;;) {
        uint64_t frame = 0;
        bool intact;
        if (how == "copy") {
            if (!r->wait_copy(buf, idle)) break;
            intact = ring::testing::verify_frame(buf, &frame, &why);
        } else {
            auto s = r->wait(idle);
            if (!s) break;
            intact = ring::testing::verify_frame(s->data(), &frame, &why);
            if (twice && intact) {
                sched_yield();
                uint64_t again = ~frame;
                intact = ring::testing::verify_frame(s->data(), &again, &why) && again == frame;
            }
        }
        ++delivered;
        if (!intact) {
            ++bad;
            if (bad < 5) say("bad frame: " + why);
        } else {
            if (have_prev && (mode == ring::Mode::kLockstep ? frame != prev + 1 : frame <= prev)) {
                ++bad;
                if (bad < 5) say(fmt::format("bad order: {} after {}", frame, prev));
            }
            prev = frame;
            have_prev = true;
            if (frame >= until) {
                reached = true;
                break;
            }
        }
        if (delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    }
    say(fmt::format("delivered {} missed {} torn {} bad {} last {}", delivered, r->missed(),
                    r->torn_discarded(), bad, have_prev ? static_cast<int64_t>(prev) : -1));
    return bad ? 3 : (reached ? 0 : 4);
}

int do_hold(const Args& a) {
    auto r = ring::Reader::open(a.pos[1], a.pos[2], ring::type_id<msgs::Blob>());
    if (!r) {
        say("error " + r.error().message);
        return 2;
    }
    auto s = r->wait(10s);
    if (!s) return 4;
    say("holding");
    sleep_forever();
}

int do_stall(const Args& a) {
    auto r = ring::Reader::open(a.pos[1], a.pos[2], ring::type_id<msgs::Blob>(),
                                ring::Mode::kLockstep);
    if (!r) {
        say("error " + r.error().message);
        return 2;
    }
    say("ready");
    long n = std::atol(a.pos[3].c_str());
    for (long i = 0; i < n; ++i)
        if (!r->wait(10s)) return 4;
    say("stalled");
    sleep_forever();
}

}  // namespace

int main(int argc, char** argv) {
    Args a = parse(argc, argv);
    if (a.pos.size() < 3) {
        std::fprintf(stderr, "usage: see the comment at the top of ring_helper.cpp\n");
        return 64;
    }
    const std::string& mode = a.pos[0];
    if (mode == "create" && a.pos.size() >= 5) return do_create(a);
    if (mode == "write" && a.pos.size() >= 6) return do_write(a);
    if (mode == "read" && a.pos.size() >= 6) return do_read(a);
    if (mode == "hold") return do_hold(a);
    if (mode == "stall" && a.pos.size() >= 4) return do_stall(a);
    std::fprintf(stderr, "ring_helper: bad arguments for mode '%s'\n", mode.c_str());
    return 64;
}
