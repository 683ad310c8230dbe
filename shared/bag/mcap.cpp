#include "shared/bag/detail/mcap_codec.hpp"

#include <libdeflate.h>

namespace holo::bag::mcap {

std::string_view compression_name(Compression c) {
    switch (c) {
        case Compression::kNone: return "";
        case Compression::kLz4: return "lz4";
        case Compression::kZstd: return "zstd";
    }
    return "";
}

Result<Compression> parse_compression(std::string_view name) {
    if (name.empty() || name == "none") return Compression::kNone;
    if (name == "lz4") return Compression::kLz4;
    if (name == "zstd") return Compression::kZstd;
    return make_error("compression: allowed values are none, lz4, zstd; found '{}'", name);
}

uint32_t crc32(ByteSpan data, uint32_t crc) {
    // libdeflate's CRC-32 is zlib's (same polynomial, init and final xor) but uses carry-less
    // multiplication where the CPU has it; the writer checksums every recorded byte twice (chunk
    // records and data section), so its speed matters (docs/perf/bag.md, BM_Crc32).
    return libdeflate_crc32(crc, data.data(), data.size());
}

// ---- writing -----------------------------------------------------------------------------------

void RecordWriter::str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
}

void RecordWriter::map(const StringMap& m) {
    size_t at = out_.size();
    u32(0);
    for (const auto& [k, v] : m) {
        str(k);
        str(v);
    }
    uint32_t n = static_cast<uint32_t>(out_.size() - at - 4);
    for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<uint8_t>(n >> (8 * i));
}

size_t RecordWriter::begin(Op op) {
    u8(static_cast<uint8_t>(op));
    size_t at = out_.size();
    u64(0);
    return at;
}

void RecordWriter::end(size_t length_at) {
    uint64_t n = out_.size() - length_at - 8;
    for (int i = 0; i < 8; ++i) out_[length_at + i] = static_cast<uint8_t>(n >> (8 * i));
}

void RecordWriter::header(const Header& r) {
    size_t at = begin(Op::kHeader);
    str(r.profile);
    str(r.library);
    end(at);
}

void RecordWriter::footer(const Footer& r) {
    size_t at = begin(Op::kFooter);
    u64(r.summary_start);
    u64(r.summary_offset_start);
    u32(r.summary_crc);
    end(at);
}

void RecordWriter::schema(const Schema& r) {
    size_t at = begin(Op::kSchema);
    u16(r.id);
    str(r.name);
    str(r.encoding);
    u32(static_cast<uint32_t>(r.data.size()));
    raw(r.data);
    end(at);
}

void RecordWriter::channel(const Channel& r) {
    size_t at = begin(Op::kChannel);
    u16(r.id);
    u16(r.schema_id);
    str(r.topic);
    str(r.message_encoding);
    map(r.metadata);
    end(at);
}

void RecordWriter::message(const MessageView& r) {
    size_t at = begin(Op::kMessage);
    u16(r.channel_id);
    u32(r.sequence);
    u64(r.log_time);
    u64(r.publish_time);
    raw(r.data);
    end(at);
}

void RecordWriter::chunk(const ChunkView& r) {
    size_t at = begin(Op::kChunk);
    u64(r.message_start_time);
    u64(r.message_end_time);
    u64(r.uncompressed_size);
    u32(r.uncompressed_crc);
    str(r.compression);
    u64(r.records.size());
    raw(r.records);
    end(at);
}

void RecordWriter::message_index(const MessageIndex& r) {
    size_t at = begin(Op::kMessageIndex);
    u16(r.channel_id);
    u32(static_cast<uint32_t>(r.records.size() * 16));
    for (const auto& [t, o] : r.records) {
        u64(t);
        u64(o);
    }
    end(at);
}

void RecordWriter::chunk_index(const ChunkIndex& r) {
    size_t at = begin(Op::kChunkIndex);
    u64(r.message_start_time);
    u64(r.message_end_time);
    u64(r.chunk_start_offset);
    u64(r.chunk_length);
    u32(static_cast<uint32_t>(r.message_index_offsets.size() * 10));
    for (const auto& [id, off] : r.message_index_offsets) {
        u16(id);
        u64(off);
    }
    u64(r.message_index_length);
    str(r.compression);
    u64(r.compressed_size);
    u64(r.uncompressed_size);
    end(at);
}

void RecordWriter::attachment(const Attachment& r) {
    size_t at = begin(Op::kAttachment);
    size_t fields = out_.size();
    u64(r.log_time);
    u64(r.create_time);
    str(r.name);
    str(r.content_type);
    u64(r.data.size());
    raw(r.data);
    u32(crc32(ByteSpan(out_).subspan(fields)));
    end(at);
}

