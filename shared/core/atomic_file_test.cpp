#include "shared/core/atomic_file.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace holo::files {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const char* tag) {
    fs::path d = fs::temp_directory_path() / ("holo_atomic_" + std::string(tag) + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string read_all(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

size_t entries(const fs::path& d) { return size_t(std::distance(fs::directory_iterator(d), fs::directory_iterator{})); }

TEST(AtomicFile, TemporaryNamesAreUniqueAndKeepTheExtension) {
    const fs::path p = "/some/dir/theta_1024x512.exr";
    const fs::path a = temp_path_for(p), b = temp_path_for(p);
    EXPECT_NE(a, b);
    EXPECT_EQ(a.parent_path(), p.parent_path()) << "beside the file, so the rename stays on one filesystem";
    EXPECT_EQ(a.extension(), ".exr") << "writers that pick a format by extension still do";
    EXPECT_NE(a.filename().string().find(std::to_string(::getpid())), std::string::npos);
}

TEST(AtomicFile, WritesCreatesParentsAndLeavesNoTemporary) {
    const fs::path d = fresh_dir("write");
    ASSERT_TRUE(write_file_atomic(d / "a/b/c.txt", "hello\n"));
    EXPECT_EQ(read_all(d / "a/b/c.txt"), "hello\n");
    EXPECT_EQ(entries(d / "a/b"), 1u);
    fs::remove_all(d);
}

TEST(AtomicFile, FailedWriterLeavesNothing) {
    const fs::path d = fresh_dir("fail");
    auto r = write_atomic(d / "x.bin", [](const fs::path& tmp) -> Result<void> {
        std::ofstream(tmp) << "partial";
        return make_error("the writer failed");
    });
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().message, "the writer failed");
    EXPECT_EQ(entries(d), 0u);
    fs::remove_all(d);
}

// Processes and threads that write the same file at once (as the tracers of two CTest cases wrote
// one panorama): every write succeeds, and a reader only ever sees one writer's whole content.
TEST(AtomicFile, ConcurrentWritersOfOneFileAllSucceedAndReadersSeeWholeFiles) {
    const fs::path d = fresh_dir("race");
    const fs::path target = d / "theta.bin";
    constexpr int kProcs = 4, kThreads = 4, kWrites = 50;
    auto content = [](int who) { return std::string(64 * 1024 + who, char('a' + who % 26)); };
    std::vector<pid_t> kids;
    for (int p = 0; p < kProcs; ++p) {
        pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            std::vector<std::thread> ts;
            bool all_ok = true;
            for (int t = 0; t < kThreads; ++t)
                ts.emplace_back([&, who = p * kThreads + t] {
                    for (int i = 0; i < kWrites; ++i) all_ok &= bool(write_file_atomic(target, content(who)));
                });
            for (auto& t : ts) t.join();
            std::_Exit(all_ok ? 0 : 1);
        }
        kids.push_back(pid);
    }
    int torn = 0, reads = 0;
    for (int i = 0; i < 400; ++i) {
        std::string s = read_all(target);
        if (s.empty()) continue;  // not written yet
        ++reads;
        const int who = int(s.size()) - 64 * 1024;
        if (who < 0 || who >= kProcs * kThreads || s != content(who)) ++torn;
    }
    for (pid_t k : kids) {
        int status = 0;
        ASSERT_EQ(::waitpid(k, &status, 0), k);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a writer's write failed";
    }
    EXPECT_EQ(torn, 0) << "of " << reads << " reads";
    EXPECT_EQ(entries(d), 1u) << "no temporary file is left";
    fs::remove_all(d);
}

TEST(AtomicFile, CacheRootFollowsTheEnvironment) {
    const char* old = std::getenv("HOLO_CACHE_DIR");
    const std::string saved = old ? old : "";
    ::setenv("HOLO_CACHE_DIR", "/var/tmp/holo-test-cache", 1);
    EXPECT_EQ(cache_root(), fs::path("/var/tmp/holo-test-cache"));
    ::setenv("HOLO_CACHE_DIR", "", 1);
    ::setenv("XDG_CACHE_HOME", "/xdg", 1);
    EXPECT_EQ(cache_root(), fs::path("/xdg/holopyramid"));
    ::unsetenv("XDG_CACHE_HOME");
    if (old) ::setenv("HOLO_CACHE_DIR", saved.c_str(), 1); else ::unsetenv("HOLO_CACHE_DIR");
}

}  // namespace
}  // namespace holo::files
