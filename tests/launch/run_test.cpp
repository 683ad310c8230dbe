// The launcher running real node processes: respawn policy, hot restart of one node in a 4-node
// graph, node stop/start via the CLI, and /dev/shm cleanliness after a clean stop and after a
// SIGKILLed launcher.

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "msgs/camera.hpp"
#include "shared/launch/supervisor.hpp"
#ifdef HOLO_TEST_HAVE_BAG
#include "shared/bag/bag.hpp"
#endif
#include "shared/node/status.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"
#include "shared/testing/temp_dir.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;
using test::data;
using test::LaunchProcess;

uint64_t published(const std::string& prefix, const std::string& topic) {
    auto s = ring::topic_stats(prefix, topic);
    return s ? s->published : 0;
}

TEST(LaunchRun, CleanStopLeavesShmAsItWas) {
    const std::string name = test::unique_name("clean");
    ASSERT_TRUE(test::shm_entries(name).empty());
    {
        LaunchProcess l(data("four_nodes.yaml"), name, {"--duration", "5"});
        ASSERT_TRUE(l.wait_all("running", 4)) << l.log();
        EXPECT_EQ(test::shm_entries(name).size(), 2u + 4u) << "2 rings and 4 status segments while running";
        const int st = l.wait_exit(20);
        ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << st << "\n" << l.log();
        EXPECT_NE(l.log().find("[subscriber] INFO  subscriber: rate"), std::string::npos) << l.log();
        EXPECT_NE(l.log().find("publisher stopped (exit code 0)"), std::string::npos) << l.log();
    }
    EXPECT_TRUE(test::shm_entries(name).empty());
    EXPECT_FALSE(std::filesystem::exists("/tmp/holo-test-" + name + ".sock"));
}

// shm_group: the launch's ring and status segments are 0660 and belong to that group (the user's
// own primary group here, which every user is a member of); without it they are 0600.
TEST(LaunchRun, ShmGroupSharesTheSegmentsWithThatGroup) {
    const std::string name = test::unique_name("group");
    const gid_t gid = ::getgid();
    holo::testing::TempDir dir("shm_group");
    const std::string file = dir.file("group.yaml");
    {
        std::ifstream in(data("four_nodes.yaml"));
        std::ofstream out(file);
        out << "shm_group: " << gid << "\n" << in.rdbuf();
    }
    LaunchProcess l(file, name, {"--duration", "5"});
    ASSERT_TRUE(l.wait_all("running", 4)) << l.log();
    const auto entries = test::shm_entries(name);
    ASSERT_EQ(entries.size(), 2u + 4u) << l.log();
    for (const auto& e : entries) {
        struct stat st {};
        ASSERT_EQ(::stat(("/dev/shm/" + e).c_str(), &st), 0) << e;
        EXPECT_EQ(st.st_mode & 0777, 0660u) << e;
        EXPECT_EQ(st.st_gid, gid) << e;
    }
    const int st = l.wait_exit(20);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << st << "\n" << l.log();
}

TEST(LaunchRun, KilledLauncherLeavesNothingThatBlocksTheNextStart) {
    const std::string name = test::unique_name("killed");
    std::vector<int> pids;
    {
        LaunchProcess l(data("four_nodes.yaml"), name);
        ASSERT_TRUE(l.wait_all("running", 4)) << l.log();
        for (const auto& [n, row] : l.nodes()) pids.push_back(row.pid);
        l.kill_hard();
        // The nodes follow their launcher (PR_SET_PDEATHSIG).
        const auto end = std::chrono::steady_clock::now() + 10s;
        bool all_gone = false;
        while (!all_gone && std::chrono::steady_clock::now() < end) {
            all_gone = true;
            for (int p : pids) all_gone = all_gone && !shm::alive(p, 0);
            std::this_thread::sleep_for(20ms);
        }
        EXPECT_TRUE(all_gone);
        // A SIGKILLed launcher cannot clean up; what it left may already be gone here, though:
        // any other launch starting meanwhile reclaims it (StartReclaimsWhatAKilledLaunchLeft).
    }
    {
        LaunchProcess again(data("four_nodes.yaml"), name, {"--duration", "4"});
        ASSERT_TRUE(again.wait_all("running", 4)) << again.log();
        const int st = again.wait_exit(20);
        ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << again.log();
    }
    EXPECT_TRUE(test::shm_entries(name).empty());
}

