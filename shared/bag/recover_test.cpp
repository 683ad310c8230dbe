#include "shared/bag/recover.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>

#include "shared/bag/mcap_reader.hpp"
#include "shared/bag/test_util.hpp"
#ifdef HOLO_HAVE_TESTING  // linked when the unit shared/testing is configured (see CMakeLists.txt)
#include "shared/testing/node_process.hpp"
#endif

namespace holo::bag {
namespace {

using namespace mcap;
using testing::payload;
using testing::temp_path;

/// Writes messages 0..n-1 (payload(i), log_time i) on one channel with small chunks. When
/// `progress_fd` >= 0, after each closed chunk writes the number of messages now on disk.
void write_stream(const std::string& path, uint64_t n, int progress_fd, Compression c) {
    WriterOptions opt;
    opt.compression = c;
    opt.chunk_size = 16 * 1024;
    auto w = Writer::create(path, opt);
    if (!w) std::abort();
    auto s = (*w)->add_schema(Schema{0, "t", "x-test", {}});
    auto ch = (*w)->add_channel(Channel{0, s.value(), "/stream", "x-test", {}});
    (void)(*w)->attach(Attachment{1, 0, "launch.yaml", "application/yaml", Bytes{'a'}});
    uint64_t chunks = 0;
    for (uint64_t i = 0; i < n; ++i) {
        Bytes p = payload(i);
        if (!(*w)->write(MessageView{ch.value(), uint32_t(i), i, i, p})) std::abort();
        if (progress_fd >= 0 && (*w)->statistics().chunk_count != chunks) {
            chunks = (*w)->statistics().chunk_count;
            uint64_t on_disk = i + 1;
            if (::write(progress_fd, &on_disk, sizeof on_disk) != sizeof on_disk) std::abort();
        }
    }
    (void)(*w)->close();
}

/// Reads a recovered file and checks it holds exactly messages 0..count-1, intact.
uint64_t check_prefix(const std::string& path) {
    auto r = Reader::open(path);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    if (!r) return 0;
    auto v = r->verify();
    EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().message);
    uint64_t n = 0;
    auto m = r->read_messages([&](const Channel& c, const MessageView& msg) {
        EXPECT_EQ(c.topic, "/stream");
        EXPECT_EQ(msg.log_time, n);
        Bytes p = payload(n);
        EXPECT_TRUE(std::equal(p.begin(), p.end(), msg.data.begin(), msg.data.end())) << n;
        ++n;
        return true;
    });
    EXPECT_TRUE(m.ok());
    EXPECT_EQ(r->summary().statistics->message_count, n);
    return n;
}

// Registered only where holo::testing is linked (a HOLO_UNITS subset may leave it out): the suite
// skips nothing.
#ifdef HOLO_HAVE_TESTING
TEST(Recover, KilledRecordingKeepsEveryCompleteChunk) {
    std::string path = temp_path("killed.mcap");
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    // The recording runs in a forked child (stopped and reaped however the test returns).
    auto recorder = holo::testing::NodeProcess::fork_child([&] {
        ::close(fds[0]);
        write_stream(path, 100'000'000, fds[1], Compression::kLz4);  // far more than it gets to
        return 0;
    });
    ::close(fds[1]);
    ASSERT_TRUE(recorder.ok()) << recorder.error().message;
    // Let it close 12 chunks, then kill it wherever it is (usually mid-chunk).
    uint64_t on_disk = 0;
    for (int k = 0; k < 12; ++k) ASSERT_EQ(::read(fds[0], &on_disk, sizeof on_disk), ssize_t(sizeof on_disk));
    ASSERT_EQ(recorder->kill(), holo::testing::ExitStatus::signaled(SIGKILL));
    // Chunks it reported after our last read are on disk too: drain the pipe.
    uint64_t later;
    while (::read(fds[0], &later, sizeof later) == ssize_t(sizeof later)) on_disk = later;
    ::close(fds[0]);

    EXPECT_FALSE(Reader::open(path).ok());  // no footer: a plain reader refuses it
    std::string fixed = temp_path("killed_fixed.mcap");
    auto rep = recover(path, fixed);
    ASSERT_TRUE(rep.ok()) << rep.error().message;
    EXPECT_EQ(rep->attachments, 1u);
    EXPECT_GE(rep->chunks_kept, 12u);
    EXPECT_EQ(rep->chunks_dropped, 0u);
    uint64_t n = check_prefix(fixed);
    // Every message in a chunk the writer finished is back; at most the open chunk is lost.
    EXPECT_GE(n, on_disk);
    EXPECT_EQ(n, rep->messages);
    auto att = Reader::open(fixed)->attachments();
    ASSERT_TRUE(att.ok());
    EXPECT_EQ(att->at(0).name, "launch.yaml");
}
#endif

TEST(Recover, CutAnywhereInsideAChunkKeepsTheChunksBeforeIt) {
    std::string path = temp_path("whole.mcap");
    write_stream(path, 3000, -1, Compression::kZstd);
    Bytes file = testing::read_file(path);
    auto r = Reader::from_memory(file);
    ASSERT_TRUE(r.ok());
    const auto& idx = r->summary().chunk_indexes;
    ASSERT_GT(idx.size(), 8u);
    // Messages per chunk, from the chunk indexes' time ranges (log_time == message number).
    for (size_t k : {size_t{0}, size_t{3}, idx.size() - 1}) {
        for (uint64_t into : {uint64_t{1}, idx[k].chunk_length / 2, idx[k].chunk_length - 1}) {
            Bytes cut(file.begin(), file.begin() + idx[k].chunk_start_offset + into);
            std::string in = temp_path("cut.mcap"), out = temp_path("cut_fixed.mcap");
            testing::write_file(in, cut);
            auto rep = recover(in, out);
            ASSERT_TRUE(rep.ok()) << rep.error().message;
            EXPECT_EQ(rep->chunks_kept, k);
            uint64_t want = k == 0 ? 0 : idx[k - 1].message_end_time + 1;
            EXPECT_EQ(check_prefix(out), want) << "chunk " << k << " cut after " << into;
        }
    }
}

TEST(Recover, CompleteFileIsRewrittenWhole) {
    std::string path = temp_path("complete.mcap"), out = temp_path("complete_fixed.mcap");
    write_stream(path, 2000, -1, Compression::kNone);
    auto rep = recover(path, out);
    ASSERT_TRUE(rep.ok());
    EXPECT_TRUE(rep->had_data_end);
    EXPECT_EQ(rep->bytes_dropped, 0u);
    EXPECT_EQ(check_prefix(out), 2000u);
}

TEST(Recover, CorruptChunkInTheMiddleIsDroppedAndTheRestKept) {
    std::string path = temp_path("mid.mcap"), out = temp_path("mid_fixed.mcap");
    write_stream(path, 3000, -1, Compression::kNone);
    Bytes file = testing::read_file(path);
    auto r = Reader::from_memory(file);
    ASSERT_TRUE(r.ok());
    const auto& ci = r->summary().chunk_indexes.at(2);
    file[ci.chunk_start_offset + ci.chunk_length / 2] ^= 1;
    testing::write_file(path, file);
    auto rep = recover(path, out);
    ASSERT_TRUE(rep.ok());
    EXPECT_EQ(rep->chunks_dropped, 1u);
    auto fixed = Reader::open(out);
    ASSERT_TRUE(fixed.ok());
    EXPECT_TRUE(fixed->verify().ok());
    uint64_t lost = ci.message_end_time - ci.message_start_time + 1;
    EXPECT_EQ(fixed->summary().statistics->message_count, 3000 - lost);
}

TEST(Recover, NotAnMcapFileIsAnError) {
    std::string path = temp_path("junk.mcap");
    testing::write_file(path, Bytes{'j', 'u', 'n', 'k'});
    EXPECT_FALSE(recover(path, temp_path("junk_fixed.mcap")).ok());
}

}  // namespace
}  // namespace holo::bag