void RecordWriter::attachment_index(const AttachmentIndex& r) {
    size_t at = begin(Op::kAttachmentIndex);
    u64(r.offset);
    u64(r.length);
    u64(r.log_time);
    u64(r.create_time);
    u64(r.data_size);
    str(r.name);
    str(r.content_type);
    end(at);
}

void RecordWriter::statistics(const Statistics& r) {
    size_t at = begin(Op::kStatistics);
    u64(r.message_count);
    u16(r.schema_count);
    u32(r.channel_count);
    u32(r.attachment_count);
    u32(r.metadata_count);
    u32(r.chunk_count);
    u64(r.message_start_time);
    u64(r.message_end_time);
    u32(static_cast<uint32_t>(r.channel_message_counts.size() * 10));
    for (const auto& [id, n] : r.channel_message_counts) {
        u16(id);
        u64(n);
    }
    end(at);
}

void RecordWriter::metadata(const Metadata& r) {
    size_t at = begin(Op::kMetadata);
    str(r.name);
    map(r.metadata);
    end(at);
}

void RecordWriter::metadata_index(const MetadataIndex& r) {
    size_t at = begin(Op::kMetadataIndex);
    u64(r.offset);
    u64(r.length);
    str(r.name);
    end(at);
}

void RecordWriter::summary_offset(const SummaryOffset& r) {
    size_t at = begin(Op::kSummaryOffset);
    u8(r.group_opcode);
    u64(r.group_start);
    u64(r.group_length);
    end(at);
}

void RecordWriter::data_end(uint32_t data_section_crc) {
    size_t at = begin(Op::kDataEnd);
    u32(data_section_crc);
    end(at);
}

// ---- reading -----------------------------------------------------------------------------------

uint8_t Cursor::u8() {
    if (!ok_ || remaining() < 1) {
        ok_ = false;
        return 0;
    }
    return b_[at_++];
}

uint64_t Cursor::le(int n) {
    if (!ok_ || remaining() < static_cast<size_t>(n)) {
        ok_ = false;
        return 0;
    }
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t{b_[at_ + i]} << (8 * i);
    at_ += n;
    return v;
}

ByteSpan Cursor::bytes(uint64_t n) {
    if (!ok_ || remaining() < n) {
        ok_ = false;
        return {};
    }
    ByteSpan s = b_.subspan(at_, n);
    at_ += n;
    return s;
}

std::string Cursor::str() {
    ByteSpan s = bytes(u32());
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
}

StringMap Cursor::map() {
    StringMap m;
    Cursor c(bytes(u32()));
    while (ok_ && c.ok() && c.remaining() > 0) {
        std::string k = c.str();
        std::string v = c.str();
        if (c.ok()) m.emplace(std::move(k), std::move(v));
    }
    if (!c.ok()) ok_ = false;
    return m;
}

std::map<uint16_t, uint64_t> Cursor::u16_u64_map() {
    std::map<uint16_t, uint64_t> m;
    Cursor c(bytes(u32()));
    while (ok_ && c.ok() && c.remaining() > 0) {
        uint16_t k = c.u16();
        uint64_t v = c.u64();
        if (c.ok()) m[k] = v;
    }
    if (!c.ok()) ok_ = false;
    return m;
}

bool RecordScanner::next(RawRecord& r) {
    if (at_ >= b_.size()) return false;
    if (b_.size() - at_ < kRecordPrefix) {
        truncated_ = true;
        return false;
    }
    Cursor c(b_.subspan(at_));
    uint8_t op = c.u8();
    uint64_t len = c.u64();
    if (len > b_.size() - at_ - kRecordPrefix) {
        truncated_ = true;
        return false;
    }
    r.op = static_cast<Op>(op);
    r.content = b_.subspan(at_ + kRecordPrefix, len);
    r.offset = base_ + at_;
    at_ += kRecordPrefix + len;
    return true;
}

namespace {
Error short_record(std::string_view what) {
    return make_error("mcap: {} record is shorter than its fields", what);
}
}  // namespace

Result<Header> parse_header(ByteSpan b) {
    Cursor c(b);
    Header r{c.str(), c.str()};
    if (!c.ok()) return short_record("Header");
    return r;
}

Result<Footer> parse_footer(ByteSpan b) {
    Cursor c(b);
    Footer r;
    r.summary_start = c.u64();
    r.summary_offset_start = c.u64();
    r.summary_crc = c.u32();
    if (!c.ok()) return short_record("Footer");
    return r;
}

Result<Schema> parse_schema(ByteSpan b) {
    Cursor c(b);
    Schema r;
    r.id = c.u16();
    r.name = c.str();
    r.encoding = c.str();
    ByteSpan d = c.bytes(c.u32());
    if (!c.ok()) return short_record("Schema");
    r.data.assign(d.begin(), d.end());
    return r;
}

