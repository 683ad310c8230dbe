#include "shared/bag/mcap_reader.hpp"
#include "shared/bag/mcap_writer.hpp"
#include "shared/bag/detail/mcap_codec.hpp"

#include <gtest/gtest.h>

#include "shared/bag/test_util.hpp"

namespace holo::bag::mcap {
namespace {

using testing::payload;
using testing::temp_path;

constexpr int kMessages = 600;

/// Writes kMessages on two channels (even i on channel a, odd on b), an attachment and metadata.
void write_sample(const std::string& path, Compression c, uint64_t chunk_size = 32 * 1024,
                  bool background = false) {
    WriterOptions opt;
    opt.compression = c;
    opt.chunk_size = chunk_size;
    opt.background = background;
    auto w = Writer::create(path, opt);
    ASSERT_TRUE(w.ok()) << w.error().message;
    auto s = (*w)->add_schema(Schema{0, "test/Bytes", "x-test", Bytes{'a', 'b'}});
    ASSERT_TRUE(s.ok());
    auto a = (*w)->add_channel(Channel{0, s.value(), "/a", "x-test", {{"k", "v"}}});
    auto b = (*w)->add_channel(Channel{0, s.value(), "/b", "x-test", {}});
    ASSERT_TRUE(a.ok() && b.ok());
    for (int i = 0; i < kMessages; ++i) {
        Bytes p = payload(i);
        MessageView m{i % 2 ? b.value() : a.value(), static_cast<uint32_t>(i),
                      1000 + uint64_t(i) * 10, 999 + uint64_t(i) * 10, p};
        ASSERT_TRUE((*w)->write(m).ok());
        if (i == 100) {
            ASSERT_TRUE((*w)->attach(Attachment{5, 6, "calib.yaml", "application/yaml",
                                                Bytes{'f', 'x', ':', '1'}}).ok());
            ASSERT_TRUE((*w)->add_metadata(Metadata{"holo", {{"launch", "demo.yaml"}}}).ok());
        }
    }
    ASSERT_TRUE((*w)->close().ok());
}

// The bytes of a sample bag of compression c, written as `name` in the test folder.
Bytes sample_bytes(const std::string& name, Compression c) {
    const std::string path = temp_path(name);
    write_sample(path, c);
    return testing::read_file(path);
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageComesBackWithIndexesAndStatistics) {
    std::string path = temp_path(fmt::format("rt_{}.mcap", compression_name(GetParam())));
    write_sample(path, GetParam());
    auto r = Reader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->header().profile, "ros2");
    const Summary& s = r->summary();
    EXPECT_TRUE(s.has_summary_section);
    ASSERT_EQ(s.schemas.size(), 1u);
    ASSERT_EQ(s.channels.size(), 2u);
    EXPECT_EQ(s.channels.at(1).metadata.at("k"), "v");
    ASSERT_TRUE(s.statistics.has_value());
    EXPECT_EQ(s.statistics->message_count, uint64_t(kMessages));
    EXPECT_EQ(s.statistics->channel_message_counts.at(1), uint64_t(kMessages / 2));
    EXPECT_EQ(s.statistics->message_start_time, 1000u);
    EXPECT_EQ(s.statistics->message_end_time, 1000u + (kMessages - 1) * 10);
    EXPECT_GT(s.chunk_indexes.size(), 3u);
    EXPECT_EQ(s.statistics->chunk_count, s.chunk_indexes.size());
    for (const auto& ci : s.chunk_indexes) {
        EXPECT_EQ(ci.compression, compression_name(GetParam()));
        EXPECT_EQ(ci.message_index_offsets.size(), 2u);
    }
    ASSERT_EQ(s.attachment_indexes.size(), 1u);
    ASSERT_EQ(s.metadata_indexes.size(), 1u);

