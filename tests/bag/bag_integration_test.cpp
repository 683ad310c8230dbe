// Bags through real rings and real node processes: holo_bag_recorder records what a writer
// publishes, holo_bag_player publishes it again, byte for byte; and the same bag replayed twice in
// lockstep through a stateful node gives byte-identical outputs.

#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <set>

#include "msgs/camera.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/bag/bag.hpp"
#include "shared/bag/test_util.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"
#include "shared/testing/node_docs.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/test_frames.hpp"

namespace holo {
namespace {

using bag::mcap::Bytes;
using namespace std::chrono_literals;

constexpr uint32_t kW = 32, kH = 24;

using testing::bin;
using testing::ExitStatus;
using testing::NodeProcess;
using testing::lockstep_readers;
using testing::wait_until;

/// A node process; one that cannot start fails the test (and is returned as ended).
NodeProcess spawn(std::vector<std::string> args) {
    auto p = NodeProcess::spawn(std::move(args));
    EXPECT_TRUE(p.ok()) << p.error().message;
    return p.ok() ? std::move(*p) : NodeProcess();
}

/// RgbdFrame number i (shared/testing/test_frames.hpp): frames differ everywhere.
Bytes rgbd_frame(uint32_t i) { return testing::rgbd_frame(i, kW, kH, {.stamp0_ns = 5'000'000'000}); }

Bytes blob_frame(uint32_t i) {
    std::vector<std::byte> slot(128 + 100 + 53 * i);
    size_t n = ring::testing::fill_frame(slot, i, slot.size());
    Bytes b(n);
    std::memcpy(b.data(), slot.data(), n);
    return b;
}

void publish(ring::Writer& w, const Bytes& b) {
    auto r = holo::testing::publish_bytes(w, b.data(), b.size(), 5s);
    ASSERT_TRUE(r) << r.error().message;
}

Bytes copy(const ring::Sample& s) { return testing::copy_bytes<uint8_t>(s); }

std::map<std::string, std::vector<Bytes>> slots_in(const std::string& path) {
    std::map<std::string, std::vector<Bytes>> out;
    auto r = bag::mcap::Reader::open(path);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    if (!r) return out;
    auto v = r->verify();
    EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().message);
    auto rs = bag::read_slots(*r, [&](const bag::SlotMessage& m) {
        out[std::string(m.topic)].emplace_back(m.slot.begin(), m.slot.end());
        return true;
    });
    EXPECT_TRUE(rs.ok());
    return out;
}

const ring::TopicSpec kRgbdSpec{"cam0/rgbd", ring::type_id<msgs::RgbdFrame>(), msgs::rgbd_frame_size(kW, kH), 4};
const ring::TopicSpec kBlobSpec{"demo/blob", ring::type_id<msgs::Blob>(), 8192, 4};

TEST(BagRings, RecordThenPlayIsByteExact) {
    constexpr uint32_t kFrames = 30;
    testing::ShmPrefix prefix_shm("bagrt");
    const std::string& prefix = prefix_shm.str();
    ASSERT_TRUE(prefix_shm.create_ring(kRgbdSpec).ok());
    ASSERT_TRUE(prefix_shm.create_ring(kBlobSpec).ok());
    const std::string path = bag::testing::temp_path("record_play.mcap");

    NodeProcess rec = spawn({bin("holo_bag_recorder"), "--name", "rec", "--prefix", prefix, "output:=" + path,
                             "topics:=[cam0/rgbd, demo/blob]", "lockstep:=true", "compression:=lz4",
                             "chunk_size:=64KiB"});
    ASSERT_TRUE(wait_until([&] {
        return lockstep_readers(prefix, "cam0/rgbd") == 1 && lockstep_readers(prefix, "demo/blob") == 1;
    })) << "the recorder did not attach";
    std::vector<Bytes> rgbd, blob;
    {
        auto wr = ring::Writer::open(prefix, "cam0/rgbd", kRgbdSpec.type);
        auto wb = ring::Writer::open(prefix, "demo/blob", kBlobSpec.type);
        ASSERT_TRUE(wr.ok() && wb.ok());
        for (uint32_t i = 0; i < kFrames; ++i) {
            rgbd.push_back(rgbd_frame(i));
            blob.push_back(blob_frame(i));
            publish(*wr, rgbd.back());
            publish(*wb, blob.back());
        }
        // In lockstep the next acquire returns once the recorder took the last frame.
        ASSERT_FALSE(wr->acquire(5s).empty());
        ASSERT_FALSE(wb->acquire(5s).empty());
    }
    EXPECT_EQ(rec.stop(SIGTERM, 10s), ExitStatus::exited(0));

    auto got = slots_in(path);
    EXPECT_EQ(got["cam0/rgbd"], rgbd);
    EXPECT_EQ(got["demo/blob"], blob);
    auto r = bag::mcap::Reader::open(path);
    ASSERT_TRUE(r.ok());
    std::map<std::string, uint64_t> per_topic;
    for (const auto& [id, ch] : r->summary().channels)
        per_topic[ch.topic] = r->summary().statistics->channel_message_counts.count(id) ? r->summary().statistics->channel_message_counts.at(id) : 0;
    EXPECT_EQ(per_topic["/cam0/rgbd/color"], kFrames);
    EXPECT_EQ(per_topic["/cam0/rgbd/depth"], kFrames);
    EXPECT_EQ(per_topic["/cam0/rgbd/camera_info"], kFrames);
    auto md = r->metadata();
    ASSERT_TRUE(md.ok());
    // holo.clock (written at the start) and holo.recording (at the end).
    ASSERT_EQ(md->size(), 2u);
    EXPECT_EQ(md->at(0).name, "holo.clock");
    EXPECT_GT(std::stoll(md->at(0).metadata.at("realtime_minus_monotonic_ns")), 0);
    EXPECT_EQ(md->at(1).name, "holo.recording");
    EXPECT_EQ(md->at(1).metadata.at("cam0/rgbd.recorded"), std::to_string(kFrames));
    EXPECT_EQ(md->at(1).metadata.at("cam0/rgbd.missed"), "0");

    // Play into rings a launcher made, read them in lockstep: the slots come back exactly.
    testing::ShmPrefix prefix2_shm("bagrtp");
    const std::string& prefix2 = prefix2_shm.str();
    ASSERT_TRUE(prefix2_shm.create_ring(kRgbdSpec).ok());
    ASSERT_TRUE(prefix2_shm.create_ring(kBlobSpec).ok());
    auto rr = ring::Reader::open(prefix2, "cam0/rgbd", kRgbdSpec.type, ring::Mode::kLockstep);
    auto rb = ring::Reader::open(prefix2, "demo/blob", kBlobSpec.type, ring::Mode::kLockstep);
    ASSERT_TRUE(rr.ok() && rb.ok());
    NodeProcess play = spawn({bin("holo_bag_player"), "--name", "play", "--prefix", prefix2, "input:=" + path,
                              "lockstep:=true", "wait_for_readers:=1"});
    std::vector<Bytes> rgbd2, blob2;
    ASSERT_TRUE(wait_until([&] {
        if (auto s = rr->wait(2ms)) rgbd2.push_back(copy(*s));
        if (auto s = rb->wait(2ms)) blob2.push_back(copy(*s));
        return rgbd2.size() == kFrames && blob2.size() == kFrames;
    }, 20s)) << rgbd2.size() << " + " << blob2.size() << " frames played";
    EXPECT_EQ(play.wait(10s), ExitStatus::exited(0));
    EXPECT_EQ(rgbd2, rgbd);
    EXPECT_EQ(blob2, blob);
    EXPECT_EQ(rr->missed(), 0u);

    // Remapped, one topic only, into rings the player creates (and removes) itself.
    testing::ShmPrefix prefix3_shm("bagrtq");
    const std::string& prefix3 = prefix3_shm.str();
    NodeProcess play3 = spawn({bin("holo_bag_player"), "--name", "play3", "--prefix", prefix3, "input:=" + path,
                               "lockstep:=true", "wait_for_readers:=1", "remap:=[\"cam0/rgbd:=replay/rgbd\"]",
                               "topics:=[cam0/rgbd]"});
    ASSERT_TRUE(wait_until([&] { return ring::topic_stats(prefix3, "replay/rgbd").ok(); }));
    auto r3 = ring::Reader::open(prefix3, "replay/rgbd", kRgbdSpec.type, ring::Mode::kLockstep);
    ASSERT_TRUE(r3.ok()) << r3.error().message;
    std::vector<Bytes> rgbd3;
    ASSERT_TRUE(wait_until([&] {
        if (auto s = r3->wait(2ms)) rgbd3.push_back(copy(*s));
        return rgbd3.size() == kFrames;
    }, 20s)) << rgbd3.size();
    EXPECT_EQ(play3.wait(10s), ExitStatus::exited(0));
    EXPECT_EQ(rgbd3, rgbd);
    EXPECT_FALSE(ring::topic_stats(prefix3, "demo/blob").ok());
    EXPECT_FALSE(ring::topic_stats(prefix3, "replay/rgbd").ok()) << "created ring left behind";
}

TEST(BagRings, KilledRecorderIsRecoveredByTheCli) {
    constexpr uint32_t kFrames = 120;
    testing::ShmPrefix prefix_shm("bagkill");
    const std::string& prefix = prefix_shm.str();
    ASSERT_TRUE(prefix_shm.create_ring(kBlobSpec).ok());
    const std::string path = bag::testing::temp_path("killed_rec.mcap");
    const std::string fixed = bag::testing::temp_path("killed_rec_fixed.mcap");
    // Through the CLI: `holo bag record` execs the recorder node, so this pid is the recorder.
    NodeProcess rec = spawn({bin("holo-bag"), "record", "-o", path, "--lockstep", "--chunk-size", "64KiB",
                             "--prefix", prefix, "demo/blob"});
    ASSERT_TRUE(wait_until([&] { return lockstep_readers(prefix, "demo/blob") == 1; }));
    std::vector<Bytes> sent;
    size_t biggest = 0;
    {
        auto w = ring::Writer::open(prefix, "demo/blob", kBlobSpec.type);
        ASSERT_TRUE(w.ok());
        for (uint32_t i = 0; i < kFrames; ++i) {
            std::vector<std::byte> slot(2000 + 37 * i);
            size_t n = ring::testing::fill_frame(slot, i, slot.size());
            sent.emplace_back(reinterpret_cast<uint8_t*>(slot.data()), reinterpret_cast<uint8_t*>(slot.data()) + n);
            biggest = std::max(biggest, n);
            publish(*w, sent.back());
        }
        ASSERT_FALSE(w->acquire(5s).empty());  // the recorder took the last frame
    }
    EXPECT_EQ(rec.kill(), ExitStatus::signaled(SIGKILL));
    prefix_shm.remove_all();

    auto info = testing::run({bin("holo-bag"), "info", path}, 10s);
    EXPECT_EQ(info.status, ExitStatus::exited(1)) << "a cut-off bag must be refused\n" << info.text;
    auto recover = testing::run({bin("holo-bag"), "recover", path, "-o", fixed}, 10s);
    EXPECT_EQ(recover.status, ExitStatus::exited(0)) << recover.text;
    auto verify = testing::run({bin("holo-bag"), "info", "--verify", fixed}, 10s);
    EXPECT_EQ(verify.status, ExitStatus::exited(0)) << verify.text;
    auto got = slots_in(fixed)["demo/blob"];
    // At most the open chunk is lost: 64 KiB of records, fewer than 64KiB / smallest frame + 1.
    EXPECT_GE(got.size(), kFrames - (64 * 1024) / 2000 - 1);
    EXPECT_LT(got.size(), kFrames);
    ASSERT_LE(got.size(), sent.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], sent[i]) << "frame " << i;
}

/// Replays `bag_path` through bag_test_relay in lockstep and returns what it published.
std::vector<Bytes> replay_through_relay(const std::string& bag_path, int run, uint32_t frames) {
    testing::ShmPrefix prefix_shm(fmt::format("bagdetr{}", run));
    const std::string& prefix = prefix_shm.str();
    ring::TopicSpec out_spec = kRgbdSpec;
    out_spec.topic = "relay/out";
    EXPECT_TRUE(prefix_shm.create_ring(kRgbdSpec).ok());
    EXPECT_TRUE(prefix_shm.create_ring(out_spec).ok());
    const std::string out = bag::testing::temp_path(fmt::format("det_out{}.mcap", run));
    // --lockstep is what a launch entry's `lockstep: true` passes; it sets the node's default.
    NodeProcess rec = spawn({bin("holo_bag_recorder"), "--name", "rec", "--prefix", prefix, "--lockstep",
                             "output:=" + out, "topics:=[relay/out]"});
    NodeProcess relay = spawn({bin("holo_bag_test_relay"), "--name", "relay", "--prefix", prefix, "--lockstep",
                               "--remap", "in:=cam0/rgbd", "--remap", "out:=relay/out"});
    EXPECT_TRUE(wait_until([&] {
        return lockstep_readers(prefix, "relay/out") == 1 && lockstep_readers(prefix, "cam0/rgbd") == 1;
    })) << "graph did not attach";
    NodeProcess play = spawn({bin("holo_bag_player"), "--name", "play", "--prefix", prefix, "--lockstep",
                              "input:=" + bag_path, "wait_for_readers:=1"});
    EXPECT_EQ(play.wait(30s), ExitStatus::exited(0));
    EXPECT_TRUE(wait_until([&] {
        auto s = ring::topic_stats(prefix, "relay/out");
        return s && s->published == frames && s->delivered == frames;
    })) << "relay/out did not reach " << frames << " frames";
    EXPECT_EQ(relay.stop(SIGTERM, 10s), ExitStatus::exited(0));
    EXPECT_EQ(rec.stop(SIGTERM, 10s), ExitStatus::exited(0));
    return slots_in(out)["relay/out"];
}

TEST(BagRings, LiveRecorderCountsWhatTheRingSkipped) {
    testing::ShmPrefix prefix_shm("bagmiss");
    const std::string& prefix = prefix_shm.str();
    ASSERT_TRUE(prefix_shm.create_ring(kBlobSpec).ok());
    const std::string path = bag::testing::temp_path("missed.mcap");
    NodeProcess rec = spawn({bin("holo_bag_recorder"), "--name", "rec", "--prefix", prefix, "output:=" + path,
                             "topics:=[demo/blob]"});
    auto delivered = [&] {
        auto s = ring::topic_stats(prefix, "demo/blob");
        return s ? s->delivered : 0;
    };
    ASSERT_TRUE(wait_until([&] { return testing::readers_attached(prefix, "demo/blob") == 1; }));
    std::vector<Bytes> sent;
    auto w = ring::Writer::open(prefix, "demo/blob", kBlobSpec.type);
    ASSERT_TRUE(w.ok());
    auto send = [&](uint32_t i) {
        sent.push_back(blob_frame(i));
        publish(*w, sent.back());
    };
    send(0);
    ASSERT_TRUE(wait_until([&] { return delivered() == 1; }));
    // A recorder that cannot keep up (here: stopped) gets the newest frame when it comes back;
    // the ring counts the 19 it skipped, and the recorder must report them.
    rec.signal(SIGSTOP);
    for (uint32_t i = 1; i <= 20; ++i) send(i);
    rec.signal(SIGCONT);
    ASSERT_TRUE(wait_until([&] { return delivered() == 2; }));
    send(21);
    ASSERT_TRUE(wait_until([&] { return delivered() == 3; }));
    EXPECT_EQ(rec.stop(SIGTERM, 10s), ExitStatus::exited(0));

    auto got = slots_in(path)["demo/blob"];
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[0], sent[0]);
    EXPECT_EQ(got[1], sent[20]);
    EXPECT_EQ(got[2], sent[21]);
    auto md = bag::mcap::Reader::open(path)->metadata();
    ASSERT_TRUE(md.ok());
    ASSERT_EQ(md->size(), 2u);
    EXPECT_EQ(md->at(1).metadata.at("demo/blob.recorded"), "3");
    EXPECT_EQ(md->at(1).metadata.at("demo/blob.missed"), "19");
    EXPECT_EQ(md->at(1).metadata.at("mode"), "live");
}

/// A bag of `frames` RgbdFrames on cam0/rgbd, frame i logged at (i + 1) ms.
std::vector<Bytes> write_rgbd_bag(const std::string& path, uint32_t frames) {
    std::vector<Bytes> input;
    auto w = bag::BagWriter::create(path, {});
    EXPECT_TRUE(w.ok());
    auto t = (*w)->add_topic("cam0/rgbd", bag::slot_type_of<msgs::RgbdFrame>(), kRgbdSpec.slot_size);
    EXPECT_TRUE(t.ok());
    for (uint32_t i = 0; i < frames; ++i) {
        input.push_back(rgbd_frame(i));
        EXPECT_TRUE((*w)->write_slot(t.value(), 1'000'000 * uint64_t(i + 1), input.back()).ok());
    }
    EXPECT_TRUE((*w)->close().ok());
    return input;
}

TEST(BagRings, PlayerStopsWhileALockstepReaderStalls) {
    const std::string path = bag::testing::temp_path("stall_in.mcap");
    write_rgbd_bag(path, 5);
    testing::ShmPrefix prefix_shm("bagstall");
    const std::string& prefix = prefix_shm.str();
    ASSERT_TRUE(prefix_shm.create_ring(kRgbdSpec).ok());
    // A lockstep reader that takes one frame and then nothing: the player's second publish
    // waits for it (for an hour, as configured) until SIGTERM.
    auto r = ring::Reader::open(prefix, "cam0/rgbd", kRgbdSpec.type, ring::Mode::kLockstep);
    ASSERT_TRUE(r.ok());
    NodeProcess play = spawn({bin("holo_bag_player"), "--name", "play", "--prefix", prefix, "input:=" + path,
                              "lockstep:=true", "wait_for_readers:=1", "lockstep_timeout_s:=3600"});
    ASSERT_TRUE(r->wait(10s).has_value());
    ASSERT_TRUE(wait_until([&] {
        auto s = ring::topic_stats(prefix, "cam0/rgbd");
        return s && s->published == 2;  // frame 2 is out; frame 3 now waits for us
    }));
    EXPECT_EQ(play.stop(SIGTERM, 10s), ExitStatus::exited(0)) << "the player did not stop while blocked on a reader";
}

TEST(BagRings, PlayerStartsAtStartSeconds) {
    constexpr uint32_t kFrames = 25;
    const std::string path = bag::testing::temp_path("start_in.mcap");
    auto input = write_rgbd_bag(path, kFrames);
    testing::ShmPrefix prefix_shm("bagstart");
    const std::string& prefix = prefix_shm.str();
    ASSERT_TRUE(prefix_shm.create_ring(kRgbdSpec).ok());
    auto r = ring::Reader::open(prefix, "cam0/rgbd", kRgbdSpec.type, ring::Mode::kLockstep);
    ASSERT_TRUE(r.ok());
    // Frame i is at (i + 1) ms: starting 10.5 ms after the first (1 ms) skips frames 0..10.
    NodeProcess play = spawn({bin("holo_bag_player"), "--name", "play", "--prefix", prefix, "input:=" + path,
                              "start_s:=0.0105", "rate:=10", "wait_for_readers:=1"});
    std::vector<Bytes> got;
    wait_until([&] {
        if (auto s = r->wait(2ms)) got.push_back(copy(*s));
        return got.size() == kFrames - 11;
    });
    EXPECT_EQ(play.wait(10s), ExitStatus::exited(0));
    while (auto s = r->wait(20ms)) got.push_back(copy(*s));
    ASSERT_EQ(got.size(), kFrames - 11u);
    EXPECT_EQ(got.front(), input[11]);
    EXPECT_EQ(got.back(), input.back());
}

TEST(BagRings, LockstepReplayIsDeterministic) {
    constexpr uint32_t kFrames = 25;
    const std::string path = bag::testing::temp_path("det_in.mcap");
    std::vector<Bytes> input = write_rgbd_bag(path, kFrames);
    auto a = replay_through_relay(path, 0, kFrames);
    auto b = replay_through_relay(path, 1, kFrames);
    ASSERT_EQ(a.size(), kFrames);
    EXPECT_TRUE(a == b) << "two lockstep replays of one bag differ";
    // The relay did its work on every frame, in order: the last depth is the mean of all inputs.
    msgs::RgbdFrame f;
    std::memcpy(&f, a.back().data(), sizeof f);
    double mean = 0;
    for (const Bytes& in : input) mean += msgs::plane_row<float>(in.data(), f.depth, 3)[5];
    mean /= kFrames;
    EXPECT_NEAR(msgs::plane_row<float>(a.back().data(), f.depth, 3)[5], mean, 1e-5);
    EXPECT_EQ(msgs::plane_row<uint8_t>(a[0].data(), f.color, 0)[0],
              uint8_t(255 - msgs::plane_row<uint8_t>(input[0].data(), f.color, 0)[0]));
}

TEST(BagNodes, ReadmeParameterTablesMatchWhatTheNodesRead) {
    for (const auto& [exe, readme] : {std::pair{"holo_bag_recorder", "nodes/bag_recorder/README.md"},
                                      std::pair{"holo_bag_player", "nodes/bag_player/README.md"}}) {
        auto documented = testing::readme_param_keys(testing::source(readme));
        auto read = testing::node_param_keys(exe);
        EXPECT_FALSE(read.empty()) << exe << " did not list its keys";
        EXPECT_EQ(documented, read) << readme << " vs " << exe;
    }
}

}  // namespace
}  // namespace holo
