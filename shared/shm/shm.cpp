#include "shared/shm/shm.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <grp.h>
#include <linux/futex.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

namespace holo::shm {
namespace {

std::string errno_text(int e) { return std::strerror(e); }

// /proc/<pid>/stat: "pid (comm) S ppid ... starttime(22) ...". comm may hold spaces and ')', so
// parse from the last ')'.
bool read_stat(int32_t pid, char* state, uint64_t* start) {
    char path[64];
    std::snprintf(path, sizeof(path), "/proc/%d/stat", pid);
    int fd = ::open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    char buf[1024];
    ssize_t n = ::read(fd, buf, sizeof(buf) - 1);
    ::close(fd);
    if (n <= 0) return false;
    buf[n] = '\0';
    char* p = std::strrchr(buf, ')');
    if (!p || p[1] != ' ') return false;
    p += 2;
    *state = *p;
    // After ')' come fields 3 (state) .. ; starttime is field 22, i.e. 19 fields after state.
    for (int field = 3; field < 22; ++field) {
        p = std::strchr(p, ' ');
        if (!p) return false;
        ++p;
    }
    *start = std::strtoull(p, nullptr, 10);
    return true;
}

}  // namespace

namespace {
// Sets the mode (and group) of a freshly created object, independent of the umask.
Result<void> apply_access(int fd, const std::string& name, const ShmAccess& access) {
    if (access.shared() && ::fchown(fd, static_cast<uid_t>(-1), static_cast<gid_t>(access.gid)) != 0) {
        int e = errno;
        return make_error("shm segment {}: cannot give it to group {}: {} (the user must be a "
                          "member of that group)", name, access.gid, errno_text(e));
    }
    if (::fchmod(fd, static_cast<mode_t>(access.mode())) != 0) {
        int e = errno;
        return make_error("shm segment {}: cannot set mode {:04o}: {}", name, access.mode(),
                          errno_text(e));
    }
    return ok();
}
}  // namespace

Result<ShmAccess> group_access(std::string_view group) {
    if (group.empty()) return ShmAccess::owner_only();
    const std::string g(group);
    std::vector<char> buf(16384);
    struct group gr {};
    struct group* found = nullptr;
    gid_t gid = 0;
    const bool numeric = g.find_first_not_of("0123456789") == std::string::npos;
    if (numeric) {
        errno = 0;
        char* end = nullptr;
        const unsigned long long v = std::strtoull(g.c_str(), &end, 10);
        if (errno != 0 || v >= 0xffffffffull)
            return make_error("shm group '{}': not a valid gid (0..4294967294)", g);
        gid = static_cast<gid_t>(v);
        if (::getgrgid_r(gid, &gr, buf.data(), buf.size(), &found) != 0 || !found)
            return make_error("shm group '{}': no group has this gid (see /etc/group)", g);
    } else {
        if (::getgrnam_r(g.c_str(), &gr, buf.data(), buf.size(), &found) != 0 || !found)
            return make_error("shm group '{}': no such group (see /etc/group; a name or a gid)", g);
        gid = found->gr_gid;
    }
    if (::geteuid() != 0 && ::getegid() != gid) {
        const int n = ::getgroups(0, nullptr);
        std::vector<gid_t> mine(n > 0 ? static_cast<size_t>(n) : 0);
        const int got = n > 0 ? ::getgroups(n, mine.data()) : 0;
        if (std::find(mine.begin(), mine.begin() + std::max(got, 0), gid) == mine.begin() + std::max(got, 0))
            return make_error("shm group '{}' (gid {}): this user (uid {}) is not a member, so it "
                              "cannot give segments to it (usermod -aG {} USER, then log in again)",
                              g, gid, ::geteuid(), found->gr_name);
    }
    return ShmAccess::group(gid);
}

Result<Mapping> Mapping::create(const std::string& name, size_t bytes, bool* existed,
                                const ShmAccess& access) {
    if (existed) *existed = false;
    int fd = ::shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        int e = errno;
        if (e == EEXIST && existed) *existed = true;
        return make_error("shm segment {}: create failed: {}", name, errno_text(e));
    }
    if (auto a = apply_access(fd, name, access); !a) {
        ::close(fd);
        ::shm_unlink(name.c_str());
        return a.error();
    }
    // fallocate, not just ftruncate: tmpfs pages are reserved now, so a full /dev/shm fails here
    // with ENOSPC instead of killing a node with SIGBUS in the middle of a frame later.
    int fe = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));
    if (fe != 0) {
        ::close(fd);
        ::shm_unlink(name.c_str());
        return make_error("shm segment {}: cannot reserve {} bytes: {}", name, bytes,
                          errno_text(fe));
    }
    auto m = map(fd, name, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE);
    if (!m) ::shm_unlink(name.c_str());
    return m;
}

Result<Mapping> Mapping::map(int fd, const std::string& name, size_t bytes, int prot, int flags) {
    void* p = ::mmap(nullptr, bytes, prot, flags, fd, 0);
    int e = errno;
    ::close(fd);
    if (p == MAP_FAILED)
        return make_error("shm segment {}: mmap of {} bytes failed: {}", name, bytes, errno_text(e));
    Mapping m;
    m.data_ = static_cast<std::byte*>(p);
    m.size_ = bytes;
    m.name_ = name;
    return m;
}