Result<Channel> parse_channel(ByteSpan b) {
    Cursor c(b);
    Channel r;
    r.id = c.u16();
    r.schema_id = c.u16();
    r.topic = c.str();
    r.message_encoding = c.str();
    r.metadata = c.map();
    if (!c.ok()) return short_record("Channel");
    return r;
}

Result<MessageView> parse_message(ByteSpan b) {
    Cursor c(b);
    MessageView r;
    r.channel_id = c.u16();
    r.sequence = c.u32();
    r.log_time = c.u64();
    r.publish_time = c.u64();
    if (!c.ok()) return short_record("Message");
    r.data = c.bytes(c.remaining());
    return r;
}

Result<ChunkView> parse_chunk(ByteSpan b) {
    Cursor c(b);
    ChunkView r;
    r.message_start_time = c.u64();
    r.message_end_time = c.u64();
    r.uncompressed_size = c.u64();
    r.uncompressed_crc = c.u32();
    r.compression = c.str();
    r.records = c.bytes(c.u64());
    if (!c.ok()) return short_record("Chunk");
    return r;
}

Result<MessageIndex> parse_message_index(ByteSpan b) {
    Cursor c(b);
    MessageIndex r;
    r.channel_id = c.u16();
    Cursor a(c.bytes(c.u32()));
    while (c.ok() && a.ok() && a.remaining() > 0) {
        uint64_t t = a.u64();
        uint64_t o = a.u64();
        if (a.ok()) r.records.emplace_back(t, o);
    }
    if (!c.ok() || !a.ok()) return short_record("MessageIndex");
    return r;
}

Result<ChunkIndex> parse_chunk_index(ByteSpan b) {
    Cursor c(b);
    ChunkIndex r;
    r.message_start_time = c.u64();
    r.message_end_time = c.u64();
    r.chunk_start_offset = c.u64();
    r.chunk_length = c.u64();
    r.message_index_offsets = c.u16_u64_map();
    r.message_index_length = c.u64();
    r.compression = c.str();
    r.compressed_size = c.u64();
    r.uncompressed_size = c.u64();
    if (!c.ok()) return short_record("ChunkIndex");
    return r;
}

Result<Attachment> parse_attachment(ByteSpan b) {
    Cursor c(b);
    Attachment r;
    r.log_time = c.u64();
    r.create_time = c.u64();
    r.name = c.str();
    r.content_type = c.str();
    ByteSpan d = c.bytes(c.u64());
    size_t fields_end = c.pos();
    uint32_t crc = c.u32();
    if (!c.ok()) return short_record("Attachment");
    if (crc != 0) {
        uint32_t actual = crc32(b.first(fields_end));
        if (actual != crc)
            return make_error("mcap: attachment '{}' CRC mismatch: stored {:08x}, computed {:08x}",
                              r.name, crc, actual);
    }
    r.data.assign(d.begin(), d.end());
    return r;
}

Result<AttachmentIndex> parse_attachment_index(ByteSpan b) {
    Cursor c(b);
    AttachmentIndex r;
    r.offset = c.u64();
    r.length = c.u64();
    r.log_time = c.u64();
    r.create_time = c.u64();
    r.data_size = c.u64();
    r.name = c.str();
    r.content_type = c.str();
    if (!c.ok()) return short_record("AttachmentIndex");
    return r;
}

Result<Statistics> parse_statistics(ByteSpan b) {
    Cursor c(b);
    Statistics r;
    r.message_count = c.u64();
    r.schema_count = c.u16();
    r.channel_count = c.u32();
    r.attachment_count = c.u32();
    r.metadata_count = c.u32();
    r.chunk_count = c.u32();
    r.message_start_time = c.u64();
    r.message_end_time = c.u64();
    r.channel_message_counts = c.u16_u64_map();
    if (!c.ok()) return short_record("Statistics");
    return r;
}

Result<Metadata> parse_metadata(ByteSpan b) {
    Cursor c(b);
    Metadata r;
    r.name = c.str();
    r.metadata = c.map();
    if (!c.ok()) return short_record("Metadata");
    return r;
}

Result<MetadataIndex> parse_metadata_index(ByteSpan b) {
    Cursor c(b);
    MetadataIndex r;
    r.offset = c.u64();
    r.length = c.u64();
    r.name = c.str();
    if (!c.ok()) return short_record("MetadataIndex");
    return r;
}

Result<SummaryOffset> parse_summary_offset(ByteSpan b) {
    Cursor c(b);
    SummaryOffset r;
    r.group_opcode = c.u8();
    r.group_start = c.u64();
    r.group_length = c.u64();
    if (!c.ok()) return short_record("SummaryOffset");
    return r;
}

Result<uint32_t> parse_data_end(ByteSpan b) {
    Cursor c(b);
    uint32_t crc = c.u32();
    if (!c.ok()) return short_record("DataEnd");
    return crc;
}

}  // namespace holo::bag::mcap
