// `holo launch --check` on bad launch files (each error with its message and file:line) and on
// every launch file shipped in launch/ (so the examples cannot rot).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "msgs/camera.hpp"
#include "shared/launch/model.hpp"
#include "shared/testing/expect_has.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using holo::testing::expect_has;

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

// `if:` / `unless:` (docs/launch_format.md#conditions): a disabled entry's keys are checked, it
// joins nothing, twins may share a name, a disabled include is not read.
std::vector<std::string> node_names(const launch::LaunchModel& m) {
    std::vector<std::string> out;
    for (const auto& n : m.nodes) out.push_back(n.name);
    return out;
}
Result<launch::LaunchModel> load_with(const std::string& file, std::vector<std::string> args) {
    launch::LoadOptions o;
    o.bin_dir = std::string(HOLO_BINARY_DIR) + "/bin";
    o.arg_overrides = std::move(args);
    return launch::load(file, o);
}

TEST(LaunchCheck, ConditionsSelectEntries) {
    using V = std::vector<std::string>;
    auto off = load_with(data("good_conditions.yaml"), {});
    ASSERT_TRUE(off.ok()) << off.error().message;
    EXPECT_EQ(node_names(*off), (V{"publisher", "subscriber", "tracker", "eye_reader"}));
    ASSERT_EQ(off->topics.size(), 2u);
    EXPECT_EQ(off->topics[0].name, "t/pattern");
    EXPECT_EQ(off->topics[1].name, "t/eye");
    EXPECT_EQ(launch::topic_of(off->nodes[1], "in"), "t/pattern");  // the `unless:` twin
    ASSERT_EQ(off->skipped.size(), 5u);
    EXPECT_EQ(off->skipped[0].rfind("topic t/relayed (" + data("good_conditions.yaml") + ":9:5)", 0), 0u)
        << off->skipped[0];
    EXPECT_EQ(off->skipped[1].rfind("node relay (", 0), 0u) << off->skipped[1];
    EXPECT_EQ(off->skipped[2].rfind("node subscriber (", 0), 0u) << off->skipped[2];
    EXPECT_EQ(off->skipped[3].rfind("include no_such_file.yaml (", 0), 0u) << off->skipped[3];
    EXPECT_EQ(off->skipped[4].rfind("include good_included.yaml (", 0), 0u) << off->skipped[4];

    auto on = load_with(data("good_conditions.yaml"), {"relay:=true", "extra:=1", "tracker:=0"});
    ASSERT_FALSE(on.ok()) << "extra:=1 reads no_such_file.yaml";
    EXPECT_NE(on.error().message.find("include: no such launch file 'no_such_file.yaml'"), std::string::npos)
        << on.error().message;
    on = load_with(data("good_conditions.yaml"), {"relay:=1", "tracker:=false"});
    ASSERT_TRUE(on.ok()) << on.error().message;
    EXPECT_EQ(node_names(*on), (V{"publisher", "relay", "subscriber", "eye_reader"}));
    EXPECT_EQ(launch::topic_of(on->nodes[2], "in"), "t/relayed");
    EXPECT_FALSE(on->topics.back().expect_writer);

    // Every combination passes the graph checks: t/eye without its tracker is no error because
    // expect_writer follows the same argument.
    EXPECT_EQ(check(data("good_conditions.yaml")), "");
    EXPECT_EQ(check(data("good_conditions.yaml"), {"relay:=true", "tracker:=false"}), "");
    EXPECT_EQ(check(data("good_conditions.yaml"), {"relay:=0", "tracker:=1"}), "");
}

TEST(LaunchCheck, ConditionsWithoutExpectWriterStillNeedAWriter) {
    // The same graph without expect_writer: a reader whose writer was left out is an error.
    const std::string dir = ::testing::TempDir() + "/holo_launch_cond";
    std::filesystem::create_directories(dir);
    const std::string f = dir + "/no_expect.yaml";
    {
        std::ofstream out(f);
        out << "launch:\n"
               "  - arg: {name: tracker, default: \"false\"}\n"
               "  - topic: {name: t/eye, type: holo/Blob, slot_size: 64KiB}\n"
               "  - node: {name: tracker, executable: demo_publisher, remap: [\"out:=t/eye\"], if: $(var tracker)}\n"
               "  - node: {name: eye_reader, executable: demo_subscriber, remap: [\"in:=t/eye\"]}\n";
    }
    EXPECT_NE(check(f).find(f + ":3:5: topic 't/eye' has no writer (read by: eye_reader.in)"), std::string::npos)
        << check(f);
    EXPECT_EQ(check(f, {"tracker:=true"}), "");
}

