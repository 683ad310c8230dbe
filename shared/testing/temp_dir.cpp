#include "shared/testing/temp_dir.hpp"

#include <unistd.h>

#include <atomic>

namespace holo::testing {

TempDir::TempDir(std::string_view name) {
    static std::atomic<int> counter{0};
    std::string leaf = "holo_";
    leaf += name;
    leaf += '_' + std::to_string(::getpid()) + '_' + std::to_string(counter++);
    path_ = std::filesystem::temp_directory_path() / leaf;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    std::filesystem::create_directories(path_, ec);
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

}  // namespace holo::testing