Result<Mapping> Mapping::open(const std::string& name, bool writable) {
    int fd = ::shm_open(name.c_str(), (writable ? O_RDWR : O_RDONLY) | O_CLOEXEC, 0);
    if (fd < 0) {
        int e = errno;
        return make_error("shm segment {}: open failed: {}", name, errno_text(e));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        int e = errno;
        ::close(fd);
        return make_error("shm segment {}: fstat failed: {}", name, errno_text(e));
    }
    if (st.st_size <= 0) {
        ::close(fd);
        return make_error("shm segment {}: is empty (being created, or left by a crash)", name);
    }
    size_t bytes = static_cast<size_t>(st.st_size);
    // A writable mapping is a node's (a writer's or a reader's): MAP_POPULATE maps every page now,
    // so its first frames do not pay a page fault per 4 KiB. A read-only one is a monitor's
    // (ring::topic_stats, list_topics, status segments), which reads a header and a table: it
    // maps lazily, as populating a 52 MiB views ring cost ~11 ms a look-up (bench_ring --stats-cost).
    return map(fd, name, bytes, writable ? PROT_READ | PROT_WRITE : PROT_READ,
               MAP_SHARED | (writable ? MAP_POPULATE : 0));
}

Mapping::Mapping(Mapping&& o) noexcept : data_(o.data_), size_(o.size_), name_(std::move(o.name_)) {
    o.data_ = nullptr;
    o.size_ = 0;
}

Mapping& Mapping::operator=(Mapping&& o) noexcept {
    if (this != &o) {
        if (data_) ::munmap(data_, size_);
        data_ = o.data_;
        size_ = o.size_;
        name_ = std::move(o.name_);
        o.data_ = nullptr;
        o.size_ = 0;
    }
    return *this;
}

Mapping::~Mapping() {
    if (data_) ::munmap(data_, size_);
}

Result<void> unlink(const std::string& name) {
    if (::shm_unlink(name.c_str()) != 0 && errno != ENOENT) {
        int e = errno;
        return make_error("shm segment {}: unlink failed: {}", name, errno_text(e));
    }
    return ok();
}

Result<std::vector<std::string>> list(std::string_view name_prefix) {
    std::string dir(kShmDir);
    DIR* d = ::opendir(dir.c_str());
    if (!d) {
        int e = errno;
        return make_error("cannot list {}: {}", dir, errno_text(e));
    }
    std::vector<std::string> out;
    while (dirent* ent = ::readdir(d)) {
        std::string_view n(ent->d_name);
        if (n.substr(0, name_prefix.size()) != name_prefix) continue;
        std::string full(1, '/');
        full.append(n.data(), n.size());
        out.push_back(std::move(full));
    }
    ::closedir(d);
    std::sort(out.begin(), out.end());
    return out;
}

Result<uint64_t> free_bytes(std::string_view dir) {
    struct statvfs s {};
    std::string d(dir);
    if (::statvfs(d.c_str(), &s) != 0) {
        int e = errno;
        return make_error("statvfs({}) failed: {}", d, errno_text(e));
    }
    return uint64_t{s.f_bavail} * uint64_t{s.f_frsize};
}

uint64_t start_ticks(int32_t pid) {
    char state = 0;
    uint64_t start = 0;
    if (!read_stat(pid, &state, &start)) return 0;
    return start;
}

ProcessId self() {
    static const ProcessId me = [] {
        ProcessId p;
        p.pid = static_cast<int32_t>(::getpid());
        p.start_ticks = start_ticks(p.pid);
        return p;
    }();
    // A fork()ed child inherits the static: refresh when the pid changed.
    int32_t pid = static_cast<int32_t>(::getpid());
    if (pid != me.pid) return ProcessId{pid, start_ticks(pid)};
    return me;
}

bool alive(int32_t pid, uint64_t ticks) {
    if (pid <= 0) return false;
    char state = 0;
    uint64_t start = 0;
    if (read_stat(pid, &state, &start)) {
        if (state == 'Z' || state == 'X' || state == 'x') return false;
        return ticks == 0 || start == ticks;
    }
    // No /proc entry (or not readable): fall back to a signal probe.
    if (::kill(pid, 0) == 0) return true;
    return errno == EPERM;
}

bool alive(const ProcessId& p) { return alive(p.pid, p.start_ticks); }

bool alive_low32(int32_t pid, uint32_t start_low) {
    if (pid <= 0) return false;
    if (::kill(pid, 0) != 0 && errno == ESRCH) return false;  // the common dead case, no /proc
    char state = 0;
    uint64_t start = 0;
    if (!read_stat(pid, &state, &start)) return ::kill(pid, 0) == 0 || errno == EPERM;
    if (state == 'Z' || state == 'X' || state == 'x') return false;
    return start_low == 0 || static_cast<uint32_t>(start) == start_low;
}

int64_t now_ns() {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

bool futex_wait(std::atomic<uint32_t>* word, uint32_t expected, std::chrono::nanoseconds timeout) {
    static_assert(sizeof(std::atomic<uint32_t>) == sizeof(uint32_t));
    timespec ts{};
    timespec* tsp = nullptr;
    if (timeout.count() >= 0) {
        ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
        ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
        tsp = &ts;
    }
    long r = ::syscall(SYS_futex, reinterpret_cast<uint32_t*>(word), FUTEX_WAIT, expected, tsp,
                       nullptr, 0);
    if (r == 0) return true;
    return errno != ETIMEDOUT;
}

int futex_wake(std::atomic<uint32_t>* word, int count) {
    long r = ::syscall(SYS_futex, reinterpret_cast<uint32_t*>(word), FUTEX_WAKE, count, nullptr,
                       nullptr, 0);
    return r < 0 ? 0 : static_cast<int>(r);
}

}  // namespace holo::shm
