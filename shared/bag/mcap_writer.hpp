#pragma once
// A chunked, indexed MCAP writer. File layout (docs/bag_format.md):
//   magic, Header, { Schema | Channel | Attachment | Metadata | Chunk + its Message Indexes }*,
//   Data End, summary (Schemas, Channels, Chunk Indexes, Attachment Indexes, Metadata Indexes,
//   Statistics), Summary Offsets, Footer, magic.
// Schemas and Channels are written outside chunks the moment they are added, so a file cut off by
// SIGKILL keeps every definition that any complete chunk needs; each chunk reaches the kernel with
// one write(2) per record as soon as it is full, so a killed recorder loses at most the chunk it
// was filling (`holo bag recover` rebuilds the summary from the rest).
// Thread-safety: none; one thread owns a Writer.

#include <memory>
#include <string>

#include "shared/bag/mcap.hpp"

namespace holo::bag::mcap {

struct WriterOptions {
    Compression compression = Compression::kZstd;
    int level = 0;                       ///< 0 = the library's fast default (zstd 1, lz4 fast)
    uint64_t chunk_size = 4u << 20;      ///< close a chunk once its uncompressed records reach this
    std::string profile = "ros2";
    std::string library = "holo-bag";
    bool fsync_chunks = false;           ///< fdatasync after every chunk (power loss, not just SIGKILL)
};

class Writer {
public:
    /// Creates (truncates) `path` and writes the magic and Header.
    static Result<std::unique_ptr<Writer>> create(const std::string& path, WriterOptions options);
    ~Writer();
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

    /// Writes a Schema record; id 0 assigns the next free id. Returns the id.
    Result<uint16_t> add_schema(Schema schema);
    /// Writes a Channel record; id 0 assigns the next free id. Returns the id.
    Result<uint16_t> add_channel(Channel channel);
    /// Appends a message to the open chunk (its data is copied); closes the chunk when full.
    Result<void> write(const MessageView& message);
    /// Writes an Attachment record (outside chunks, as the spec requires).
    Result<void> attach(const Attachment& attachment);
    Result<void> add_metadata(const Metadata& metadata);
    /// Closes the open chunk now (no-op when it is empty).
    Result<void> flush_chunk();
    /// Writes the last chunk, Data End, the summary and the footer. Idempotent.
    Result<void> close();

    const Statistics& statistics() const { return stats_; }
    uint64_t bytes_written() const { return offset_; }

private:
    Writer(int fd, WriterOptions options);
    Result<void> write_bytes(ByteSpan b, bool data_section = true);

    int fd_;
    WriterOptions opt_;
    uint64_t offset_ = 0;
    uint32_t data_crc_ = 0;
    bool closed_ = false;
    bool failed_ = false;  ///< a write failed: offsets are unknown, so every later call fails
    uint16_t next_schema_ = 1;
    uint16_t next_channel_ = 1;
    std::map<uint16_t, Schema> schemas_;
    std::map<uint16_t, Channel> channels_;

    Bytes chunk_;                 ///< uncompressed records of the open chunk
    Bytes packed_;                ///< compressed chunk records (reused)
    Bytes scratch_;               ///< record headers and index records (reused)
    uint64_t chunk_start_ = 0, chunk_end_ = 0;
    std::map<uint16_t, MessageIndex> chunk_msg_index_;

    std::vector<ChunkIndex> chunk_indexes_;
    std::vector<AttachmentIndex> attachment_indexes_;
    std::vector<MetadataIndex> metadata_indexes_;
    Statistics stats_;
};

}  // namespace holo::bag::mcap