TEST(LaunchCheck, BadConditionValues) {
    const std::string e = check(data("bad_condition.yaml"));
    const std::string f = data("bad_condition.yaml");
    // The value after substitution, the allowed ones, and where.
    EXPECT_NE(e.find(f + ":4:88: launch[2].node.if: expected one of {true, false, 1, 0}, found 'yes'"),
              std::string::npos) << e;
    EXPECT_NE(e.find(f + ":5:101: launch[3].node.unless: an entry takes `if:` or `unless:`, not both"),
              std::string::npos) << e;
    EXPECT_NE(e.find(f + ":6:63: launch[4].topic.unless: expected one of {true, false, 1, 0} (e.g. \"$(var x)\"), "
                         "found a list or map"),
              std::string::npos) << e;
    EXPECT_NE(e.find(f + ":7:65: launch[5].include.if: expected one of {true, false, 1, 0}, found 'True'"),
              std::string::npos) << e;
    EXPECT_NE(e.find(f + ":8:76: launch[6].topic.expect_writer: expected one of {true, false, 1, 0}, found 'maybe'"),
              std::string::npos) << e;
    // The value comes from the argument: a good one clears that error and only that one.
    const std::string e1 = check(data("bad_condition.yaml"), {"on:=1"});
    EXPECT_EQ(e1.find("found 'yes'"), std::string::npos) << e1;
    EXPECT_NE(e1.find("not both"), std::string::npos) << e1;
}

TEST(LaunchCheck, NodeFlagsTakeOnlyTrueFalseOneZero) {
    const std::string f = data("bad_respawn_yes.yaml");
    const std::string e = check(f);
    expect_has(e, {f + ":4:", "launch[1].node.respawn: expected one of {true, false, 1, 0}, found 'yes'", f + ":5:"});
    EXPECT_NE(e.find("launch[2].node.wait_ready: expected one of {true, false, 1, 0}, found 'on'"), std::string::npos)
        << e;
    EXPECT_EQ(e.find("lockstep"), std::string::npos) << "1 is a boolean here\n" << e;
}

TEST(LaunchCheck, LaunchWithNothingIsAnError) {
    const std::string f = data("bad_launch_null.yaml");
    const std::string e = check(f);
    EXPECT_NE(e.find(f + ":2:"), std::string::npos) << e;
    EXPECT_NE(e.find("launch: expected a list of entries (arg, include, topic, node), found nothing"), std::string::npos)
        << e;
}

TEST(LaunchCheck, NulByteInArgsIsAnError) {
    const std::string f = data("bad_nul_arg.yaml");
    const std::string e = check(f);
    expect_has(e, {f + ":4:", "launch[1].node.args: argument 1 contains a NUL byte", "found 'rate_hz:=5'"});
}

TEST(LaunchCheck, NulByteInAParameterIsAnError) {
    const std::string f = data("bad_nul_param.yaml");
    const std::string e = check(f);
    expect_has(e, {f + ":4:", "a parameter contains a NUL byte", "found 'ab'"});
}

TEST(LaunchCheck, RingsLargerThanSharedMemoryAreAnError) {
    const std::string f = data("too_big.yaml");
    const std::string e = check(f);
    expect_has(e, {f + ":4:5: topic 't/huge': the launch's rings need",
                     "1024 slots of 1073741824 bytes",
                     "MiB /dev/shm holds; lower slot_size or slots"});
    auto [rc, out] = test::run(test::bin("holo-launch") + " --check " + f);
    EXPECT_EQ(rc, 1) << out;
}

TEST(LaunchCheck, ShmGroupMustBeAGroupOfTheUser) {
    const std::string f = data("bad_shm_group.yaml");
    const std::string e = check(f);
    expect_has(e, {f + ":2:",
                     "shm_group: expected a group this user belongs to (a name or a gid)",
                     "holo-no-such-group-xyz"});
}

// The default exhibit starts an eye tracker per camera only when the views follow the eyes
// (eye_tracking:=true); eye/<k> stays declared for the tracer's eye ports either way.
TEST(LaunchCheck, SyntheticExhibitRunsEyeTrackersOnlyWhenTracking) {
    const std::string file = (std::filesystem::path(HOLO_SOURCE_DIR) / "launch/synthetic.yaml").string();
    auto count = [](const launch::LaunchModel& m, const std::string& prefix) {
        int n = 0;
        for (const auto& x : m.nodes) n += x.name.rfind(prefix, 0) == 0;
        return n;
    };
    auto eyes = [](const launch::LaunchModel& m) {
        int n = 0;
        for (const auto& t : m.topics) n += t.name.rfind("eye/", 0) == 0;
        return n;
    };
    auto off = load_with(file, {});
    ASSERT_TRUE(off.ok()) << off.error().message;
    EXPECT_EQ(count(*off, "eye_tracker"), 0);
    EXPECT_EQ(count(*off, "background_subtractor"), 4);
    EXPECT_EQ(eyes(*off), 4);
    EXPECT_EQ(off->args.at("eye_tracking"), "false");
    auto on = load_with(file, {"eye_tracking:=true"});
    ASSERT_TRUE(on.ok()) << on.error().message;
    EXPECT_EQ(count(*on, "eye_tracker"), 4);
    EXPECT_EQ(eyes(*on), 4);
    auto living = load_with((std::filesystem::path(HOLO_SOURCE_DIR) / "launch/living_room.yaml").string(), {});
    ASSERT_TRUE(living.ok()) << living.error().message;
    EXPECT_EQ(count(*living, "eye_tracker"), 4) << "living_room.yaml follows the eyes by default";
    auto bad = load_with(file, {"eye_tracking:=yes"});
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("synthetic_camera.yaml:"), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("expected one of {true, false, 1, 0}, found 'yes'"), std::string::npos)
        << bad.error().message;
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