/// Waits until none of `pids` runs (nodes follow a killed launcher via PR_SET_PDEATHSIG).
bool all_exited(const std::vector<int>& pids) {
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < end) {
        bool gone = true;
        for (int p : pids) gone = gone && !shm::alive(p, 0);
        if (gone) return true;
        std::this_thread::sleep_for(20ms);
    }
    return false;
}

// A launch of another prefix reclaims the status segments and rings a SIGKILLed launch left.
TEST(LaunchRun, StartReclaimsWhatAKilledLaunchLeft) {
    const std::string dead = test::unique_name("dead");
    const std::string other = test::unique_name("other");
    {
        LaunchProcess l(data("four_nodes.yaml"), dead);
        ASSERT_TRUE(l.wait_all("running", 4)) << l.log();
        std::vector<int> pids;
        for (const auto& [n, row] : l.nodes()) pids.push_back(row.pid);
        l.kill_hard();
        ASSERT_TRUE(all_exited(pids));
    }
    // (Any launch starting meanwhile, e.g. another test's under ctest -j, may reclaim them first,
    // so which start removed them is not checked; LaunchClean checks the reclaim itself.)
    {
        LaunchProcess o(data("four_nodes.yaml"), other, {"--duration", "2"});
        ASSERT_TRUE(o.wait_all("running", 4)) << o.log();
        EXPECT_TRUE(test::shm_entries(dead).empty()) << "status segments and rings of the dead launch";
        EXPECT_EQ(test::shm_entries(other).size(), 6u) << "its own 2 rings and 4 status segments are untouched";
        const int st = o.wait_exit(20);
        ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << o.log();
    }
    EXPECT_TRUE(test::shm_entries(other).empty());
}

#ifdef HOLO_TEST_HAVE_BAG
// bag_player in place of a camera driver (`writes:` in the launch file): the launcher creates the
// ring, the player publishes every recorded frame into it in lockstep, the reader gets them all,
// and the player's end stops the launch cleanly.
TEST(LaunchRun, BagPlayerStandsInForACameraDriver) {
    constexpr uint32_t kFrames = 7;
    const std::string name = test::unique_name("bagcam");
    const std::string path = "/tmp/holo-test-" + name + ".mcap";
    {
        bag::BagWriter::Options opt;
        opt.ros_mirror = false;
        auto w = bag::BagWriter::create(path, opt);
        ASSERT_TRUE(w.ok()) << w.error().message;
        msgs::RgbdFrame probe{};
        const size_t size = msgs::rgbd_frame_size(8, 6, &probe);
        const bag::SlotType type{std::string(msgs::RgbdFrame::kTypeName), msgs::RgbdFrame::kVersion,
                                 msgs::type_hash<msgs::RgbdFrame>()};
        auto h = (*w)->add_topic("cam0/rgbd", type, size);
        ASSERT_TRUE(h.ok()) << h.error().message;
        for (uint32_t i = 0; i < kFrames; ++i) {
            msgs::RgbdFrame f{};
            msgs::rgbd_frame_size(8, 6, &f);
            f.header.seq = i;
            f.header.stamp_ns = 1'000'000'000 + int64_t{i} * 1'000'000;
            std::vector<uint8_t> bytes(size);
            std::memcpy(bytes.data(), &f, sizeof f);
            ASSERT_TRUE((*w)->write_slot(*h, static_cast<uint64_t>(f.header.stamp_ns), bytes).ok());
        }
        ASSERT_TRUE((*w)->close().ok());
    }
    {
        LaunchProcess l(data("good_bag_player.yaml"), name, {"bag:=" + path});
        const int st = l.wait_exit(30);
        ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << st << "\n" << l.log();
        EXPECT_NE(l.log().find(fmt::format("[sink] INFO  sink: received {} frames", kFrames)), std::string::npos)
            << l.log();
        EXPECT_NE(l.log().find("player exited (exit code 0)"), std::string::npos) << l.log();
    }
    EXPECT_TRUE(test::shm_entries(name).empty());
    std::remove(path.c_str());
}
#endif

/// A status segment as a launcher makes it, marked with launcher `pid` (start time unknown).
void fake_status(const std::string& name, int32_t launcher_pid, uint32_t version = node_status::kStatusVersion) {
    auto m = shm::Mapping::create(name, node_status::segment_bytes());
    ASSERT_TRUE(m.ok()) << m.error().message;
    auto* st = reinterpret_cast<node_status::Status*>(m->data());
    st->magic = node_status::kStatusMagic;
    st->version = version;
    st->launcher_pid = launcher_pid;
}

