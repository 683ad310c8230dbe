// Damaged bags through the real CLI (`holo bag play` execs holo_bag_player): a replay that meets a
// CRC mismatch, a chunk that does not decompress or a record cut short exits non-zero and says
// what it had published; --loop stops at the damage instead of replaying it forever, and loops an
// intact bag until it is stopped; `holo bag info --verify` says which checks a bag allowed.
//
// Each case prints "bag-play | <case> | <exit status> | <frames published> | <ms>", the rows of
// the table in docs/reliability.md ("Rings and bags").

#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "msgs/test_pattern.hpp"
#include "shared/bag/bag.hpp"
#include "shared/bag/test_util.hpp"
#include "shared/ring/ring.hpp"
#include "shared/ring/test_frames.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"

namespace holo {
namespace {

using bag::mcap::Bytes;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using testing::bin;
using testing::ExitStatus;

constexpr uint32_t kFrames = 60;
constexpr int kExitBagDamaged = 65;  // bag_player's EX_DATAERR
constexpr int kExitConfig = 78;

/// kFrames Blob frames of 1-3 KiB on demo/blob, 1 ms apart, in chunks of about 8 KiB.
void write_bag(const std::string& path, bag::mcap::Compression c) {
    bag::BagWriter::Options opt;
    opt.mcap.compression = c;
    opt.mcap.chunk_size = 8 * 1024;
    opt.ros_mirror = false;
    auto w = bag::BagWriter::create(path, opt);
    ASSERT_TRUE(w.ok()) << w.error().message;
    auto t = (*w)->add_topic("demo/blob", bag::slot_type_of<msgs::Blob>(), 4096);
    ASSERT_TRUE(t.ok());
    for (uint32_t i = 0; i < kFrames; ++i) {
        std::vector<std::byte> slot(1024 + 37 * i);
        const size_t n = ring::testing::fill_frame(slot, i, slot.size());
        auto s = bag::mcap::ByteSpan(reinterpret_cast<const uint8_t*>(slot.data()), n);
        ASSERT_TRUE((*w)->write_slot(t.value(), 1'000'000 * uint64_t(i + 1), s).ok());
    }
    ASSERT_TRUE((*w)->close().ok());
}

std::vector<bag::mcap::ChunkIndex> chunks_of(const Bytes& file) {
    auto r = bag::mcap::Reader::from_memory(file);
    EXPECT_TRUE(r.ok());
    return r ? r->summary().chunk_indexes : std::vector<bag::mcap::ChunkIndex>{};
}

/// "... read error in pass 1 after 17 frame(s) of it ..." -> 17; -1 when the line is missing.
long frames_before_error(const std::string& log) {
    const size_t at = log.find("read error in pass 1 after ");
    if (at == std::string::npos) return -1;
    return std::strtol(log.c_str() + at + 27, nullptr, 10);
}

struct Played {
    testing::CommandOutput out;
    double ms = 0;
};

Played play(const std::string& path, const std::string& prefix, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {bin("holo-bag"), "play", path, "--prefix", prefix, "--rate", "1000"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    const auto t0 = Clock::now();
    Played p{testing::run(argv, 60s), 0};
    p.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return p;
}

void row(const std::string& what, const Played& p, const std::string& published) {
    std::printf("bag-play | %s | %s | %s | %.0f\n", what.c_str(), p.out.status.describe().c_str(),
                published.c_str(), p.ms);
}

class BagDamage : public ::testing::Test {
protected:
    testing::ShmPrefix shm_{"bagdmg"};
};

TEST_F(BagDamage, IntactBagPlaysToTheEndWithExitZero) {
    const std::string path = bag::testing::temp_path("intact.mcap");
    write_bag(path, bag::mcap::Compression::kZstd);
    auto p = play(path, shm_.str());
    EXPECT_EQ(p.out.status, ExitStatus::exited(0)) << p.out.text;
    EXPECT_NE(p.out.text.find(fmt::format("end of bag after 1 pass(es), {} frames published, 0 dropped", kFrames)),
              std::string::npos)
        << p.out.text;
    row("intact (control)", p, std::to_string(kFrames));
}

TEST_F(BagDamage, ChunkCrcMismatchStopsTheReplayWithExit65) {
    const std::string path = bag::testing::temp_path("crc.mcap");
    write_bag(path, bag::mcap::Compression::kNone);
    Bytes file = bag::testing::read_file(path);
    const auto chunks = chunks_of(file);
    ASSERT_GE(chunks.size(), 4u);
    const auto& ci = chunks[2];  // a record byte in the third chunk: only its CRC notices
    file[ci.chunk_start_offset + ci.chunk_length / 2] ^= 0x20;
    const std::string bad = bag::testing::temp_path("crc_bad.mcap");
    bag::testing::write_file(bad, file);
    auto p = play(bad, shm_.str());
    EXPECT_EQ(p.out.status, ExitStatus::exited(kExitBagDamaged)) << p.out.text;
    EXPECT_NE(p.out.text.find("CRC mismatch"), std::string::npos) << p.out.text;
    const long before = frames_before_error(p.out.text);
    EXPECT_GT(before, 0) << "the frames of the two intact chunks were not reported\n" << p.out.text;
    EXPECT_LT(before, long{kFrames});
    EXPECT_NE(p.out.text.find("replay incomplete after 0 full pass(es)"), std::string::npos) << p.out.text;
    EXPECT_NE(p.out.text.find("demo/blob: " + std::to_string(before) + " published"), std::string::npos)
        << p.out.text;
    row("chunk CRC mismatch (uncompressed chunk 3)", p, std::to_string(before) + " of " + std::to_string(kFrames));
}

TEST_F(BagDamage, UndecompressableChunkStopsTheReplayWithExit65) {
    const std::string path = bag::testing::temp_path("zstd.mcap");
    write_bag(path, bag::mcap::Compression::kZstd);
    Bytes file = bag::testing::read_file(path);
    const auto chunks = chunks_of(file);
    ASSERT_GE(chunks.size(), 3u);
    const auto& ci = chunks[1];
    // The compressed bytes end the chunk record: overwrite a run in the second half of them.
    const uint64_t run = std::min<uint64_t>(32, ci.compressed_size / 2);
    ASSERT_GT(run, 0u);
    for (uint64_t k = 0; k < run; ++k) file[ci.chunk_start_offset + ci.chunk_length - run - 1 + k] ^= 0x5a;
    const std::string bad = bag::testing::temp_path("zstd_bad.mcap");
    bag::testing::write_file(bad, file);
    auto p = play(bad, shm_.str());
    EXPECT_EQ(p.out.status, ExitStatus::exited(kExitBagDamaged)) << p.out.text;
    EXPECT_NE(p.out.text.find(fmt::format("chunk at {}", ci.chunk_start_offset)), std::string::npos) << p.out.text;
    const long before = frames_before_error(p.out.text);
    EXPECT_GT(before, 0) << p.out.text;
    row("zstd chunk 2 does not decompress", p, std::to_string(before) + " of " + std::to_string(kFrames));
}

TEST_F(BagDamage, RecordCutShortInsideAChunkStopsTheReplayWithExit65) {
    const std::string path = bag::testing::temp_path("short.mcap");
    write_bag(path, bag::mcap::Compression::kNone);
    Bytes file = bag::testing::read_file(path);
    const auto chunks = chunks_of(file);
    ASSERT_GE(chunks.size(), 3u);
    const auto& ci = chunks[1];
    // No chunk CRC (0 is allowed), and the first record inside claims more bytes than the chunk
    // holds: only the framing check can catch it.
    const uint64_t content = ci.chunk_start_offset + bag::mcap::kRecordPrefix;
    std::fill_n(file.begin() + static_cast<std::ptrdiff_t>(content + 24), 4, uint8_t{0});
    const uint64_t records = content + 24 + 4 + 4 + 8;  // CRC, compression "" (length 0), records length
    ASSERT_TRUE(file[records] >= 0x03 && file[records] <= 0x05)
        << "no Schema, Channel or Message record where the chunk's records start";
    for (int k = 1; k <= 8; ++k) file[records + k] = 0x7f;
    const std::string bad = bag::testing::temp_path("short_bad.mcap");
    bag::testing::write_file(bad, file);
    auto p = play(bad, shm_.str());
    EXPECT_EQ(p.out.status, ExitStatus::exited(kExitBagDamaged)) << p.out.text;
    EXPECT_NE(p.out.text.find("runs past the chunk's end"), std::string::npos) << p.out.text;
    row("record cut short in chunk 2 (no CRC)", p,
        std::to_string(frames_before_error(p.out.text)) + " of " + std::to_string(kFrames));
}

TEST_F(BagDamage, TruncatedFileIsRefusedBeforeAnythingIsPublished) {
    const std::string path = bag::testing::temp_path("trunc.mcap");
    write_bag(path, bag::mcap::Compression::kZstd);
    Bytes file = bag::testing::read_file(path);
    file.resize(file.size() / 2);
    const std::string bad = bag::testing::temp_path("trunc_bad.mcap");
    bag::testing::write_file(bad, file);
    auto p = play(bad, shm_.str());
    EXPECT_EQ(p.out.status, ExitStatus::exited(kExitConfig)) << p.out.text;
    EXPECT_NE(p.out.text.find("holo bag recover"), std::string::npos) << p.out.text;
    EXPECT_FALSE(ring::topic_stats(shm_.str(), "demo/blob").ok()) << "a ring was created for a refused bag";
    row("file cut in half", p, "0 (refused at start)");
}

TEST_F(BagDamage, LoopStopsAtTheDamageInsteadOfReplayingIt) {
    const std::string path = bag::testing::temp_path("loop.mcap");
    write_bag(path, bag::mcap::Compression::kNone);
    Bytes file = bag::testing::read_file(path);
    const auto chunks = chunks_of(file);
    ASSERT_GE(chunks.size(), 4u);
    file[chunks[3].chunk_start_offset + chunks[3].chunk_length / 2] ^= 0x01;
    const std::string bad = bag::testing::temp_path("loop_bad.mcap");
    bag::testing::write_file(bad, file);
    auto p = play(bad, shm_.str(), {"--loop"});
    EXPECT_EQ(p.out.status, ExitStatus::exited(kExitBagDamaged)) << p.out.text;
    EXPECT_NE(p.out.text.find("not looping into the same damage"), std::string::npos) << p.out.text;
    EXPECT_LT(p.ms, 20000.0);
    row("--loop, chunk 4 CRC mismatch", p, std::to_string(frames_before_error(p.out.text)) + " (pass 1)");
}

TEST_F(BagDamage, LoopReplaysAnIntactBagUntilStopped) {
    const std::string path = bag::testing::temp_path("loop_ok.mcap");
    write_bag(path, bag::mcap::Compression::kLz4);
    testing::SpawnOptions so;
    so.log = bag::testing::temp_path("loop_ok.log");
    auto proc = testing::NodeProcess::spawn(
        {bin("holo-bag"), "play", path, "--prefix", shm_.str(), "--rate", "1000", "--loop"}, so);
    ASSERT_TRUE(proc.ok()) << proc.error().message;
    EXPECT_TRUE(testing::wait_until(
        [&] {
            auto s = ring::topic_stats(shm_.str(), "demo/blob");
            return s && s->published >= 3 * kFrames;
        },
        30s))
        << proc->log();
    EXPECT_EQ(proc->stop(SIGTERM, 10s), ExitStatus::exited(0)) << proc->log();
    const std::string log = proc->log();
    const size_t at = log.find("stopped in pass ");
    ASSERT_NE(at, std::string::npos) << log;
    unsigned long pass = 0, full = 0, published = 0;
    ASSERT_EQ(std::sscanf(log.c_str() + at, "stopped in pass %lu after %lu full pass(es): %lu frames published", &pass,
                          &full, &published),
              3)
        << log;
    EXPECT_GE(full, 3u) << log;
    EXPECT_EQ(pass, full + 1) << log;
    EXPECT_GE(published, full * kFrames) << log;
    EXPECT_LT(published, (full + 1) * kFrames) << log;
}

TEST_F(BagDamage, TopicsThatAreNotInTheBagAreAConfigError) {
    const std::string path = bag::testing::temp_path("topics.mcap");
    write_bag(path, bag::mcap::Compression::kZstd);
    auto p = play(path, shm_.str(), {"--topics", "cam9/rgbd"});
    EXPECT_EQ(p.out.status, ExitStatus::exited(kExitConfig)) << p.out.text;
    EXPECT_NE(p.out.text.find("topics: 'cam9/rgbd' is not in"), std::string::npos) << p.out.text;
    EXPECT_NE(p.out.text.find("(recorded: demo/blob)"), std::string::npos) << p.out.text;
}

TEST_F(BagDamage, VerifySaysWhichChecksTheBagAllowed) {
    const std::string path = bag::testing::temp_path("verify.mcap");
    write_bag(path, bag::mcap::Compression::kNone);
    auto full = testing::run({bin("holo-bag"), "info", "--verify", path}, 20s);
    EXPECT_EQ(full.status, ExitStatus::exited(0)) << full.text;
    EXPECT_NE(full.text.find("checked:     data section CRC; summary CRC;"), std::string::npos) << full.text;
    EXPECT_EQ(full.text.find("not checked"), std::string::npos) << full.text;

    Bytes file = bag::testing::read_file(path);
    auto r = bag::mcap::Reader::from_memory(file);
    ASSERT_TRUE(r.ok());
    auto zero = [&](uint64_t at) { std::fill_n(file.begin() + static_cast<std::ptrdiff_t>(at), 4, uint8_t{0}); };
    for (const auto& ci : r->summary().chunk_indexes) zero(ci.chunk_start_offset + bag::mcap::kRecordPrefix + 24);
    zero(r->footer().summary_start - 4);
    zero(file.size() - 12);
    const std::string bare = bag::testing::temp_path("verify_nocrc.mcap");
    bag::testing::write_file(bare, file);
    auto none = testing::run({bin("holo-bag"), "info", "--verify", bare}, 20s);
    EXPECT_EQ(none.status, ExitStatus::exited(0)) << none.text;
    EXPECT_EQ(none.text.find("CRCs ok"), std::string::npos) << none.text;
    const size_t checked = none.text.find("checked:");
    ASSERT_NE(checked, std::string::npos) << none.text;
    EXPECT_EQ(none.text.substr(checked, none.text.find('\n', checked) - checked).find("CRC"), std::string::npos)
        << none.text;
    EXPECT_NE(none.text.find("not checked: no data section CRC (Data End holds 0); no summary CRC"), std::string::npos)
        << none.text;
    std::printf("bag-verify | no CRCs | %s\n", none.text.substr(none.text.find("verify:")).c_str());
}

}  // namespace
}  // namespace holo
