#pragma once
// MCAP records (https://mcap.dev/spec, major version 0) and their little-endian serialization.
// Written from the specification; docs/bag_format.md says which records this project writes and
// in which order. Everything here is plain data; the parsing side checks every length against the
// bytes it was given, so a truncated or hostile file yields an Error, never a read past the end.

#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::bag::mcap {

using Bytes = std::vector<uint8_t>;
using ByteSpan = std::span<const uint8_t>;

inline constexpr std::array<uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
/// opcode (1) + content length (8)
inline constexpr size_t kRecordPrefix = 9;
/// Footer content: summary_start, summary_offset_start, summary_crc.
inline constexpr size_t kFooterContent = 8 + 8 + 4;

enum class Op : uint8_t {
    kHeader = 0x01,
    kFooter = 0x02,
    kSchema = 0x03,
    kChannel = 0x04,
    kMessage = 0x05,
    kChunk = 0x06,
    kMessageIndex = 0x07,
    kChunkIndex = 0x08,
    kAttachment = 0x09,
    kAttachmentIndex = 0x0A,
    kStatistics = 0x0B,
    kMetadata = 0x0C,
    kMetadataIndex = 0x0D,
    kSummaryOffset = 0x0E,
    kDataEnd = 0x0F,
};

enum class Compression { kNone, kLz4, kZstd };
/// The chunk `compression` string of the spec: "", "lz4", "zstd".
std::string_view compression_name(Compression c);
/// Parses "none"/""/"lz4"/"zstd".
Result<Compression> parse_compression(std::string_view name);

using StringMap = std::map<std::string, std::string>;

struct Header {
    std::string profile;
    std::string library;
};
struct Footer {
    uint64_t summary_start = 0;
    uint64_t summary_offset_start = 0;
    uint32_t summary_crc = 0;
};
struct Schema {
    uint16_t id = 0;
    std::string name;
    std::string encoding;
    Bytes data;
};
struct Channel {
    uint16_t id = 0;
    uint16_t schema_id = 0;
    std::string topic;
    std::string message_encoding;
    StringMap metadata;
};
/// A message whose data points into a buffer owned by someone else (a chunk, the caller).
struct MessageView {
    uint16_t channel_id = 0;
    uint32_t sequence = 0;
    uint64_t log_time = 0;
    uint64_t publish_time = 0;
    ByteSpan data;
};
/// A chunk record with its records still compressed (pointing into the file).
struct ChunkView {
    uint64_t message_start_time = 0;
    uint64_t message_end_time = 0;
    uint64_t uncompressed_size = 0;
    uint32_t uncompressed_crc = 0;
    std::string compression;
    ByteSpan records;
};
struct MessageIndex {
    uint16_t channel_id = 0;
    std::vector<std::pair<uint64_t, uint64_t>> records;  ///< (log_time, offset in uncompressed chunk)
};
struct ChunkIndex {
    uint64_t message_start_time = 0;
    uint64_t message_end_time = 0;
    uint64_t chunk_start_offset = 0;
    uint64_t chunk_length = 0;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length = 0;
    std::string compression;
    uint64_t compressed_size = 0;
    uint64_t uncompressed_size = 0;
};
struct Attachment {
    uint64_t log_time = 0;
    uint64_t create_time = 0;
    std::string name;
    std::string content_type;
    Bytes data;
};
struct AttachmentIndex {
    uint64_t offset = 0;
    uint64_t length = 0;
    uint64_t log_time = 0;
    uint64_t create_time = 0;
    uint64_t data_size = 0;
    std::string name;
    std::string content_type;
};
struct Statistics {
    uint64_t message_count = 0;
    uint16_t schema_count = 0;
    uint32_t channel_count = 0;
    uint32_t attachment_count = 0;
    uint32_t metadata_count = 0;
    uint32_t chunk_count = 0;
    uint64_t message_start_time = 0;
    uint64_t message_end_time = 0;
    std::map<uint16_t, uint64_t> channel_message_counts;
};
struct Metadata {
    std::string name;
    StringMap metadata;
};
struct MetadataIndex {
    uint64_t offset = 0;
    uint64_t length = 0;
    std::string name;
};
struct SummaryOffset {
    uint8_t group_opcode = 0;
    uint64_t group_start = 0;
    uint64_t group_length = 0;
};

/// CRC-32 (the zlib/ISO-HDLC one MCAP uses), continued from `crc`.
uint32_t crc32(ByteSpan data, uint32_t crc = 0);