TEST(LaunchClean, RemovesOnlySegmentsOfDeadLaunchers) {
    const std::string p = test::unique_name("clean");
    pid_t child = fork();
    if (child == 0) _exit(0);
    int st = 0;
    ASSERT_EQ(waitpid(child, &st, 0), child);  // a pid that no longer runs
    const std::string dead = "/holo-node." + p + ".gone", live = "/holo-node." + p + ".alive",
                      old = "/holo-node." + p + ".v1";
    fake_status(dead, child);
    fake_status(live, getpid());
    fake_status(old, child, 1);  // another layout: not judged
    const auto removed = launch::reclaim_stale_launches();
    (void)removed;  // a concurrent start elsewhere may have removed `dead` first: check /dev/shm
    EXPECT_FALSE(shm::Mapping::open(dead).ok());
    EXPECT_TRUE(shm::Mapping::open(live).ok());
    EXPECT_TRUE(shm::Mapping::open(old).ok());
    auto [rc, out] = test::run(test::bin("holo-launch") + " --clean");
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("stale segment(s) of dead launches removed"), std::string::npos) << out;
    EXPECT_TRUE(shm::Mapping::open(live).ok()) << "this process runs";
    (void)shm::unlink(live);
    (void)shm::unlink(old);
}

// `holo launch --clean` removes the control sockets nobody listens on (a SIGKILLed launcher's)
// and leaves a live one.
TEST(LaunchClean, RemovesStaleControlSockets) {
    const std::string runtime = "/tmp/holo-test-xdg-" + test::unique_name("sockclean");
    std::filesystem::create_directories(runtime + "/holo");
    std::filesystem::permissions(runtime, std::filesystem::perms::owner_all);
    std::filesystem::permissions(runtime + "/holo", std::filesystem::perms::owner_all);
    const std::string stale = runtime + "/holo/dead.sock", live = runtime + "/holo/alive.sock";
    auto bound = [](const std::string& path, bool listening) {
        const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
        EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0) << path;
        if (listening) {
            EXPECT_EQ(listen(fd, 4), 0);
        }
        return fd;
    };
    close(bound(stale, false));  // the file stays; a connect is refused
    const int live_fd = bound(live, true);
    auto [rc, out] = test::run("XDG_RUNTIME_DIR=" + runtime + " " + test::bin("holo-launch") + " --clean");
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("removed " + stale), std::string::npos) << out;
    EXPECT_NE(out.find("1 stale control socket(s) of dead launches removed"), std::string::npos) << out;
    EXPECT_FALSE(std::filesystem::exists(stale));
    EXPECT_TRUE(std::filesystem::exists(live));
    close(live_fd);
    std::filesystem::remove_all(runtime);
}

TEST(LaunchRun, RespawnWithBackoffThenGiveUp) {
    const std::string name = test::unique_name("respawn");
    LaunchProcess l(data("respawn.yaml"), name, {"--duration", "4"});
    const int st = l.wait_exit(30);
    ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << "crashy failed for good: exit code 1\n" << l.log();
    const std::string log = l.log();
    // Three crashes: respawned after 0.1 s, then 0.2 s (doubling), then the cap of 2 restarts.
    EXPECT_NE(log.find("crashy died (signal 6 (Aborted)); respawning in 0.10 s (restart 1 of at most 2 per 60 s)"),
              std::string::npos) << log;
    EXPECT_NE(log.find("crashy died (signal 6 (Aborted)); respawning in 0.20 s (restart 2 of at most 2 per 60 s)"),
              std::string::npos) << log;
    EXPECT_NE(log.find("crashy died (signal 6 (Aborted)): 3 crashes within 60 s, more than respawn_max 2; giving up"),
              std::string::npos) << log;
    EXPECT_EQ(log.find("respawning in 0.40 s"), std::string::npos) << log;
    // The other nodes ran on and stopped cleanly.
    EXPECT_NE(log.find("steady stopped (exit code 0)"), std::string::npos) << log;
    EXPECT_NE(log.find("listener stopped (exit code 0)"), std::string::npos) << log;
    EXPECT_EQ(log.find("started steady (pid", log.find("started steady (pid") + 1), std::string::npos)
        << "steady started once";
    EXPECT_NE(log.find("stopped with failed nodes: crashy (died (signal 6 (Aborted)); gave up after 2 restarts)"),
              std::string::npos) << log;
}

