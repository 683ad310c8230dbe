#pragma once
// Files that other processes may read while this one writes them: caches under the cache root,
// reports, calibration. A reader sees either no file or the whole file, never a partial one, and
// two processes that write the same file at once (CTest runs tests in parallel; exhibits restart
// nodes at any moment) each write their own temporary file, so neither can rename the other's.
//
// Thread-safety: every function is reentrant.

#include <filesystem>
#include <string_view>
#include <utility>

#include "shared/core/result.hpp"

namespace holo::files {

/// A temporary name beside `path`, unique to this process, thread and call:
/// "<dir>/.<stem>.tmp-<pid>-<tid>-<n><ext>". The extension is kept, so writers that pick a format
/// from it (OpenCV's imwrite, OpenEXR) write the same format to the temporary name.
std::filesystem::path temp_path_for(const std::filesystem::path& path);

/// Renames `tmp` to `path` (atomic on one filesystem; replaces an existing file). On failure the
/// temporary file is removed and the error names both paths.
Result<void> commit_temp(const std::filesystem::path& tmp, const std::filesystem::path& path);

/// Writes `bytes` to `path` atomically, creating the parent folders.
Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Calls `write(tmp)` (returning Result<void>) with a unique temporary path beside `path`, then
/// renames it into place. Creates the parent folders first; removes the temporary file when
/// `write` fails.
template <typename Write>
Result<void> write_atomic(const std::filesystem::path& path, Write&& write) {
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    const std::filesystem::path tmp = temp_path_for(path);
    Result<void> r = std::forward<Write>(write)(tmp);
    if (!r) {
        std::filesystem::remove(tmp, ec);
        return r;
    }
    return commit_temp(tmp, path);
}

/// The one cache root of every tool and node: $HOLO_CACHE_DIR, else $XDG_CACHE_HOME/holopyramid,
/// else $HOME/.cache/holopyramid, else <build>/cache. What lives below it (docs/architecture.md):
/// frames/ (synthetic camera frames), gt/ (ground truth), tracer/ (panoramas and prefiltered
/// pyramids).
std::filesystem::path cache_root();

}  // namespace holo::files