/// Appends serialized records to a byte buffer.
class RecordWriter {
public:
    explicit RecordWriter(Bytes& out) : out_(out) {}

    void header(const Header& r);
    void footer(const Footer& r);
    void schema(const Schema& r);
    void channel(const Channel& r);
    void message(const MessageView& r);
    /// A chunk record whose `records` are `compressed` (already in the chunk's compression).
    void chunk(const ChunkView& r);
    void message_index(const MessageIndex& r);
    void chunk_index(const ChunkIndex& r);
    /// Computes and stores the record CRC.
    void attachment(const Attachment& r);
    void attachment_index(const AttachmentIndex& r);
    void statistics(const Statistics& r);
    void metadata(const Metadata& r);
    void metadata_index(const MetadataIndex& r);
    void summary_offset(const SummaryOffset& r);
    void data_end(uint32_t data_section_crc);

    void u8(uint8_t v) { out_.push_back(v); }
    void u16(uint16_t v) { le(v, 2); }
    void u32(uint32_t v) { le(v, 4); }
    void u64(uint64_t v) { le(v, 8); }
    void str(std::string_view s);
    void raw(ByteSpan b) { out_.insert(out_.end(), b.begin(), b.end()); }
    void map(const StringMap& m);

private:
    void le(uint64_t v, int n) {
        for (int i = 0; i < n; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
    }
    size_t begin(Op op);
    void end(size_t length_at);
    Bytes& out_;
};

/// Reads fields from a record's content. Every read is bounds-checked: past the end it returns
/// zero/empty and ok() turns false, so a parser can read a whole record and check once.
class Cursor {
public:
    explicit Cursor(ByteSpan b) : b_(b) {}
    uint8_t u8();
    uint16_t u16() { return static_cast<uint16_t>(le(2)); }
    uint32_t u32() { return static_cast<uint32_t>(le(4)); }
    uint64_t u64() { return le(8); }
    std::string str();
    ByteSpan bytes(uint64_t n);
    StringMap map();
    std::map<uint16_t, uint64_t> u16_u64_map();
    bool ok() const { return ok_; }
    size_t pos() const { return at_; }
    size_t remaining() const { return b_.size() - at_; }

private:
    uint64_t le(int n);
    ByteSpan b_;
    size_t at_ = 0;
    bool ok_ = true;
};

/// One record in a buffer: its opcode and content (bounds already checked).
struct RawRecord {
    Op op;
    ByteSpan content;
    uint64_t offset;  ///< of the opcode byte within the buffer that was scanned
};

/// Splits a buffer into records. next() returns false at the end of the buffer or at the first
/// record whose length runs past it (error() then says so).
class RecordScanner {
public:
    RecordScanner(ByteSpan b, uint64_t base_offset = 0) : b_(b), base_(base_offset) {}
    bool next(RawRecord& r);
    bool truncated() const { return truncated_; }
    uint64_t pos() const { return at_; }

private:
    ByteSpan b_;
    uint64_t base_;
    uint64_t at_ = 0;
    bool truncated_ = false;
};

Result<Header> parse_header(ByteSpan c);
Result<Footer> parse_footer(ByteSpan c);
Result<Schema> parse_schema(ByteSpan c);
Result<Channel> parse_channel(ByteSpan c);
Result<MessageView> parse_message(ByteSpan c);
Result<ChunkView> parse_chunk(ByteSpan c);
Result<MessageIndex> parse_message_index(ByteSpan c);
Result<ChunkIndex> parse_chunk_index(ByteSpan c);
/// Checks the record CRC when it is not zero.
Result<Attachment> parse_attachment(ByteSpan c);
Result<AttachmentIndex> parse_attachment_index(ByteSpan c);
Result<Statistics> parse_statistics(ByteSpan c);
Result<Metadata> parse_metadata(ByteSpan c);
Result<MetadataIndex> parse_metadata_index(ByteSpan c);
Result<SummaryOffset> parse_summary_offset(ByteSpan c);
Result<uint32_t> parse_data_end(ByteSpan c);

/// Compresses `in` with `c` (lz4 frame or zstd frame), appending to `out`.
Result<void> compress(Compression c, ByteSpan in, Bytes& out, int level = 0);
/// Decompresses a chunk's records into `out` (resized to exactly `uncompressed_size`).
Result<void> decompress(std::string_view compression, ByteSpan in, uint64_t uncompressed_size,
                        Bytes& out);

}  // namespace holo::bag::mcap