    int n = 0;
    auto rr = r->read_messages([&](const Channel& c, const MessageView& m) {
        EXPECT_EQ(c.topic, n % 2 ? "/b" : "/a");
        EXPECT_EQ(m.sequence, uint32_t(n));
        EXPECT_EQ(m.log_time, 1000u + n * 10);
        EXPECT_EQ(m.publish_time, 999u + n * 10);
        Bytes p = payload(n);
        EXPECT_TRUE(std::equal(p.begin(), p.end(), m.data.begin(), m.data.end())) << n;
        ++n;
        return true;
    });
    ASSERT_TRUE(rr.ok()) << rr.error().message;
    EXPECT_EQ(n, kMessages);

    auto att = r->attachments();
    ASSERT_TRUE(att.ok());
    ASSERT_EQ(att->size(), 1u);
    EXPECT_EQ((*att)[0].name, "calib.yaml");
    EXPECT_EQ((*att)[0].data, (Bytes{'f', 'x', ':', '1'}));
    auto md = r->metadata();
    ASSERT_TRUE(md.ok());
    ASSERT_EQ(md->size(), 1u);
    EXPECT_EQ((*md)[0].metadata.at("launch"), "demo.yaml");

    auto v = r->verify();
    EXPECT_TRUE(v.ok()) << v.error().message;
}

TEST_P(RoundTrip, StartTimeSkipsEarlierMessages) {
    std::string path = temp_path(fmt::format("start_{}.mcap", compression_name(GetParam())));
    write_sample(path, GetParam());
    auto r = Reader::open(path);
    ASSERT_TRUE(r.ok());
    int n = 0;
    uint64_t first = 0;
    ASSERT_TRUE(r->read_messages([&](const Channel&, const MessageView& m) {
        if (n++ == 0) first = m.log_time;
        return true;
    }, 1000 + 450 * 10).ok());
    EXPECT_EQ(first, 1000u + 450 * 10);
    EXPECT_EQ(n, kMessages - 450);
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kLz4, Compression::kZstd),
                         [](const auto& info) {
                             auto n = compression_name(info.param);
                             return n.empty() ? std::string("none") : std::string(n);
                         });

TEST_P(RoundTrip, BackgroundWriterWritesTheSameBytes) {
    std::string fg = temp_path(fmt::format("fg_{}.mcap", compression_name(GetParam())));
    std::string bg = temp_path(fmt::format("bg_{}.mcap", compression_name(GetParam())));
    write_sample(fg, GetParam(), 8 * 1024, false);
    write_sample(bg, GetParam(), 8 * 1024, true);
    Bytes a = testing::read_file(fg), b = testing::read_file(bg);
    EXPECT_TRUE(a == b) << "background writing changed the file";
    auto r = Reader::from_memory(b);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r->summary().chunk_indexes.size(), 10u);  // many chunks went through the worker
    EXPECT_TRUE(r->verify().ok());
}

TEST(McapCrc, FlippedChunkByteIsDetected) {
    Bytes file = sample_bytes("crc_chunk.mcap", Compression::kNone);
    auto r0 = Reader::from_memory(file);
    ASSERT_TRUE(r0.ok());
    // A byte in the middle of the third chunk's records (uncompressed, so the CRC is what notices).
    const ChunkIndex& ci = r0->summary().chunk_indexes.at(2);
    Bytes bad = file;
    bad[ci.chunk_start_offset + ci.chunk_length / 2] ^= 0x40;
    auto r = Reader::from_memory(bad);
    ASSERT_TRUE(r.ok()) << r.error().message;  // the summary is intact
    auto m = r->read_messages([](const Channel&, const MessageView&) { return true; });
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.error().message.find("CRC mismatch"), std::string::npos) << m.error().message;
    auto v = r->verify();
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.error().message.find("CRC mismatch"), std::string::npos) << v.error().message;
}