TEST(LaunchRun, GaveUpNodeShowsFailedAndConfigErrorsAreNotRespawned) {
    const std::string name = test::unique_name("cfgerr");
    LaunchProcess l(data("bad_params_file.yaml"), name, {"--duration", "2"});
    const int st = l.wait_exit(30);
    ASSERT_TRUE(WIFEXITED(st)) << l.log();
    const std::string log = l.log();
    EXPECT_NE(log.find("tests/launch/data/params/bad_publisher.yaml:2:1: rate_hzz: unknown key"), std::string::npos) << log;
    EXPECT_NE(log.find("publisher exited with a configuration error (exit code 78 (bad configuration)); not respawning"),
              std::string::npos) << log;
    EXPECT_EQ(log.find("started publisher", log.find("started publisher") + 1), std::string::npos) << "started once";
}

TEST(LaunchRun, HotRestartOfOneNodeKeepsTheOthersRunning) {
    const std::string name = test::unique_name("hot");
    LaunchProcess l(data("four_nodes.yaml"), name);
    ASSERT_TRUE(l.wait_all("running", 4)) << l.log();
    auto before = l.nodes();
    std::this_thread::sleep_for(300ms);
    const uint64_t relayed_before = published(name, "t/relayed");
    ASSERT_GT(relayed_before, 0u) << l.log();

    // Restart the relay from another thread while this one samples the publisher's ring and the
    // monitor's status every 250 ms (25 frames at 100 Hz): neither may stand still at any point.
    std::atomic<bool> done{false};
    launch::Reply reply;
    std::thread restarter([&] {
        std::this_thread::sleep_for(300ms);
        reply = l.request("restart relay verify:=false");
        std::this_thread::sleep_for(600ms);
        done = true;
    });
    auto monitor_status = shm::Mapping::open(node_status::segment_name(name, "monitor"), false);
    ASSERT_TRUE(monitor_status.ok());
    const auto* ms = reinterpret_cast<const node_status::Status*>(monitor_status->data());
    uint64_t last_pub = published(name, "t/pattern");
    uint64_t last_mon = ms->frames.load();
    int samples = 0;
    while (!done) {
        std::this_thread::sleep_for(250ms);
        const uint64_t pub = published(name, "t/pattern");
        const uint64_t mon = ms->frames.load();
        EXPECT_GT(pub, last_pub) << "publisher stalled during the relay's restart";
        EXPECT_GT(mon, last_mon) << "monitor stalled during the relay's restart";
        last_pub = pub;
        last_mon = mon;
        ++samples;
    }
    restarter.join();
    EXPECT_GE(samples, 3);
    ASSERT_TRUE(reply.ok) << reply.text << "\n" << l.log();
    EXPECT_NE(reply.text.find("relay running"), std::string::npos) << reply.text;

    auto after = l.nodes();
    EXPECT_NE(after["relay"].pid, before["relay"].pid);
    EXPECT_EQ(after["relay"].restarts, 1);
    for (const char* other : {"publisher", "subscriber", "monitor"}) {
        EXPECT_EQ(after[other].pid, before[other].pid) << other;
        EXPECT_EQ(after[other].restarts, 0) << other;
    }
    // The ring survived: the relay's topic counts on from where it was, and the subscriber gets
    // frames again.
    std::this_thread::sleep_for(300ms);
    EXPECT_GT(published(name, "t/relayed"), relayed_before + 5);
    const uint64_t sub_frames = l.nodes()["subscriber"].frames;
    std::this_thread::sleep_for(300ms);
    EXPECT_GT(l.nodes()["subscriber"].frames, sub_frames);
    EXPECT_NE(l.log().find("[relay] INFO  relay: ready"), std::string::npos);
}

