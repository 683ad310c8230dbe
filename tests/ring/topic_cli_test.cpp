// `holo topic` against corrupt rings, through the real binary: echo and hz end with exit status 1
// and the field that is wrong, by their --timeout at the latest, never hang; list names the
// corrupt segment. Each case prints "topic-cli | <case> | <exit status> | <ms> | <message>", rows
// of the table in docs/reliability.md ("Rings and bags").

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/ring/layout.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/shm_prefix.hpp"

namespace holo::ring {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace harness = holo::testing;
using harness::ExitStatus;

const TopicSpec kSpec{"demo/blob", type_id<msgs::Blob>(), 4096, 4};

struct Run {
    harness::CommandOutput out;
    double ms = 0;
};

Run topic(const std::string& prefix, std::vector<std::string> args) {
    std::vector<std::string> argv = {harness::bin("holo-topic")};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--prefix", prefix});
    const auto t0 = Clock::now();
    Run r{harness::run(argv, 30s), 0};
    r.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return r;
}

std::string first_line(const std::string& text, const std::string& containing) {
    const size_t at = text.find(containing);
    if (at == std::string::npos) return "";
    const size_t b = text.rfind('\n', at);
    const size_t e = text.find('\n', at);
    return text.substr(b == std::string::npos ? 0 : b + 1, e == std::string::npos ? e : e - b - 1);
}

void row(const std::string& what, const Run& r, const std::string& needle) {
    std::printf("topic-cli | %s | %s | %.0f | %s\n", what.c_str(), r.out.status.describe().c_str(), r.ms,
                first_line(r.out.text, needle).c_str());
}

class TopicCli : public ::testing::Test {
protected:
    void SetUp() override {
        ASSERT_TRUE(shm_.create_ring(kSpec).ok());
        auto w = Writer::open(shm_.str(), kSpec.topic, kSpec.type);
        ASSERT_TRUE(w.ok()) << w.error().message;
        writer_.emplace(std::move(w).value());
        for (uint64_t f = 0; f < 3; ++f) {
            auto slot = writer_->acquire();
            ASSERT_FALSE(slot.empty());
            writer_->commit(testing::fill_frame(slot, f, 512));
        }
        auto name = segment_name(shm_.str(), kSpec.topic);
        auto m = shm::Mapping::open(*name);
        ASSERT_TRUE(m.ok());
        map_ = std::move(m).value();
    }
    detail::Header* header() { return reinterpret_cast<detail::Header*>(map_.data()); }

