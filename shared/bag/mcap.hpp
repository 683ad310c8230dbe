#pragma once
// MCAP records (https://mcap.dev/spec, major version 0) and their little-endian serialization.
// Written from the specification; docs/bag_format.md says which records this project writes and
// in which order. Everything here is plain data: the records as the reader and writer
// (mcap_reader.hpp, mcap_writer.hpp) take and return them. Their serialization, which only this
// library's own files include, is detail/mcap_codec.hpp.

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

/// One record in a buffer: its opcode and content (bounds already checked).
struct RawRecord {
    Op op;
    ByteSpan content;
    uint64_t offset;  ///< of the opcode byte within the buffer that was scanned
};

}  // namespace holo::bag::mcap
