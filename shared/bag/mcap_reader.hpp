#pragma once
// An MCAP reader over a memory-mapped file (or a caller's buffer). It reads files from any
// conforming writer: chunked or not, schemas/channels inside or outside chunks, with or without a
// summary (without one it scans the data section). Every chunk's CRC is checked when it is
// decompressed; verify() also checks the data-section and summary CRCs and the indexes, and
// reports which of those checks the file allowed (CRCs are optional in MCAP).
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

/// What Reader::verify() could check. A writer may leave CRCs out (0 in the file) and a file may
/// have no summary; those checks are then not made and the report says so, rather than passing.
struct VerifyReport {
    bool data_end = false;           ///< a Data End record closes the data section
    bool data_crc = false;           ///< it held a data section CRC, and the CRC matched
    bool summary = false;            ///< the file has a summary section
    bool summary_crc = false;        ///< the footer held a summary CRC (checked at open), and it matched
    uint64_t chunks = 0;             ///< chunks decompressed and scanned
    uint64_t chunk_crcs = 0;         ///< of them, those with a CRC (every one matched)
    uint64_t attachments = 0;
    uint64_t attachment_crcs = 0;    ///< of them, those with a CRC (every one matched)
    uint64_t messages = 0;
    uint64_t chunk_indexes = 0;      ///< checked against the chunks they name
    uint64_t message_index_entries = 0;
    uint64_t attachment_indexes = 0;
    uint64_t metadata_indexes = 0;
    bool statistics = false;         ///< a Statistics record, checked against the data section

    /// "data section CRC, summary CRC, 3 of 3 chunk CRCs, ..." : what was checked and held.
    std::string checked() const;
    /// What could not be checked and why ("no data section CRC (Data End holds 0)", ...); empty
    /// when every check was made.
    std::string not_checked() const;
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
    /// Data-section CRC, every chunk and attachment CRC, chunk/message/attachment/metadata indexes
    /// against the records they point at, and the statistics against what the data section holds,
    /// as far as the file has them: the report says which checks were made. An error names the
    /// first check that failed.
    Result<VerifyReport> verify();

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
