#pragma once
// Messages of the demo graph (test-pattern publisher -> relay -> subscriber).

#include "msgs/message.hpp"

namespace holo::msgs {

/// A block of bytes with a checksum, for the runtime's own tests and demo.
struct Blob {
    static constexpr std::string_view kTypeName = "holo/Blob";
    static constexpr uint32_t kVersion = 1;
    Header header;
    uint64_t size;           ///< payload bytes after this struct
    uint64_t checksum;       ///< FNV-1a 64 of the payload
    uint64_t payload_offset; ///< bytes from message start to the payload
};
static_assert(sizeof(Blob) == 48 + 24);

}  // namespace holo::msgs
