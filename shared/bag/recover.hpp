#pragma once
// Rebuilds a valid, indexed MCAP file from a damaged one (a recording cut off by SIGKILL or a full
// disk): every record up to the first one that is cut off or fails its CRC is kept, the summary,
// indexes and statistics are written anew.

#include <optional>
#include <string>

#include "shared/bag/mcap_writer.hpp"

namespace holo::bag {

struct RecoverReport {
    uint64_t chunks_kept = 0;
    uint64_t chunks_dropped = 0;     ///< failed CRC or decompression (skipped, scan goes on)
    uint64_t messages = 0;
    uint64_t attachments = 0;
    uint64_t metadata = 0;
    uint64_t bytes_scanned = 0;      ///< of the input, up to where its records stopped making sense
    uint64_t bytes_dropped = 0;      ///< input bytes after that point
    bool had_data_end = false;       ///< the input was already complete up to its Data End
    std::string stop_reason;
};

/// Reads `in`, writes `out`. Compression of the output: `compression` or that of the first chunk.
Result<RecoverReport> recover(const std::string& in, const std::string& out,
                              std::optional<mcap::Compression> compression = std::nullopt);

}  // namespace holo::bag
