#include "shared/shm/shm.hpp"

#include <gtest/gtest.h>
#include <grp.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

namespace holo::shm {
namespace {

using namespace std::chrono_literals;

std::string unique_name(const char* what) {
    return "/holo_shmtest_" + std::to_string(::getpid()) + "_" + what;
}

TEST(Shm, CreateOpenExistedAndUnlink) {
    const std::string name = unique_name("a");
    auto m = Mapping::create(name, 10000);
    ASSERT_TRUE(m.ok()) << m.error().message;
    EXPECT_EQ(m->size(), 10000u);
    EXPECT_EQ(m->data()[9999], std::byte{0});
    m->data()[17] = std::byte{42};
    bool existed = false;
    auto again = Mapping::create(name, 10000, &existed);
    EXPECT_FALSE(again.ok());
    EXPECT_TRUE(existed);
    auto o = Mapping::open(name);
    ASSERT_TRUE(o.ok());
    EXPECT_EQ(o->size(), 10000u);
    EXPECT_EQ(o->data()[17], std::byte{42});
    auto l = list("holo_shmtest_" + std::to_string(::getpid()));
    ASSERT_TRUE(l.ok());
    ASSERT_EQ(l->size(), 1u);
    EXPECT_EQ((*l)[0], name);
    EXPECT_TRUE(unlink(name).ok());
    EXPECT_TRUE(unlink(name).ok());  // missing is fine
    EXPECT_FALSE(Mapping::open(name).ok());
    EXPECT_EQ(o->data()[17], std::byte{42});  // the mapping outlives the name
}

mode_t mode_of(const std::string& name, gid_t* gid = nullptr) {
    struct stat st {};
    if (::stat((std::string(kShmDir) + name).c_str(), &st) != 0) return 07777;
    if (gid) *gid = st.st_gid;
    return st.st_mode & 07777;
}

TEST(Shm, SegmentsAreOwnerOnlyWhateverTheUmask) {
    for (mode_t mask : {mode_t{0}, mode_t{002}, mode_t{022}, mode_t{077}}) {
        const mode_t old = ::umask(mask);
        const std::string name = unique_name("mode") + std::to_string(mask);
        auto m = Mapping::create(name, 4096);
        ::umask(old);
        ASSERT_TRUE(m.ok()) << m.error().message;
        EXPECT_EQ(mode_of(name), 0600u) << "umask " << std::oct << mask;
        EXPECT_TRUE(unlink(name).ok());
    }
}

TEST(Shm, GroupAccessSetsModeAndGroup) {
    const mode_t old = ::umask(077);
    const std::string name = unique_name("group");
    const gid_t mine = ::getgid();
    auto m = Mapping::create(name, 4096, nullptr, ShmAccess::group(mine));
    ::umask(old);
    ASSERT_TRUE(m.ok()) << m.error().message;
    gid_t gid = 0;
    EXPECT_EQ(mode_of(name, &gid), 0660u);
    EXPECT_EQ(gid, mine);
    EXPECT_TRUE(unlink(name).ok());
    EXPECT_EQ(ShmAccess{}.mode(), 0600u);
    EXPECT_FALSE(ShmAccess::owner_only().shared());
}

TEST(Shm, GroupTheUserIsNotInIsRefusedAndLeavesNothing) {
    // Root may give a segment to any group: the check runs in a child that drops to nobody
    // (65534) first. 65533 is a group nobody is not a member of, so the kernel refuses the chown.
    const std::string name = unique_name("badgroup");
    pid_t child = ::fork();
    if (child == 0) {
        if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 ||
                                 ::setuid(65534) != 0))
            ::_exit(2);
        auto m = Mapping::create(name, 4096, nullptr, ShmAccess::group(65533));
        if (m.ok()) ::_exit(3);
        if (m.error().message.find("group 65533") == std::string::npos) ::_exit(4);
        ::_exit(0);
    }
    int st = 0;
    ASSERT_EQ(::waitpid(child, &st, 0), child);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 0) << "2: cannot drop privileges, 3: accepted, 4: unclear message";
    EXPECT_EQ(mode_of(name), 07777u) << "the refused segment was left in /dev/shm";
    (void)unlink(name);
}

