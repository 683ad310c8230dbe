#pragma once
// POSIX shared memory plumbing under the rings: named segments (shm_open + mmap), free space in
// /dev/shm, process identity that survives pid reuse, and cross-process futexes. Knows nothing of
// rings or message types (shared/ring does).
// Failure policy: every resource failure is a Result naming the segment and errno text.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::shm {

/// Directory where POSIX shm objects appear on Linux.
inline constexpr std::string_view kShmDir = "/dev/shm";

/// Who besides the owner may open a segment. The default is owner-only: mode 0600, set with
/// fchmod after shm_open, so the process umask neither widens nor narrows it. group(gid) shares
/// the segment read-write with one group: mode 0660 and the group set with fchown (the creating
/// user must be a member of that group, else create() fails naming the gid).
///     shm::Mapping::create(name, bytes, nullptr, shm::ShmAccess::group(1001));
struct ShmAccess {
    static constexpr int64_t kOwnerOnly = -1;
    int64_t gid = kOwnerOnly;  ///< group given read-write access; kOwnerOnly = nobody but the owner

    static ShmAccess owner_only() { return {}; }
    static ShmAccess group(uint32_t gid) { return ShmAccess{int64_t{gid}}; }
    bool shared() const { return gid >= 0; }
    /// 0600 owner-only, 0660 shared with the group.
    uint32_t mode() const { return shared() ? 0660u : 0600u; }
    bool operator==(const ShmAccess&) const = default;
};

/// The access for a launch file's group option: `group` is a group name ("video") or a numeric
/// gid ("44"). Fails, naming the group, when no such group exists or when this user is neither
/// root nor a member of it (the chown at create() would be refused). Empty: owner-only.
///     auto a = shm::group_access(launch.shm_group);  // then ring::create_segment(p, spec, *a)
Result<ShmAccess> group_access(std::string_view group);

/// A mapped shm object (read-write). Move-only; unmaps on destruction (the object stays).
/// Thread-safety: the object is a handle; what is stored in the mapping is the caller's business.
class Mapping {
public:
    /// Creates a new object of `bytes` (zero-filled, pages reserved with fallocate so a full
    /// /dev/shm fails here, not later with SIGBUS) with O_EXCL. When it exists already, fails
    /// and sets *existed = true (if given) so the caller can inspect and reclaim it.
    /// `access`: who may open it; owner-only (0600, whatever the umask) unless a group is given.
    static Result<Mapping> create(const std::string& name, size_t bytes, bool* existed = nullptr,
                                  const ShmAccess& access = {});
    /// Maps an existing object whole (its size is taken from fstat).
    static Result<Mapping> open(const std::string& name, bool writable = true);

    Mapping() = default;
    Mapping(Mapping&& o) noexcept;
    Mapping& operator=(Mapping&& o) noexcept;
    Mapping(const Mapping&) = delete;
    Mapping& operator=(const Mapping&) = delete;
    ~Mapping();

    std::byte* data() const { return data_; }
    size_t size() const { return size_; }
    const std::string& name() const { return name_; }
    bool valid() const { return data_ != nullptr; }

private:
    /// Maps `bytes` of `fd` (closed here either way) as segment `name`.
    static Result<Mapping> map(int fd, const std::string& name, size_t bytes, int prot, int flags);

    std::byte* data_ = nullptr;
    size_t size_ = 0;
    std::string name_;
};

/// shm_unlink; a missing object is not an error.
Result<void> unlink(const std::string& name);
/// Names (with leading '/') of the objects in /dev/shm that start with "/" + `name_prefix`.
Result<std::vector<std::string>> list(std::string_view name_prefix);

/// Free bytes for unprivileged users in `dir` (statvfs f_bavail * f_frsize).
Result<uint64_t> free_bytes(std::string_view dir = kShmDir);

/// A process as recorded in shared memory: pid plus its start time (clock ticks since boot,
/// /proc/<pid>/stat field 22), so a reused pid is not mistaken for the recorded process.
struct ProcessId {
    int32_t pid = 0;
    uint64_t start_ticks = 0;  ///< 0 = unknown: only the pid is checked
};
/// This process.
ProcessId self();
/// Start time of `pid`, 0 when it does not exist (or /proc is not readable).
uint64_t start_ticks(int32_t pid);
/// True while the process runs: it exists, is not a zombie, and (if known) started at start_ticks.
bool alive(const ProcessId& p);
bool alive(int32_t pid, uint64_t start_ticks);
/// As alive(), comparing only the low 32 bits of the start time (0 = pid only), with one signal
/// probe and at most one /proc read.
bool alive_low32(int32_t pid, uint32_t start_ticks_low);

/// CLOCK_MONOTONIC in nanoseconds (the clock of msgs::Header::stamp_ns).
int64_t now_ns();

/// FUTEX_WAIT on a word in shared memory (not FUTEX_PRIVATE: works across processes): sleeps
/// while *word == expected, at most `timeout` (negative = forever). Returns false on timeout,
/// true when woken or when the word had changed already (also on EINTR: callers re-check).
bool futex_wait(std::atomic<uint32_t>* word, uint32_t expected, std::chrono::nanoseconds timeout);
/// FUTEX_WAKE up to `count` sleepers on `word`; returns how many were woken.
int futex_wake(std::atomic<uint32_t>* word, int count = 0x7fffffff);

}  // namespace holo::shm
