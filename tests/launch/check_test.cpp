// `holo launch --check` on bad launch files (each error with its message and file:line) and on
// every launch file shipped in launch/ (so the examples cannot rot).

#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "msgs/camera.hpp"
#include "shared/launch/model.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using test::data;

/// load + validate as --check does; the error text ("" when the file is fine).
std::string check(const std::string& file, std::vector<std::string> args = {}) {
    launch::LoadOptions o;
    o.bin_dir = std::string(HOLO_BINARY_DIR) + "/bin";
    o.arg_overrides = std::move(args);
    auto m = launch::load(file, o);
    if (!m) return m.error().message;
    if (auto r = launch::validate(*m); !r) return r.error().message;
    return "";
}

void expect_error(const std::string& file, const std::string& where, const std::string& what) {
    const std::string e = check(data(file));
    EXPECT_NE(e.find(file + ":" + where + ": " + what), std::string::npos) << "got:\n" << e;
}

TEST(LaunchCheck, GoodFileWithIncludeArgsParamsFile) {
    EXPECT_EQ(check(data("good_main.yaml")), "");
    launch::LoadOptions o;
    o.bin_dir = std::string(HOLO_BINARY_DIR) + "/bin";
    o.arg_overrides = {"rate:=75"};
    auto m = launch::load(data("good_main.yaml"), o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    ASSERT_EQ(m->nodes.size(), 2u);
    ASSERT_EQ(m->topics.size(), 1u);
    EXPECT_EQ(m->topics[0].name, "t/pattern");  // from the include's args
    EXPECT_EQ(m->topics[0].slot_size, 64u * 1024);
    EXPECT_EQ(m->topics[0].slots, 4u);
    const launch::NodeDecl& pub = m->nodes[1];
    EXPECT_EQ(pub.name, "publisher");
    EXPECT_TRUE(pub.respawn.enabled);
    EXPECT_EQ(pub.respawn.max_restarts, 3);
    EXPECT_DOUBLE_EQ(pub.respawn.delay_s, 0.2);
    EXPECT_EQ(launch::topic_of(pub, "out"), "t/pattern");
    // Inline params reach the node as --origin FILE:LINE --param key:=value, substituted.
    ASSERT_EQ(pub.param_args.size(), 4u);
    EXPECT_EQ(pub.param_args[1], data("good_main.yaml") + ":10");
    EXPECT_EQ(pub.param_args[3], "rate_hz:=\"75\"");
    EXPECT_EQ(pub.params_file, data("params/publisher.yaml"));
}

TEST(LaunchCheck, UnknownKey) { expect_error("bad_unknown_key.yaml", "7:7", "launch[1].node.respwan: unknown key"); }
TEST(LaunchCheck, UnknownEntry) { expect_error("bad_entry.yaml", "3:5", "launch[1].nodes: unknown entry"); }
TEST(LaunchCheck, TopicWithoutWriter) {
    expect_error("bad_no_writer.yaml", "2:5", "topic 't/pattern' has no writer (read by: subscriber.in)");
}
TEST(LaunchCheck, TopicWithTwoWriters) {
    expect_error("bad_two_writers.yaml", "2:5", "topic 't/pattern' has 2 writers: pub_a.out");
}
TEST(LaunchCheck, TypeMismatch) {
    expect_error("bad_type_mismatch.yaml", "3:57",
                 "type mismatch: node 'publisher' port 'out' writes holo/Blob, but topic 't/pattern'");
    EXPECT_NE(check(data("bad_type_mismatch.yaml")).find("carries holo/MaskFrame"), std::string::npos);
}
TEST(LaunchCheck, MissingExecutable) {
    expect_error("bad_missing_exe.yaml", "3:41", "node 'publisher': executable 'demo_publisherr' not found");
}
TEST(LaunchCheck, MissingParamsFile) {
    expect_error("bad_missing_params.yaml", "6:20", "node 'publisher': params_file 'params/no_such_file.yaml' not found");
}
TEST(LaunchCheck, UndefinedArgument) {
    expect_error("bad_undefined_arg.yaml", "7:25", "$(var rat): no argument 'rat' declared before this line (declared: rate)");
}
TEST(LaunchCheck, RequiredArgument) {
    const std::string e = check(data("bad_required_arg.yaml"));
    EXPECT_NE(e.find("bad_required_arg.yaml:2:5: argument 'topic' has no default and was not given"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one error, no follow-on errors:\n" << e;
    EXPECT_EQ(check(data("bad_required_arg.yaml"), {"topic:=t/x"}), "");
    EXPECT_NE(check(data("bad_required_arg.yaml"), {"topic:=t/x", "topik:=1"}).find("argument 'topik' is not declared"),
              std::string::npos);
}
TEST(LaunchCheck, RemapOfUnknownPort) {
    expect_error("bad_remap_port.yaml", "3:57", "node 'publisher' (demo_publisher) has no port 'output' to remap (ports: out)");
}
TEST(LaunchCheck, PortOnUndeclaredTopic) {
    expect_error("bad_undeclared_topic.yaml", "4:59",
                 "node 'subscriber' port 'in' (input holo/Blob) is bound to topic 't/patern', which no `topic:` entry declares");
}
TEST(LaunchCheck, BadSlotSize) {
    expect_error("bad_slot_size.yaml", "2:58", "launch[0].topic.slot_size: expected a byte count");
}
TEST(LaunchCheck, MissingInclude) {
    expect_error("bad_missing_include.yaml", "2:21", "include: no such launch file 'no_such_launch.yaml'");
}

// bag_player declares no ports (its topics come from the bag): `writes:` says what it writes.
TEST(LaunchCheck, BagPlayerStandsInForACameraDriver) {
    EXPECT_EQ(check(data("good_bag_player.yaml")), "");
    launch::LoadOptions o;
    o.bin_dir = std::string(HOLO_BINARY_DIR) + "/bin";
    auto m = launch::load(data("good_bag_player.yaml"), o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    const launch::NodeDecl& player = m->nodes[1];
    ASSERT_EQ(player.declared.size(), 1u);
    EXPECT_EQ(player.declared[0].topic, "cam0/rgbd");
    EXPECT_EQ(player.declared[0].type, "holo/RgbdFrame");
    EXPECT_EQ(player.declared[0].direction, PortDirection::kOut);
    // The declared end is a binding with the message's real type id (the launcher creates the
    // ring with it when no typed port touches the topic).
    auto b = launch::bindings(player);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].port.type_hash, msgs::type_hash<msgs::RgbdFrame>());
    EXPECT_EQ(b[0].port.fixed_size, sizeof(msgs::RgbdFrame));
    EXPECT_EQ(b[0].who, "player.writes[cam0/rgbd]");
}
TEST(LaunchCheck, BagPlayerWithTheWrongType) {
    expect_error("bad_bag_player_type.yaml", "7:27",
                 "type mismatch: node 'player' writes cam0/rgbd as holo/MaskFrame, but topic 'cam0/rgbd' (declared at");
    EXPECT_NE(check(data("bad_bag_player_type.yaml")).find("carries holo/RgbdFrame"), std::string::npos);
}
TEST(LaunchCheck, BagPlayerWithoutWritesAndAnUnknownType) {
    const std::string e = check(data("bad_bag_player_undeclared.yaml"));
    EXPECT_NE(e.find("bad_bag_player_undeclared.yaml:2:5: topic 'cam0/rgbd' has no writer (read by: sink.rgbd); a node "
                     "that opens its rings itself (e.g. bag_player) declares them with `writes:`"),
              std::string::npos) << e;
    EXPECT_NE(e.find("node 'recorder' reads topic 'cam1/rgbd' as 'holo/RgbFrame', which is no message type (known: "
                     "holo/Blob, holo/RgbdFrame"),
              std::string::npos) << e;
}

TEST(LaunchCheck, BinaryExitCodes) {
    auto [bad, out] = test::run(test::bin("holo-launch") + " --check " + data("bad_no_writer.yaml"));
    EXPECT_EQ(bad, 1);
    EXPECT_NE(out.find("has no writer"), std::string::npos) << out;
    auto [good, out2] = test::run(test::bin("holo-launch") + " --check " + data("good_main.yaml"));
    EXPECT_EQ(good, 0) << out2;
}

// Every launch file in launch/ must pass --check (files only meant to be included live in
// launch/include/ and are checked through the files that include them).
TEST(LaunchCheck, EveryShippedLaunchFile) {
    const std::filesystem::path dir = std::filesystem::path(HOLO_SOURCE_DIR) / "launch";
    int checked = 0;
    std::vector<std::string> skipped;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".yaml") continue;
        auto [rc, out] = test::run(test::bin("holo-launch") + " --check " + e.path().string());
        ++checked;
#ifdef HOLO_UNITS_SUBSET
        // A build of some units only (HOLO_UNITS) lacks other areas' nodes: a file whose only
        // errors are executables that were not built is skipped, any other error still fails.
        if (rc != 0) {
            bool only_missing = true;
            std::istringstream lines(out);
            for (std::string l; std::getline(lines, l);)
                only_missing = only_missing && !l.empty() && l.find("executable '") != std::string::npos &&
                               l.find("' not found: no ") != std::string::npos;
            if (only_missing) {
                skipped.push_back(e.path().filename().string());
                continue;
            }
        }
#endif
        EXPECT_EQ(rc, 0) << e.path() << ":\n" << out;
    }
    EXPECT_GE(checked, 1) << "launch/demo.yaml at least";
    if (!skipped.empty()) {
        std::string names;
        for (const auto& n : skipped) names += " " + n;
        GTEST_SKIP() << "partial build (HOLO_UNITS): nodes not built for" << names;
    }
}

}  // namespace
}  // namespace holo