TEST(McapCrc, FlippedCompressedByteIsDetected) {
    Bytes file = sample_bytes("crc_zstd.mcap", Compression::kZstd);
    auto r0 = Reader::from_memory(file);
    ASSERT_TRUE(r0.ok());
    const ChunkIndex& ci = r0->summary().chunk_indexes.at(1);
    Bytes bad = file;
    bad[ci.chunk_start_offset + ci.chunk_length - 40] ^= 0x01;
    auto r = Reader::from_memory(bad);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->read_messages([](const Channel&, const MessageView&) { return true; }).ok());
}

TEST(McapCrc, FlippedSummaryByteIsDetected) {
    Bytes file = sample_bytes("crc_summary.mcap", Compression::kLz4);
    auto r0 = Reader::from_memory(file);
    ASSERT_TRUE(r0.ok());
    Bytes bad = file;
    bad[r0->footer().summary_start + 20] ^= 0x10;
    auto r = Reader::from_memory(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("summary CRC mismatch"), std::string::npos) << r.error().message;
}

TEST(McapCrc, FlippedAttachmentByteIsDetected) {
    Bytes file = sample_bytes("crc_att.mcap", Compression::kZstd);
    auto r0 = Reader::from_memory(file);
    ASSERT_TRUE(r0.ok());
    const AttachmentIndex& ai = r0->summary().attachment_indexes.at(0);
    Bytes bad = file;
    bad[ai.offset + ai.length - 6] ^= 0x02;  // inside the data, before the CRC field
    auto r = Reader::from_memory(bad);
    ASSERT_TRUE(r.ok());
    auto a = r->attachments();
    ASSERT_FALSE(a.ok());
    EXPECT_NE(a.error().message.find("CRC mismatch"), std::string::npos);
}

TEST(McapCrc, FlippedDataSectionByteOutsideChunksIsDetectedByVerify) {
    Bytes file = sample_bytes("crc_data.mcap", Compression::kZstd);
    Bytes bad = file;
    // The Channel record for "/a" sits outside chunks; flip a byte of its metadata value "v".
    auto at = std::search(bad.begin(), bad.end(), std::begin("\x01\0\0\0v"), std::end("\x01\0\0\0v") - 1);
    ASSERT_NE(at, bad.end());
    at[4] = 'w';
    auto r = Reader::from_memory(bad);
    ASSERT_TRUE(r.ok());
    auto v = r->verify();
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.error().message.find("data section CRC mismatch"), std::string::npos) << v.error().message;
}

TEST(McapVerify, ReportSaysWhichChecksItMade) {
    std::string path = temp_path("verify_full.mcap");
    write_sample(path, Compression::kNone);
    auto r = Reader::open(path);
    ASSERT_TRUE(r.ok());
    auto v = r->verify();
    ASSERT_TRUE(v.ok()) << v.error().message;
    const size_t chunks = r->summary().chunk_indexes.size();
    EXPECT_TRUE(v->data_end && v->data_crc && v->summary && v->summary_crc && v->statistics);
    EXPECT_EQ(v->chunks, chunks);
    EXPECT_EQ(v->chunk_crcs, chunks);
    EXPECT_EQ(v->attachments, 1u);
    EXPECT_EQ(v->attachment_crcs, 1u);
    EXPECT_EQ(v->messages, uint64_t(kMessages));
    EXPECT_EQ(v->message_index_entries, uint64_t(kMessages));
    EXPECT_EQ(v->checked().find("data section CRC; summary CRC; " + std::to_string(chunks) + " of " +
                                std::to_string(chunks) + " chunk CRCs; 1 of 1 attachment CRCs"), 0u)
        << v->checked();
    EXPECT_EQ(v->not_checked(), "");
}

