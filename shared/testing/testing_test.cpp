// The harness itself: exit statuses of real programs (/bin/true, /bin/false, /bin/sleep), a child
// that ignores SIGTERM is killed and reaped, the destructor never leaves a process, exec errors
// come back as errors, environment and logs reach the child, and a ShmPrefix removes exactly the
// segments under its prefix.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "msgs/test_pattern.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"
#include "shared/testing/temp_dir.hpp"

namespace holo::testing {
namespace {

using namespace std::chrono_literals;

/// True once no process has this pid (reaped, not a zombie of ours).
bool gone(pid_t pid) { return ::kill(pid, 0) == -1 && errno == ESRCH; }

TEST(HarnessProcess, TrueAndFalseExitWithTheirCodes) {
    auto t = NodeProcess::spawn({"/bin/true"});
    ASSERT_TRUE(t.ok()) << t.error().message;
    EXPECT_EQ(t->wait(5s), ExitStatus::exited(0));
    EXPECT_TRUE(t->status().success());
    EXPECT_EQ(t->pid(), -1) << "reaped";
    auto f = NodeProcess::spawn({"/bin/false"});
    ASSERT_TRUE(f.ok());
    const ExitStatus s = f->wait(5s);
    EXPECT_EQ(s, ExitStatus::exited(1));
    EXPECT_FALSE(s.success());
    EXPECT_TRUE(WIFEXITED(s.raw) && WEXITSTATUS(s.raw) == 1) << "raw is the waitpid status word";
}

TEST(HarnessProcess, SleepIsStillRunningThenStopsOnSigterm) {
    auto p = NodeProcess::spawn({"/bin/sleep", "30"});
    ASSERT_TRUE(p.ok());
    const pid_t pid = p->pid();
    EXPECT_TRUE(p->wait(50ms).running());
    EXPECT_TRUE(p->running());
    EXPECT_EQ(p->stop(SIGTERM, 5s), ExitStatus::signaled(SIGTERM));
    EXPECT_EQ(p->status().describe(), fmt::format("signal {} ({})", SIGTERM, strsignal(SIGTERM)));
    EXPECT_TRUE(gone(pid));
    EXPECT_EQ(p->stop(), ExitStatus::signaled(SIGTERM)) << "stopping a reaped child changes nothing";
}

TEST(HarnessProcess, ChildIgnoringSigtermIsKilledAfterTheGrace) {
    SpawnOptions o;
    TempDir dir("ignore_term");
    o.log = dir.file("child.log");
    // The shell ignores SIGTERM, says so, then becomes sleep, which keeps the ignored disposition.
    auto p = NodeProcess::spawn_shell("trap '' TERM; echo ignoring; exec /bin/sleep 30", o);
    ASSERT_TRUE(p.ok());
    auto ready = p->wait_for_log("ignoring", 5s);
    ASSERT_TRUE(ready.ok()) << ready.error().message;
    const pid_t pid = p->pid();
    p->signal(SIGTERM);
    EXPECT_TRUE(p->wait(200ms).running()) << "SIGTERM is ignored";
    EXPECT_EQ(p->stop(SIGTERM, 200ms), ExitStatus::signaled(SIGKILL));
    EXPECT_TRUE(gone(pid));
}

TEST(HarnessProcess, DestructorStopsAndReaps) {
    pid_t pid = -1, ignoring = -1;
    {
        auto p = NodeProcess::spawn({"/bin/sleep", "30"});
        ASSERT_TRUE(p.ok());
        pid = p->pid();
        SpawnOptions o;
        o.stop_grace = 100ms;
        o.quiet = true;
        auto q = NodeProcess::spawn_shell("trap '' TERM; exec /bin/sleep 30", o);
        ASSERT_TRUE(q.ok());
        ignoring = q->pid();
        NodeProcess moved = std::move(*q);  // the moved-from one owns nothing any more
        EXPECT_EQ(q->pid(), -1);
        EXPECT_EQ(moved.pid(), ignoring);
    }
    EXPECT_TRUE(gone(pid));
    EXPECT_TRUE(gone(ignoring));
}

TEST(HarnessProcess, ExecFailureIsAnError) {
    auto p = NodeProcess::spawn({"/nonexistent/holo_no_such_node", "--name", "x"});
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.error().message.find("exec /nonexistent/holo_no_such_node: No such file or directory"),
              std::string::npos)
        << p.error().message;
    auto empty = NodeProcess::spawn({});
    EXPECT_FALSE(empty.ok());
}

TEST(HarnessProcess, EnvironmentAndLogReachTheChild) {
    TempDir dir("env");
    SpawnOptions o;
    o.env = {"HOLO_TESTING_A=first", "HOME=/replaced"};
    o.log = dir.file("sub/env.log");  // parents are created
    auto p = NodeProcess::spawn_shell("echo \"a=$HOLO_TESTING_A home=$HOME\"; echo err >&2; exit 3", o);
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_EQ(p->wait(5s), ExitStatus::exited(3));
    EXPECT_EQ(p->log(), "a=first home=/replaced\nerr\n");
    EXPECT_EQ(read_text(p->log_path()), p->log());
}

TEST(HarnessProcess, WaitForLogFailsEarlyWhenTheChildExits) {
    TempDir dir("early");
    SpawnOptions o;
    o.log = dir.file("early.log");
    auto p = NodeProcess::spawn_shell("echo started; exit 2", o);
    ASSERT_TRUE(p.ok());
    const auto t0 = std::chrono::steady_clock::now();
    auto r = p->wait_for_log("ready", 20s);
    ASSERT_FALSE(r.ok());
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s) << "did not wait for the whole timeout";
    EXPECT_NE(r.error().message.find("ended (exit code 2)"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("started"), std::string::npos) << "the log's tail: " << r.error().message;
}

TEST(HarnessProcess, ForkChildRunsTheFunctionInAChildThatCanBeKilled) {
    TempDir dir("fork");
    SpawnOptions o;
    o.log = dir.file("fork.log");
    o.env = {"HOLO_TESTING_F=forked"};
    int where = 1;
    auto p = NodeProcess::fork_child(
        [&] {
            where = 2;  // the child's copy
            std::printf("pid %d env %s\n", int(::getpid()), std::getenv("HOLO_TESTING_F"));
            return 4;  // stdio is flushed before _exit
        },
        o);
    ASSERT_TRUE(p.ok()) << p.error().message;
    const pid_t pid = p->pid();
    EXPECT_EQ(p->wait(5s), ExitStatus::exited(4));
    EXPECT_EQ(p->log(), fmt::format("pid {} env forked\n", pid)) << "only the child's output, once";
    EXPECT_EQ(where, 1) << "the function ran in the child, not here";
    EXPECT_EQ(std::getenv("HOLO_TESTING_F"), nullptr);

    SpawnOptions quiet;
    quiet.quiet = true;
    auto busy = NodeProcess::fork_child(
        [] {
            for (;;) ::pause();
            return 0;
        },
        quiet);
    ASSERT_TRUE(busy.ok());
    const pid_t busy_pid = busy->pid();
    EXPECT_TRUE(busy->wait(50ms).running());
    EXPECT_EQ(busy->kill(), ExitStatus::signaled(SIGKILL));
    EXPECT_TRUE(gone(busy_pid));
    EXPECT_FALSE(NodeProcess::fork_child(nullptr).ok());
}

TEST(HarnessRun, CapturesOutputAndExitCode) {
    auto r = run({"/bin/sh", "-c", "echo out; echo err >&2; exit 4"});
    EXPECT_EQ(r.status, ExitStatus::exited(4));
    EXPECT_EQ(r.text, "out\nerr\n");
    r = run_shell("HOLO_TESTING_B=x; echo $HOLO_TESTING_B");
    EXPECT_TRUE(r.status.success());
    EXPECT_EQ(r.text, "x\n");
    r = run({"/bin/sleep", "30"}, 100ms);
    EXPECT_EQ(r.status, ExitStatus::signaled(SIGKILL)) << "killed after the timeout";
    r = run({"/nonexistent/x"});
    EXPECT_EQ(r.status, ExitStatus::exited(127));
    EXPECT_NE(r.text.find("No such file"), std::string::npos) << r.text;
}

TEST(HarnessText, TailKeepsTheLastLines) {
    EXPECT_EQ(tail("a\nb\nc\n", 2), "b\nc\n");
    EXPECT_EQ(tail("a\nb\nc", 1), "c");
    EXPECT_EQ(tail("a\nb\n", 5), "a\nb\n");
    EXPECT_EQ(tail("", 3), "");
}

const ring::TopicSpec kBlob{"t/blob", ring::type_id<msgs::Blob>(), 4096, 4};

TEST(HarnessShmPrefix, RemovesEverySegmentUnderItAndNothingElse) {
    std::string name;
    // A neighbour whose prefix starts the same: not under ours, must survive.
    ShmPrefix neighbour_prefix("shmprefixx");
    const std::string& neighbour = neighbour_prefix.str();
    ASSERT_TRUE(neighbour_prefix.create_ring(kBlob).ok());
    {
        ShmPrefix prefix("shmprefix");
        name = prefix.str();
        EXPECT_EQ(name, "t" + std::to_string(::getpid()) + "_shmprefix");
        EXPECT_TRUE(prefix.entries().empty());
        ASSERT_TRUE(prefix.create_ring(kBlob).ok());
        ASSERT_TRUE(prefix.create_ring({"t/other/deep", ring::type_id<msgs::Blob>(), 4096, 4}).ok());
        auto bad = prefix.create_ring({"t/bad name", ring::type_id<msgs::Blob>(), 4096, 4});
        ASSERT_FALSE(bad.ok());
        EXPECT_NE(bad.error().message.find("ring t/bad name under prefix " + name), std::string::npos)
            << bad.error().message;
        auto st = prefix.create_status("node");
        ASSERT_TRUE(st.ok()) << st.error().message;
        EXPECT_EQ(st->name(), "/holo-node." + name + ".node");
        EXPECT_EQ((*st)->magic, node_status::kStatusMagic);
        EXPECT_EQ((*st)->version, node_status::kStatusVersion);
        EXPECT_EQ((*st)->launcher_pid, ::getpid()) << "this test is the node's launcher";
        // A segment a node made under the prefix by itself counts too.
        ASSERT_TRUE(ring::create_segment(name, {"made/by/node", ring::type_id<msgs::Blob>(), 4096, 4}).ok());
        EXPECT_EQ(prefix.entries().size(), 4u);
        EXPECT_EQ(shm_entries(name), prefix.entries());
    }
    EXPECT_TRUE(shm_entries(name).empty());
    EXPECT_FALSE(ring::topic_stats(name, "t/blob").ok());
    EXPECT_TRUE(ring::topic_stats(neighbour, "t/blob").ok()) << "another prefix was removed";
    EXPECT_EQ(shm_entries(neighbour).size(), 1u);
}

TEST(HarnessShmPrefix, StartsCleanWhenAnEarlierRunLeftSegments) {
    const std::string name = unique_name("leftover");
    ASSERT_TRUE(ring::create_segment(name, kBlob).ok());  // removed by the ShmPrefix below
    ShmPrefix prefix("leftover");
    EXPECT_TRUE(prefix.entries().empty());
    EXPECT_TRUE(prefix.create_ring(kBlob).ok());
}

TEST(HarnessWaitReady, ReadyStatusOrAnEarlyExit) {
    ShmPrefix prefix("waitready");
    auto st = prefix.create_status("fake");
    ASSERT_TRUE(st.ok());
    auto sleeper = NodeProcess::spawn({"/bin/sleep", "30"});
    ASSERT_TRUE(sleeper.ok());
    EXPECT_FALSE(wait_ready(*sleeper, *st, 50ms).ok()) << "nobody set the state";
    std::thread marker([&] {
        std::this_thread::sleep_for(50ms);
        (*st)->state.store(uint32_t(node_status::State::kReady));
    });
    auto r = wait_ready(*sleeper, *st, 10s);
    marker.join();
    EXPECT_TRUE(r.ok()) << r.error().message;
    (*st)->state.store(uint32_t(node_status::State::kStarting));
    auto quitter = NodeProcess::spawn({"/bin/false"});
    ASSERT_TRUE(quitter.ok());
    r = wait_ready(*quitter, *st, 20s);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("ended (exit code 1) before it was ready"), std::string::npos)
        << r.error().message;
}

