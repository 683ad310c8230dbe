#include "shared/core/atomic_file.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>

namespace holo::files {
namespace fs = std::filesystem;

fs::path temp_path_for(const fs::path& path) {
    static std::atomic<uint64_t> counter{0};
    const long tid = ::syscall(SYS_gettid);
    const std::string name = fmt::format(".{}.tmp-{}-{}-{}{}", path.stem().string(), ::getpid(), tid,
                                         counter.fetch_add(1, std::memory_order_relaxed),
                                         path.extension().string());
    return path.has_parent_path() ? path.parent_path() / name : fs::path(name);
}

Result<void> commit_temp(const fs::path& tmp, const fs::path& path) {
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        std::error_code ec;
        fs::remove(tmp, ec);
        return make_error("{}: cannot rename {} into place: {}", path.string(), tmp.string(), std::strerror(e));
    }
    return {};
}

Result<void> write_file_atomic(const fs::path& path, std::string_view bytes) {
    return write_atomic(path, [&](const fs::path& tmp) -> Result<void> {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) return make_error("{}: cannot write: {}", tmp.string(), std::strerror(errno));
        const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
        const bool closed = std::fclose(f) == 0;
        if (!wrote || !closed) return make_error("{}: short write", tmp.string());
        return {};
    });
}

fs::path cache_root() {
    if (const char* x = std::getenv("HOLO_CACHE_DIR"); x && *x) return x;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "holopyramid";
    if (const char* x = std::getenv("HOME"); x && *x) return fs::path(x) / ".cache/holopyramid";
    return fs::path(HOLO_BINARY_DIR) / "cache";
}

}  // namespace holo::files
