#pragma once
// The serialization of MCAP records (shared/bag/mcap.hpp) and chunk compression: only the bag
// library's own sources include this. The parsing side checks every length against the bytes it
// was given, so a truncated or hostile file yields an Error, never a read past the end.

#include <cstdint>
#include <string_view>

#include "shared/bag/mcap.hpp"
#include "shared/core/result.hpp"

namespace holo::bag::mcap {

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