    harness::ShmPrefix shm_{"topiccli"};
    std::optional<Writer> writer_;
    shm::Mapping map_;
};

TEST_F(TopicCli, EchoAndHzEndAtOnceOnACorruptLatest) {
    detail::Header* h = header();
    h->latest.store(detail::pack_latest(h->published.load(), 70));  // slot 70 of 4
    for (const char* verb : {"echo", "hz"}) {
        auto r = topic(shm_.str(), {verb, kSpec.topic, "--timeout", "1"});
        EXPECT_EQ(r.out.status, ExitStatus::exited(1)) << verb << "\n" << r.out.text;
        EXPECT_NE(r.out.text.find(std::string("holo topic ") + verb + ": ring demo/blob: corrupt latest: slot 70 "
                                  "(the ring has slots 0..3)"),
                  std::string::npos)
            << r.out.text;
        EXPECT_LT(r.ms, 2000.0) << verb << " did not end by its timeout";
        row(std::string(verb) + " --timeout 1, latest names slot 70", r, "corrupt");
    }
}

TEST_F(TopicCli, EchoAndHzRefuseACorruptHeader) {
    header()->slot_count = 0;
    for (const char* verb : {"echo", "hz"}) {
        auto r = topic(shm_.str(), {verb, kSpec.topic, "--timeout", "1"});
        EXPECT_EQ(r.out.status, ExitStatus::exited(1)) << r.out.text;
        EXPECT_NE(r.out.text.find("corrupt header: slot_count 0 (expected 3..1024)"), std::string::npos)
            << r.out.text;
        EXPECT_LT(r.ms, 2000.0);
        row(std::string(verb) + " --timeout 1, slot_count 0", r, "corrupt");
    }
    auto list = topic(shm_.str(), {"list"});
    EXPECT_EQ(list.out.status, ExitStatus::exited(1)) << list.out.text;
    EXPECT_NE(list.out.text.find("demo/blob"), std::string::npos) << list.out.text;
    EXPECT_NE(list.out.text.find("CORRUPT: segment"), std::string::npos) << list.out.text;
    row("list, slot_count 0", list, "CORRUPT");
}

TEST_F(TopicCli, ListCountsTheFaultsOfAttachedReaders) {
    auto r = Reader::open(shm_.str(), kSpec.topic, kSpec.type);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(r->wait(1s).has_value());
    detail::Header* h = header();
    h->latest.store(detail::pack_latest(h->published.load() + 1, 0));
    EXPECT_FALSE(r->wait(50ms).has_value());
    ASSERT_EQ(r->faults(), 1u);
    auto list = topic(shm_.str(), {"list"});
    EXPECT_EQ(list.out.status, ExitStatus::exited(0)) << list.out.text;  // readable, only a record is bad
    const std::string row_text = first_line(list.out.text, "demo/blob");
    ASSERT_FALSE(row_text.empty()) << list.out.text;
    EXPECT_TRUE(row_text.ends_with(" 1")) << "FAULTS is not 1:\n" << list.out.text;
    EXPECT_NE(list.out.text.find("FAULTS"), std::string::npos) << list.out.text;
}

TEST_F(TopicCli, EchoEndsWhenTheRingIsCorruptedWhileItWaits) {
    // echo has taken the newest frame and waits for the next; the corruption comes 0.5 s later.
    harness::SpawnOptions so;
    so.log = std::filesystem::temp_directory_path() / (shm_.str() + "_echo.log");
    auto echo = harness::NodeProcess::spawn(
        {harness::bin("holo-topic"), "echo", kSpec.topic, "--prefix", shm_.str(), "--timeout", "20"}, so);
    ASSERT_TRUE(echo.ok()) << echo.error().message;
    ASSERT_TRUE(echo->wait_for_log("ring_seq 3", 10s).ok()) << echo->log();
    std::this_thread::sleep_for(500ms);
    detail::Header* h = header();
    const auto t0 = Clock::now();
    h->latest.store(detail::pack_latest(h->published.load() + 1, 1));  // seq 4, never published
    EXPECT_EQ(echo->wait(5s), ExitStatus::exited(1)) << echo->log();
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    EXPECT_LT(ms, 1500.0);
    EXPECT_NE(echo->log().find("corrupt latest: seq 4 beyond published 3"), std::string::npos) << echo->log();
    std::printf("topic-cli | echo --timeout 20, latest seq 4 > published 3 while waiting | %s | %.0f | %s\n",
                echo->status().describe().c_str(), ms, first_line(echo->log(), "corrupt").c_str());
    std::filesystem::remove(so.log);
}

TEST_F(TopicCli, TimeoutsHoldWithoutFrames) {
    // Nothing new after the first frame: echo gives up after --timeout, hz too (when given).
    for (const char* verb : {"echo", "hz"}) {
        auto r = topic(shm_.str(), {verb, kSpec.topic, "--timeout", "1"});
        EXPECT_EQ(r.out.status, ExitStatus::exited(1)) << r.out.text;
        EXPECT_NE(r.out.text.find("no message on demo/blob for 1.0 s"), std::string::npos) << r.out.text;
        EXPECT_GE(r.ms, 900.0);
        EXPECT_LT(r.ms, 2500.0);
        row(std::string(verb) + " --timeout 1, intact ring, no writer activity", r, "no message");
    }
    auto bad = topic(shm_.str(), {"echo", kSpec.topic, "--timeout", "soon"});
    EXPECT_EQ(bad.out.status, ExitStatus::exited(2)) << bad.out.text;
    EXPECT_NE(bad.out.text.find("--timeout: expected a number of seconds above 0, found 'soon'"), std::string::npos)
        << bad.out.text;
}

}  // namespace
}  // namespace holo::ring