#include <sys/stat.h>
#include <unistd.h>

#include "shared/launch/control.hpp"

namespace holo {
namespace {

TEST(ControlSocket, PrivateDirectoryAndSocket) {
    const std::string runtime = "/tmp/holo-test-ctl-" + test::unique_name("ctl");
    std::filesystem::create_directories(runtime);
    setenv("XDG_RUNTIME_DIR", runtime.c_str(), 1);
    auto dir = launch::control_dir();
    ASSERT_TRUE(dir.ok()) << dir.error().message;
    EXPECT_EQ(*dir, runtime + "/holo");
    struct stat st {};
    ASSERT_EQ(stat(dir->c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0700u);

    auto path = launch::socket_path_for("demo");
    ASSERT_TRUE(path.ok());
    auto fd = launch::listen_control(*path);
    ASSERT_TRUE(fd.ok()) << fd.error().message;
    ASSERT_EQ(stat(path->c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    auto again = launch::listen_control(*path);
    ASSERT_FALSE(again.ok()) << "a live socket is not replaced";
    EXPECT_NE(again.error().message.find("already running"), std::string::npos) << again.error().message;
    close(*fd);  // now stale: the next listen replaces it
    auto replaced = launch::listen_control(*path);
    EXPECT_TRUE(replaced.ok()) << replaced.error().message;
    if (replaced) close(*replaced);

    chmod(dir->c_str(), 0755);
    auto open_dir = launch::control_dir();
    ASSERT_FALSE(open_dir.ok());
    EXPECT_NE(open_dir.error().message.find("must be 0700"), std::string::npos) << open_dir.error().message;
    unsetenv("XDG_RUNTIME_DIR");
    std::filesystem::remove_all(runtime);
}

}  // namespace
}  // namespace holo