TEST(McapVerify, ABagWithoutCrcsIsNotReportedAsCrcChecked) {
    // MCAP writers may store 0 for every CRC. Zero them all in a sample: the chunk CRCs, the
    // attachment CRC, the data section CRC (Data End) and the summary CRC (Footer).
    Bytes file = sample_bytes("verify_nocrc.mcap", Compression::kNone);
    auto r0 = Reader::from_memory(file);
    ASSERT_TRUE(r0.ok());
    auto zero = [&](uint64_t at) { std::fill_n(file.begin() + static_cast<std::ptrdiff_t>(at), 4, uint8_t{0}); };
    for (const ChunkIndex& ci : r0->summary().chunk_indexes)
        zero(ci.chunk_start_offset + kRecordPrefix + 24);  // start, end, uncompressed size, CRC
    for (const AttachmentIndex& ai : r0->summary().attachment_indexes) zero(ai.offset + ai.length - 4);
    zero(r0->footer().summary_start - 4);  // Data End: op, length, CRC just before the summary
    zero(file.size() - 8 - 4);             // Footer: ..., summary CRC, then the trailing magic
    auto r = Reader::from_memory(file);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto v = r->verify();
    ASSERT_TRUE(v.ok()) << v.error().message;
    EXPECT_FALSE(v->data_crc);
    EXPECT_FALSE(v->summary_crc);
    EXPECT_EQ(v->chunk_crcs, 0u);
    EXPECT_EQ(v->attachment_crcs, 0u);
    EXPECT_EQ(v->checked().find("CRC"), std::string::npos) << v->checked();
    const std::string missing = v->not_checked();
    EXPECT_NE(missing.find("no data section CRC (Data End holds 0)"), std::string::npos) << missing;
    EXPECT_NE(missing.find("no summary CRC (the footer holds 0)"), std::string::npos) << missing;
    EXPECT_NE(missing.find(fmt::format("{} of {} chunks without a CRC", v->chunks, v->chunks)), std::string::npos)
        << missing;
    EXPECT_NE(missing.find("1 of 1 attachments without a CRC"), std::string::npos) << missing;
}

TEST(McapReader, TruncatedFileIsRefusedWithAHint) {
    Bytes file = sample_bytes("trunc.mcap", Compression::kZstd);
    file.resize(file.size() - 100);
    auto r = Reader::from_memory(file);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("holo bag recover"), std::string::npos);
}

TEST(McapReader, ReadsAnUnchunkedFileWithoutSummary) {
    Bytes f(kMagic.begin(), kMagic.end());
    RecordWriter w(f);
    w.header({"", "hand"});
    w.schema({1, "s", "", {}});
    w.channel({3, 1, "/t", "json", {}});
    const uint8_t body[] = {'{', '}'};
    w.message({3, 7, 42, 41, body});
    w.data_end(0);
    w.footer({0, 0, 0});
    f.insert(f.end(), kMagic.begin(), kMagic.end());
    auto r = Reader::from_memory(f);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->summary().has_summary_section);
    EXPECT_EQ(r->summary().channels.at(3).topic, "/t");
    int n = 0;
    ASSERT_TRUE(r->read_messages([&](const Channel& c, const MessageView& m) {
        EXPECT_EQ(c.id, 3);
        EXPECT_EQ(m.log_time, 42u);
        EXPECT_EQ(m.data.size(), 2u);
        ++n;
        return true;
    }).ok());
    EXPECT_EQ(n, 1);
    EXPECT_TRUE(r->verify().ok());
}

TEST(McapWriter, MessageOnUnknownChannelIsAnError) {
    auto w = Writer::create(temp_path("unknown.mcap"), {});
    ASSERT_TRUE(w.ok());
    uint8_t b = 0;
    EXPECT_FALSE((*w)->write(MessageView{9, 0, 0, 0, ByteSpan(&b, 1)}).ok());
}

TEST(McapWriter, FullDiskIsAnErrorNotACrash) {
    auto w = Writer::create("/dev/full", {});
    ASSERT_FALSE(w.ok());
    EXPECT_NE(w.error().message.find("write failed"), std::string::npos) << w.error().message;
}

TEST(McapCompression, RejectsUnknownNames) {
    auto c = parse_compression("brotli");
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.error().message.find("lz4"), std::string::npos);
}

}  // namespace
}  // namespace holo::bag::mcap
