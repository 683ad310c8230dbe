#pragma once
// Helpers shared by the bag tests: unique temp paths and deterministic payloads.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "shared/bag/mcap.hpp"

namespace holo::bag::testing {

/// A fresh path under the temp dir, unique per process and name. The directory is removed when
/// the test process exits normally (forked children leave with _exit and do not remove it).
inline std::string temp_path(const std::string& name) {
    struct Dir {
        std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("holo_bag_test_" + std::to_string(::getpid()));
        Dir() { std::filesystem::create_directories(path); }
        ~Dir() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    };
    static Dir dir;
    return (dir.path / name).string();
}

/// Payload of message i: a size that varies with i and bytes that depend on i and position.
inline mcap::Bytes payload(uint64_t i, size_t base = 100) {
    mcap::Bytes b(base + (i * 37) % 1000);
    for (size_t k = 0; k < b.size(); ++k) b[k] = static_cast<uint8_t>((i * 131 + k * 7 + (k >> 5)) & 0xff);
    return b;
}

inline mcap::Bytes read_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return mcap::Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

inline void write_file(const std::string& path, mcap::ByteSpan b) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace holo::bag::testing
