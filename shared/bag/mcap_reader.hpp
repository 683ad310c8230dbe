#pragma once
// An MCAP reader over a memory-mapped file (or a caller's buffer). It reads files from any
// conforming writer: chunked or not, schemas/channels inside or outside chunks, with or without a
// summary (without one it scans the data section). Every chunk's CRC is checked when it is
// decompressed; verify() also checks the data-section and summary CRCs and the indexes.
// Thread-safety: const methods may be called from several threads; read_messages is not const.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "shared/bag/mcap.hpp"

namespace holo::bag::mcap {

struct Summary {
    std::map<uint16_t, Schema> schemas;
    std::map<uint16_t, Channel> channels;
    std::vector<ChunkIndex> chunk_indexes;
    std::vector<AttachmentIndex> attachment_indexes;
    std::vector<MetadataIndex> metadata_indexes;
    std::optional<Statistics> statistics;
    bool has_summary_section = false;
};

class Reader {
public:
    /// Maps `path`, checks both magics and the footer, reads the summary (its CRC is checked).
    static Result<Reader> open(const std::string& path);
    /// Reads from `bytes`, which must outlive the Reader (fuzzing, tests).
    static Result<Reader> from_memory(ByteSpan bytes);

    Reader(Reader&&) noexcept;
    Reader& operator=(Reader&&) noexcept;
    ~Reader();

    const Header& header() const { return header_; }
    const Footer& footer() const { return footer_; }
    const Summary& summary() const { return summary_; }
    uint64_t file_size() const { return data_.size(); }

    /// Called per message in file order; return false to stop.
    using MessageFn = std::function<bool(const Channel&, const MessageView&)>;
    /// Visits messages with log_time >= start_time. Chunks that end earlier are skipped without
    /// decompressing when the summary already named every channel.
    Result<void> read_messages(const MessageFn& fn, uint64_t start_time = 0);
    /// All attachments (CRC-checked).
    Result<std::vector<Attachment>> attachments() const;
    Result<std::vector<Metadata>> metadata() const;
    /// Data-section CRC, every chunk CRC, chunk/message/attachment indexes against the records
    /// they point at, and the statistics against what the data section holds.
    Result<void> verify();

private:
    Reader() = default;
    Result<void> init();
    Result<void> read_summary();
    Result<void> add_schema(Schema s);
    Result<void> add_channel(Channel c);
    Result<RawRecord> record_at(uint64_t offset, uint64_t length) const;

    ByteSpan data_;
    void* map_ = nullptr;
    size_t map_size_ = 0;
    Header header_;
    Footer footer_;
    uint64_t data_end_ = 0;  ///< where the data-section scan stops (summary start or footer)
    Summary summary_;
    Bytes chunk_buf_;
};

}  // namespace holo::bag::mcap
