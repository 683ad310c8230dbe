#pragma once
// A temporary directory for one test: unique per process and name, removed with everything in it
// when the TempDir goes out of scope.

#include <filesystem>
#include <string>
#include <string_view>

namespace holo::testing {

class TempDir {
public:
    /// <temp dir>/holo_<name>_<pid>_<n>, created (n counts TempDirs of this process).
    explicit TempDir(std::string_view name);
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return path_; }
    /// path() / name, as a string (for command lines).
    std::string file(std::string_view name) const { return (path_ / name).string(); }

private:
    std::filesystem::path path_;
};

}  // namespace holo::testing