TEST(Shm, GroupAccessResolvesNamesAndGids) {
    const gid_t mine = ::getegid();
    const struct group* g = ::getgrgid(mine);
    ASSERT_NE(g, nullptr) << "this user's group " << mine << " has no /etc/group entry";
    const std::string name = g->gr_name;
    auto by_name = group_access(name);
    ASSERT_TRUE(by_name.ok()) << by_name.error().message;
    EXPECT_EQ(by_name->gid, int64_t{mine});
    EXPECT_EQ(by_name->mode(), 0660u);
    auto by_gid = group_access(std::to_string(mine));
    ASSERT_TRUE(by_gid.ok()) << by_gid.error().message;
    EXPECT_EQ(*by_gid, *by_name);
    auto none = group_access("");
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->shared());
    auto missing = group_access("holo_no_such_group");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("shm group 'holo_no_such_group': no such group"), std::string::npos)
        << missing.error().message;
    auto huge = group_access("99999999999");
    ASSERT_FALSE(huge.ok());
    EXPECT_NE(huge.error().message.find("not a valid gid"), std::string::npos) << huge.error().message;
}

TEST(Shm, GroupAccessRefusesAGroupTheUserIsNotIn) {
    // As nobody (a root test drops to it in a child): group 0 (root) is one nobody is not in.
    pid_t child = ::fork();
    if (child == 0) {
        if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 ||
                                 ::setuid(65534) != 0))
            ::_exit(2);
        if (::getegid() == 0) ::_exit(5);
        auto a = group_access("0");
        if (a.ok()) ::_exit(3);
        if (a.error().message.find("is not a member") == std::string::npos) ::_exit(4);
        ::_exit(0);
    }
    int st = 0;
    ASSERT_EQ(::waitpid(child, &st, 0), child);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 0) << "2: cannot drop privileges, 3: accepted, 4: unclear message, "
                                     "5: the test user is in group 0";
}

TEST(Shm, FreeBytes) {
    auto f = free_bytes();
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_GT(*f, 0u);
    EXPECT_FALSE(free_bytes("/nonexistent_dir_for_holo").ok());
}

TEST(Shm, LivenessSeesDeathZombiesAndPidReuse) {
    ProcessId me = self();
    EXPECT_EQ(me.pid, ::getpid());
    EXPECT_GT(me.start_ticks, 0u);
    EXPECT_TRUE(alive(me));
    EXPECT_FALSE(alive(ProcessId{me.pid, me.start_ticks + 1}));  // same pid, another process
    EXPECT_TRUE(alive_low32(me.pid, static_cast<uint32_t>(me.start_ticks)));
    EXPECT_FALSE(alive_low32(me.pid, static_cast<uint32_t>(me.start_ticks + 1)));
    EXPECT_FALSE(alive(ProcessId{0x7ffffff0, 0}));
    pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    // Not reaped yet: a zombie is not alive.
    for (int i = 0; i < 500; ++i) {
        if (!alive(child, 0)) break;
        std::this_thread::sleep_for(2ms);
    }
    EXPECT_FALSE(alive(child, 0));
    EXPECT_FALSE(alive_low32(child, 0));
    int st;
    ::waitpid(child, &st, 0);
    EXPECT_FALSE(alive(child, 0));
}

TEST(Shm, FutexTimesOutAndWakesAcrossProcesses) {
    const std::string name = unique_name("futex");
    auto m = Mapping::create(name, 4096);
    ASSERT_TRUE(m.ok());
    auto* word = reinterpret_cast<std::atomic<uint32_t>*>(m->data());
    auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(futex_wait(word, 0, 20ms));
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 15ms);
    EXPECT_TRUE(futex_wait(word, 7, 1s));  // the word is not 7: returns at once
    pid_t child = ::fork();
    if (child == 0) {
        // Wait for the parent's change, bounded; exit 0 only if it arrived.
        auto deadline = std::chrono::steady_clock::now() + 10s;
        while (word->load() == 0 && std::chrono::steady_clock::now() < deadline)
            futex_wait(word, 0, 1s);
        ::_exit(word->load() == 1 ? 0 : 1);
    }
    std::this_thread::sleep_for(30ms);
    word->store(1);
    futex_wake(word);
    int st = 0;
    ::waitpid(child, &st, 0);
    EXPECT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 0);
    (void)unlink(name);
}

}  // namespace
}  // namespace holo::shm