TEST(HarnessRunningNode, AMissingBinaryIsAnErrorAndLeavesNothing) {
    ShmPrefix prefix("runningnode");
    auto n = RunningNode::start(prefix, "holo_no_such_node", "ghost", {"--lockstep"});
    ASSERT_FALSE(n.ok());
    EXPECT_NE(n.error().message.find("exec " + bin("holo_no_such_node")), std::string::npos) << n.error().message;
    EXPECT_TRUE(prefix.entries().empty()) << "the status segment went with the failed start";
}

TEST(HarnessRunningNode, ANodeThatExitsBeforeReadyIsAnErrorWithItsLog) {
    ShmPrefix prefix("runningnode2");
    // A "node" that says something and exits without ever reporting ready.
    TempDir dir("runningnode2");
    const std::string script = dir.file("ghost.sh");
    std::ofstream(script) << "#!/bin/sh\necho \"cannot start: $*\" >&2\nexit 3\n";
    std::filesystem::permissions(script, std::filesystem::perms::owner_all);
    auto n = RunningNode::start(prefix, script, "ghost", {"--lockstep"});
    ASSERT_FALSE(n.ok());
    EXPECT_NE(n.error().message.find(script + " ended (exit code 3) before it was ready"), std::string::npos)
        << n.error().message;
    EXPECT_NE(n.error().message.find("--name ghost --prefix " + prefix.str() + " --status /holo-node." +
                                     prefix.str() + ".ghost --lockstep"),
              std::string::npos)
        << "the command line a launcher gives: " << n.error().message;
    EXPECT_NE(n.error().message.find("cannot start"), std::string::npos) << "its log: " << n.error().message;
    EXPECT_TRUE(prefix.entries().empty());
}