TEST(LaunchRun, NodeStopAndStartViaCli) {
    const std::string name = test::unique_name("stopstart");
    LaunchProcess l(data("four_nodes.yaml"), name);
    ASSERT_TRUE(l.wait_all("running", 4)) << l.log();
    const std::string cli = test::bin("holo") + " node --socket " + l.socket();
    auto [rc, out] = test::run(cli + " stop subscriber");
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("subscriber stopped (exit code 0)"), std::string::npos) << out;
    auto n = l.nodes();
    EXPECT_EQ(n["subscriber"].state, "stopped");
    EXPECT_EQ(n["subscriber"].pid, 0);
    EXPECT_EQ(n["publisher"].state, "running");
    std::tie(rc, out) = test::run(cli + " list");
    EXPECT_EQ(rc, 0);
    EXPECT_NE(out.find("stopped"), std::string::npos) << out;
    std::tie(rc, out) = test::run(cli + " start subscriber");
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("subscriber running (pid"), std::string::npos) << out;
    EXPECT_EQ(l.nodes()["subscriber"].state, "running");
    std::tie(rc, out) = test::run(cli + " restart nosuchnode");
    EXPECT_EQ(rc, 1);
    EXPECT_NE(out.find("no node 'nosuchnode'"), std::string::npos) << out;
    // Topic introspection through the same launch.
    const std::string topic = test::bin("holo") + " topic --socket " + l.socket();
    std::tie(rc, out) = test::run(topic + " echo t/relayed --count 2");
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("checksum"), std::string::npos) << out;
    EXPECT_NE(out.find(" ok\n"), std::string::npos) << out;
    std::tie(rc, out) = test::run(topic + " list");
    EXPECT_NE(out.find("t/pattern"), std::string::npos) << out;
    EXPECT_NE(out.find("holo/Blob"), std::string::npos) << out;
    l.terminate();
    const int st = l.wait_exit(20);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << l.log();
    EXPECT_TRUE(test::shm_entries(name).empty());
}

}  // namespace
}  // namespace holo

namespace holo {
namespace {

// Two launches of the same file side by side, told apart by name; the CLI finds them through the
// control directory ($XDG_RUNTIME_DIR/holo, private to this test).
TEST(LaunchRun, SeveralLaunchesAtOnce) {
    const std::string a = test::unique_name("multi_a"), b = test::unique_name("multi_b");
    const std::string runtime = "/tmp/holo-test-xdg-" + test::unique_name("multi");
    std::filesystem::create_directories(runtime + "/holo");
    std::filesystem::permissions(runtime, std::filesystem::perms::owner_all);
    std::filesystem::permissions(runtime + "/holo", std::filesystem::perms::owner_all);
    setenv("XDG_RUNTIME_DIR", runtime.c_str(), 1);
    auto run_in = [&](const std::string& args) { return test::run("XDG_RUNTIME_DIR=" + runtime + " " + args); };
    {
        // Default sockets ($XDG_RUNTIME_DIR/holo/<name>.sock): pass the full path to LaunchProcess.
        test::LaunchProcess la(data("four_nodes.yaml"), a, {"--socket", runtime + "/holo/" + a + ".sock"});
        test::LaunchProcess lb(data("four_nodes.yaml"), b, {"--socket", runtime + "/holo/" + b + ".sock"});
        const std::string node = test::bin("holo") + " node";
        ASSERT_TRUE(la.wait_all("running", 4)) << la.log();
        ASSERT_TRUE(lb.wait_all("running", 4)) << lb.log();
        auto [rc, out] = run_in(node + " --launch " + a + " list");
        EXPECT_EQ(rc, 0) << out;
        EXPECT_NE(out.find("running"), std::string::npos) << out;
        std::tie(rc, out) = run_in(node + " list");
        EXPECT_EQ(rc, 1);
        EXPECT_NE(out.find("2 launches are running; pick one with --launch NAME or --socket PATH"), std::string::npos) << out;
        EXPECT_NE(out.find(a), std::string::npos) << out;
        EXPECT_NE(out.find(b), std::string::npos) << out;
        // Restarting a node of one launch leaves the other launch's node alone.
        const int b_relay = [&] {
            std::istringstream in(run_in(node + " --launch " + b + " list").second);
            std::string line;
            while (std::getline(in, line)) {
                std::istringstream w(line);
                std::string name, state;
                int pid = 0;
                if (w >> name >> state >> pid && name == "relay") return pid;
            }
            return 0;
        }();
        std::tie(rc, out) = run_in(node + " --launch " + a + " restart relay");
        EXPECT_EQ(rc, 0) << out;
        std::tie(rc, out) = run_in(node + " --launch " + b + " list");
        ASSERT_GT(b_relay, 0);
        const std::string pid_column = fmt::format(" {} ", b_relay);  // fmt: GCC 12 -Wrestrict false positive on " " + ...
        EXPECT_NE(out.find(pid_column), std::string::npos) << out;
        EXPECT_EQ(test::shm_entries(a).size(), 6u);
        EXPECT_EQ(test::shm_entries(b).size(), 6u);
    }
    EXPECT_TRUE(test::shm_entries(a).empty());
    EXPECT_TRUE(test::shm_entries(b).empty());
    unsetenv("XDG_RUNTIME_DIR");
    std::filesystem::remove_all(runtime);
}

}  // namespace
}  // namespace holo

