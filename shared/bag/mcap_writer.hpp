#pragma once
// A chunked, indexed MCAP writer. File layout (docs/bag_format.md):
//   magic, Header, { Schema | Channel | Attachment | Metadata | Chunk + its Message Indexes }*,
//   Data End, summary (Schemas, Channels, Chunk Indexes, Attachment Indexes, Metadata Indexes,
//   Statistics), Summary Offsets, Footer, magic.
// Schemas and Channels are written outside chunks the moment they are added, so a file cut off by
// SIGKILL keeps every definition that any complete chunk needs; each chunk reaches the kernel with
// one write(2) per record as soon as it is full, so a killed recorder loses at most the chunk it
// was filling (`holo bag recover` rebuilds the summary from the rest).
// With `background`, chunks are compressed and every record is written by a worker thread in the
// order the calls were made (the file is byte-identical to a foreground write); the caller only
// appends messages to the open chunk, so a recorder does not stall on compression.
// Thread-safety: one thread owns a Writer (the worker, if any, is internal).

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "shared/bag/mcap.hpp"

namespace holo::bag::mcap {

struct WriterOptions {
    Compression compression = Compression::kZstd;
    int level = 0;                       ///< 0 = the library's fast default (zstd 1, lz4 fast)
    uint64_t chunk_size = 4u << 20;      ///< close a chunk once its uncompressed records reach this
    std::string profile = "ros2";
    std::string library = "holo-bag";
    bool fsync_chunks = false;           ///< fdatasync after every chunk (power loss, not just SIGKILL)
    bool background = false;             ///< compress and write on a worker thread
    uint32_t max_pending_chunks = 2;     ///< background: write() waits when this many are queued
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

    /// Messages so far; chunk_count counts chunks already written to the file.
    Statistics statistics() const;
    uint64_t bytes_written() const { return offset_.load(); }

private:
    /// One unit of file output, run in call order (inline, or on the worker).
    struct Job {
        enum Kind { kRecord, kAttachment, kMetadata, kChunk } kind = kRecord;
        Bytes bytes;  ///< a serialized record, or a chunk's uncompressed records
        std::map<uint16_t, MessageIndex> index;
        uint64_t start = 0, end = 0;
        AttachmentIndex attachment;
        MetadataIndex metadata;
    };

    Writer(int fd, WriterOptions options);
    Result<void> write_bytes(ByteSpan b, bool data_section = true);
    Result<void> submit(Job job);
    void run(Job& job);
    void write_chunk(Job& job);
    void worker();
    Result<void> sticky_error() const;

    int fd_;
    WriterOptions opt_;
    std::atomic<uint64_t> offset_{0};
    uint32_t data_crc_ = 0;
    bool closed_ = false;
    std::atomic<bool> failed_{false};  ///< a write failed: offsets are unknown, later calls fail
    std::string error_;                ///< guarded by mu_
    uint16_t next_schema_ = 1;
    uint16_t next_channel_ = 1;
    std::map<uint16_t, Schema> schemas_;
    std::map<uint16_t, Channel> channels_;

    Bytes chunk_;                 ///< uncompressed records of the open chunk
    uint64_t chunk_start_ = 0, chunk_end_ = 0;
    std::map<uint16_t, MessageIndex> chunk_msg_index_;
    Statistics stats_;            ///< message statistics (caller's thread)

    // Owned by whoever runs jobs (the worker, or the caller when there is none); the caller reads
    // them after the worker has been joined.
    Bytes packed_;                ///< compressed chunk records (reused)
    Bytes scratch_;               ///< record headers and index records (reused)
    std::vector<ChunkIndex> chunk_indexes_;
    std::vector<AttachmentIndex> attachment_indexes_;
    std::vector<MetadataIndex> metadata_indexes_;
    std::atomic<uint32_t> chunks_written_{0};

    mutable std::mutex mu_;
    std::condition_variable work_cv_, done_cv_;
    std::deque<Job> queue_;       ///< guarded by mu_
    uint32_t queued_chunks_ = 0;  ///< guarded by mu_
    std::vector<Bytes> spare_;    ///< recycled chunk buffers, guarded by mu_
    bool stop_ = false;           ///< guarded by mu_
    std::thread thread_;
};

}  // namespace holo::bag::mcap