TEST(HarnessRingWait, ReadSamplesCopiesWhatWasPublished) {
    ShmPrefix prefix("ringwait");
    ASSERT_TRUE(prefix.create_ring(kBlob).ok());
    auto reader = ring::Reader::open(prefix.str(), kBlob.topic, kBlob.type, ring::Mode::kLockstep);
    ASSERT_TRUE(reader.ok());
    EXPECT_EQ(lockstep_readers(prefix.str(), kBlob.topic), 1u);
    EXPECT_EQ(readers_attached(prefix.str(), kBlob.topic), 1u);
    EXPECT_EQ(lockstep_readers(prefix.str(), "no/such"), 0u);
    auto writer = ring::Writer::open(prefix.str(), kBlob.topic, kBlob.type);
    ASSERT_TRUE(writer.ok());
    // In lockstep the writer waits for the reader: it publishes from another thread.
    std::vector<std::vector<std::byte>> sent;
    std::thread publisher([&] {
        for (int i = 0; i < 3; ++i) {
            auto slot = writer->acquire(5s);
            if (slot.empty()) return;
            const size_t n = 200 + 10 * size_t(i);
            for (size_t k = 0; k < n; ++k) slot[k] = std::byte(i * 31 + int(k));
            sent.emplace_back(slot.begin(), slot.begin() + long(n));
            writer->commit(n);
        }
    });
    auto got = read_samples(*reader, 5, 1s);
    publisher.join();
    ASSERT_EQ(sent.size(), 3u);
    EXPECT_EQ(got, sent) << "three of the five asked for, then the timeout";
    int calls = 0;
    EXPECT_TRUE(wait_until([&] { return ++calls == 3; }, 5s, 1ms));
    EXPECT_FALSE(wait_until([] { return false; }, 20ms));
}

TEST(HarnessTempDir, IsRemovedWithItsContents) {
    std::filesystem::path p;
    {
        TempDir a("tmp"), b("tmp");
        EXPECT_NE(a.path(), b.path());
        p = a.path();
        ASSERT_TRUE(std::filesystem::is_directory(p));
        std::ofstream(a.file("x.txt")) << "x";
        EXPECT_EQ(read_text(a.file("x.txt")), "x");
    }
    EXPECT_FALSE(std::filesystem::exists(p));
}

TEST(HarnessPaths, BinAndSourceAreRootedInTheBuild) {
    EXPECT_EQ(bin("holo-launch"), std::string(HOLO_BINARY_DIR) + "/bin/holo-launch");
    EXPECT_TRUE(std::filesystem::exists(source("shared/testing/node_process.hpp")));
}

}  // namespace
}  // namespace holo::testing