namespace holo {
namespace {

// A restart keeps the params the node started with (the params file is snapshotted at launch) plus
// the overrides it is given; --reload-params takes the files as they are now.
TEST(LaunchRun, RestartOverridesAndReloadParams) {
    const std::string name = test::unique_name("reload");
    const std::filesystem::path dir = "/tmp/holo-test-" + name;
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "pub.yaml") << "frame_id: v1\npayload_bytes: 1KiB\n";
    std::ofstream(dir / "reload.yaml") << "launch:\n"
                                          "  - topic: {name: t/pattern, type: holo/Blob, slot_size: 16KiB}\n"
                                          "  - node:\n"
                                          "      name: publisher\n"
                                          "      executable: demo_publisher\n"
                                          "      params_file: pub.yaml\n"
                                          "      params: {rate_hz: 50}\n"
                                          "      remap: [\"out:=t/pattern\"]\n";
    LaunchProcess l((dir / "reload.yaml").string(), name);
    ASSERT_TRUE(l.wait_all("running", 1)) << l.log();
    const std::string echo = test::bin("holo-topic") + " --socket " + l.socket() + " echo t/pattern --count 3";
    auto last_frame_id = [&] {
        auto [rc, out] = test::run(echo);
        const size_t at = out.rfind("frame_id '");
        if (rc != 0 || at == std::string::npos) return "error: " + out;
        return out.substr(at + 10, out.find('\'', at + 10) - at - 10);
    };
    EXPECT_EQ(last_frame_id(), "v1");
    std::ofstream(dir / "pub.yaml") << "frame_id: v2\npayload_bytes: 1KiB\n";
    auto r = l.request("restart publisher");
    ASSERT_TRUE(r.ok) << r.text;
    EXPECT_EQ(last_frame_id(), "v1") << "the snapshot from launch time";
    r = l.request("restart publisher frame_id:=v3");
    ASSERT_TRUE(r.ok) << r.text;
    EXPECT_EQ(last_frame_id(), "v3");
    r = l.request("restart publisher");
    ASSERT_TRUE(r.ok) << r.text;
    EXPECT_EQ(last_frame_id(), "v3") << "overrides stay";
    r = l.request("restart publisher --reload-params");
    ASSERT_TRUE(r.ok) << r.text;
    EXPECT_EQ(last_frame_id(), "v2") << "current file, overrides dropped";
    r = l.request("restart publisher rate_hz:=0");
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.text.find("configuration error"), std::string::npos) << r.text;
    EXPECT_NE(l.log().find("command line: rate_hz: expected a value in [0.1, 10000], found '0'"), std::string::npos)
        << l.log();
    EXPECT_EQ(l.nodes()["publisher"].state, "failed");
    // The bad override is not kept: the next start runs with what the node last ran with.
    EXPECT_NE(l.log().find("publisher: the overrides of its last restart are dropped"), std::string::npos) << l.log();
    r = l.request("start publisher");
    ASSERT_TRUE(r.ok) << r.text << "\n" << l.log();
    EXPECT_EQ(last_frame_id(), "v2");
    r = l.request("restart publisher");
    ASSERT_TRUE(r.ok) << r.text;
    EXPECT_EQ(l.nodes()["publisher"].state, "running");
    l.terminate();
    EXPECT_EQ(l.wait_exit(20), 0) << "up again: no node failed at the end\n" << l.log();
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace holo

namespace holo {
namespace {

TEST(LaunchRun, OnExitShutdownEndsTheLaunch) {
    const std::string name = test::unique_name("onexit");
    LaunchProcess l(data("on_exit.yaml"), name, {"--duration", "30"});
    const int st = l.wait_exit(20);
    ASSERT_NE(st, -1) << "the launch should end long before --duration:\n" << l.log();
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 1) << st << "\n" << l.log();
    EXPECT_NE(l.log().find("stopping all nodes (crashy failed and has on_exit: shutdown)"), std::string::npos) << l.log();
    // On a loaded machine crashy may fail before the launcher got to start the listener; once
    // started, the listener stops cleanly, however early the stop comes (SIGTERM stays blocked
    // until the node runtime's handler is in place).
    if (l.log().find("started listener") != std::string::npos) {
        EXPECT_NE(l.log().find("listener stopped (exit code 0)"), std::string::npos) << l.log();
    }
    EXPECT_TRUE(test::shm_entries(name).empty());
}

}  // namespace
}  // namespace holo
