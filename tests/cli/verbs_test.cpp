// The holo verbs of a running launch, through the real binaries against launch/demo.yaml
// (publisher -> relay -> subscriber, 256 KiB at 30 Hz): node info, topic info, hz --each, bw and
// echo, param get and set (a hot restart with the override; a refused value leaves the node as it
// was), and usage errors that exit 2 naming the option, what it takes and what was found, bag
// record -a --duration, and bash completion of topic and node names from the running launch.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "shared/testing/temp_dir.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using test::LaunchProcess;

std::string demo() { return holo::testing::source("launch/demo.yaml"); }

/// The first number after `key` in `text` (NaN when absent).
double number_after(const std::string& text, const std::string& key) {
    const size_t at = text.find(key);
    if (at == std::string::npos) return std::nan("");
    return std::strtod(text.c_str() + at + key.size(), nullptr);
}

class CliVerbs : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        launch_ = new LaunchProcess(demo(), test::unique_name("cli"));
        ASSERT_TRUE(launch_->wait_all("running", 3)) << launch_->log();
    }
    static void TearDownTestSuite() {
        delete launch_;
        launch_ = nullptr;
    }
    static std::pair<int, std::string> holo(const std::string& verb, const std::string& args) {
        return test::run(test::bin("holo") + " " + verb + " --socket " + launch_->socket() + " " +
                         args);
    }
    static LaunchProcess* launch_;
};
LaunchProcess* CliVerbs::launch_ = nullptr;

TEST_F(CliVerbs, NodeInfoNamesExecutableTopicsAndParameters) {
    auto [rc, out] = holo("node", "info publisher");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("name: publisher\n"), std::string::npos) << out;
    EXPECT_NE(out.find("executable: demo_publisher ("), std::string::npos) << out;
    EXPECT_NE(out.find("state: running\n"), std::string::npos) << out;
    EXPECT_NE(out.find("publishers:\n  demo/pattern: holo/Blob (publisher.out)\n"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("  rate_hz: 30  # "), std::string::npos) << out;
    EXPECT_NE(out.find("  frame_id: pattern  # "), std::string::npos) << out;
    std::tie(rc, out) = holo("node", "info relay");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("subscribers:\n  demo/pattern: holo/Blob (relay.in)\n"), std::string::npos)
        << out;
    std::tie(rc, out) = holo("node", "info nosuch");
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("no node 'nosuch'"), std::string::npos) << out;
}

TEST_F(CliVerbs, TopicInfoNamesWritersAndReaders) {
    auto [rc, out] = holo("topic", "info demo/pattern");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("type: holo/Blob"), std::string::npos) << out;
    EXPECT_NE(out.find("publisher_count: 1\n  publisher (publisher.out)\n"), std::string::npos)
        << out;
    EXPECT_NE(out.find("subscription_count: 1\n  relay (relay.in)\n"), std::string::npos) << out;
    EXPECT_GT(number_after(out, "published: "), 0) << out;
    std::tie(rc, out) = holo("topic", "info no/such");
    EXPECT_EQ(rc, 1) << out;
}

TEST_F(CliVerbs, TopicBwMeasuresThePayload) {
    auto [rc, out] = holo("topic", "bw demo/relayed --duration 2.5");
    ASSERT_EQ(rc, 0) << out;
    // 256 KiB of payload after the 72-byte Blob, 64-byte aligned (offset 128), at up to 30 Hz.
    const std::regex line(
        R"(demo/relayed: ([0-9.]+) (KiB|MiB)/s \(([0-9]+) messages in [0-9.]+ s; size mean 256\.12 KiB)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(out, m, line)) << out;
    const double rate = std::stod(m[1]) * (m[2] == "MiB" ? 1024 : 1);
    EXPECT_GT(rate, 256.0 * 3) << out;   // at least 3 messages a second
    EXPECT_LT(rate, 256.0 * 40) << out;  // at most the 30 Hz it publishes, with a margin
}

TEST_F(CliVerbs, TopicHzEachPrintsEveryMessagesPublishTime) {
    const auto before = std::chrono::system_clock::now();
    auto [rc, out] = holo("topic", "hz demo/relayed --each --duration 1.5");
    const auto after = std::chrono::system_clock::now();
    ASSERT_EQ(rc, 0) << out;
    const auto unix_s = [](auto t) {
        return std::chrono::duration<double>(t.time_since_epoch()).count();
    };
    std::istringstream in(out);
    double t = 0, last_t = 0;
    unsigned long long seq = 0, last_seq = 0;
    int lines = 0;
    for (std::string line; std::getline(in, line); ++lines) {
        std::istringstream fields(line);
        ASSERT_TRUE(fields >> t >> seq) << "not 'time seq': " << line;
        // The first message may be the latest from before it attached (up to 1/30 s earlier).
        EXPECT_GT(t, unix_s(before) - 1.0) << line;
        EXPECT_LT(t, unix_s(after)) << line;
        if (lines) {
            EXPECT_GT(seq, last_seq) << line;
            EXPECT_GE(t, last_t) << line;
        }
        last_t = t;
        last_seq = seq;
    }
    EXPECT_GE(lines, 5) << out;  // 30 Hz for 1.5 s, with room for a slow machine
    EXPECT_LE(lines, 50) << out;
}

TEST_F(CliVerbs, TopicEchoPrintsTheFields) {
    auto [rc, out] = holo("topic", "echo demo/pattern --count 2");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("header:\n  seq: "), std::string::npos) << out;
    EXPECT_NE(out.find("  frame_id: 'pattern'\n"), std::string::npos) << out;
    EXPECT_NE(out.find("size: 262144\n"), std::string::npos) << out;
    EXPECT_NE(out.find("payload_offset: 128\n"), std::string::npos) << out;
    EXPECT_NE(out.find("payload: <262144 bytes, checksum ok>\n---\n"), std::string::npos) << out;
    size_t messages = 0;
    for (size_t at = out.find("\n---\n"); at != std::string::npos; at = out.find("\n---\n", at + 1))
        ++messages;
    EXPECT_EQ(messages, 2u) << out;
}

TEST_F(CliVerbs, ParamGetSetRestartsWithTheOverride) {
    auto [rc, out] = holo("param", "get publisher rate_hz");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_TRUE(out.starts_with("rate_hz: 30  # ")) << out;
    EXPECT_NE(out.find("demo.yaml:"), std::string::npos) << out;
    std::tie(rc, out) = holo("param", "get publisher no_such_key");
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("parameter 'no_such_key' is not set"), std::string::npos) << out;

    const int relay_pid = launch_->nodes()["relay"].pid;
    const int pub_pid = launch_->nodes()["publisher"].pid;
    std::tie(rc, out) = holo("param", "set publisher rate_hz 10");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("publisher: set 1 parameter(s) and restarted"), std::string::npos) << out;
    std::tie(rc, out) = holo("param", "get publisher rate_hz");
    EXPECT_EQ(out, "rate_hz: 10  # command line\n");
    auto nodes = launch_->nodes();
    EXPECT_NE(nodes["publisher"].pid, pub_pid);
    EXPECT_EQ(nodes["relay"].pid, relay_pid) << "the other nodes keep running";
    std::tie(rc, out) = holo("topic", "hz demo/pattern --duration 3.5");
    ASSERT_EQ(rc, 0) << out;
    const double hz = number_after(out.substr(out.rfind("demo/pattern: ")), "demo/pattern: ");
    EXPECT_GT(hz, 7.0) << out;
    EXPECT_LT(hz, 12.0) << out;

    // A value the node refuses: the node runs again with what it had.
    std::tie(rc, out) = holo("param", "set publisher rate_hz:=0");
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("refused the new value"), std::string::npos) << out;
    EXPECT_NE(out.find("runs again with its previous parameters"), std::string::npos) << out;
    EXPECT_EQ(launch_->nodes()["publisher"].state, "running");
    std::tie(rc, out) = holo("param", "get publisher rate_hz");
    EXPECT_EQ(out, "rate_hz: 10  # command line\n");
    // Back to the launch file's value, for the other tests.
    std::tie(rc, out) = holo("param", "set publisher rate_hz:=30");
    EXPECT_EQ(rc, 0) << out;
}

TEST_F(CliVerbs, BagRecordAllForADuration) {
    holo::testing::TempDir dir("cli_bag");
    const std::string bag = dir.file("all.mcap");
    const auto t0 = std::chrono::steady_clock::now();
    auto [rc, out] = test::run(test::bin("holo") + " bag record -a --duration 2 --no-ros -o " +
                               bag + " --prefix " + launch_->name());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("-a: 2 topics of prefix '" + launch_->name() + "'"), std::string::npos)
        << out;
    EXPECT_GE(s, 2.0) << out;
    EXPECT_LT(s, 15.0) << out;
    std::tie(rc, out) = test::run(test::bin("holo") + " bag info --verify " + bag);
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("verify:      ok"), std::string::npos) << out;
    // Both topics of the demo, each with frames from the 2 s (30 Hz; a loaded machine gives fewer).
    for (const char* topic : {"demo/pattern ", "demo/relayed "}) {
        const size_t at = out.find(topic);
        ASSERT_NE(at, std::string::npos) << topic << "\n" << out;
        const double n = std::strtod(out.c_str() + at + std::strlen(topic), nullptr);
        EXPECT_GE(n, 10) << topic << "\n" << out;
        EXPECT_LE(n, 90) << topic << "\n" << out;
    }
    // -a and named topics together is a usage error.
    std::tie(rc, out) = test::run(test::bin("holo") + " bag record -a -o " + bag + " demo/pattern");
    EXPECT_EQ(rc, 2) << out;
    EXPECT_NE(out.find("name topics or pass -a, not both"), std::string::npos) << out;
}

// Bash completion of names from the running launch: the only launch in a private control
// directory ($XDG_RUNTIME_DIR/holo), as a user's shell finds it.
TEST(CliCompletion, TopicAndNodeNamesComeFromTheRunningLaunch) {
    holo::testing::TempDir runtime("cli_xdg");
    std::filesystem::create_directories(runtime.path() / "holo");
    std::filesystem::permissions(runtime.path(), std::filesystem::perms::owner_all);
    std::filesystem::permissions(runtime.path() / "holo", std::filesystem::perms::owner_all);
    const std::string name = test::unique_name("cli_complete");
    LaunchProcess l(demo(), name,
                    {"--socket", (runtime.path() / "holo" / (name + ".sock")).string()});
    ASSERT_TRUE(l.wait_all("running", 3)) << l.log();
    auto complete = [&](const std::string& words) {
        const std::string script =
            std::string(HOLO_BINARY_DIR) + "/share/bash-completion/completions/holo";
        return test::run("XDG_RUNTIME_DIR=" + runtime.path().string() + " bash -c 'source " +
                         script + " && COMP_WORDS=(" + test::bin("holo") + " " + words +
                         ") && COMP_CWORD=$((${#COMP_WORDS[@]} - 1))"
                         " && _holo && echo \"${COMPREPLY[*]}\"'");
    };
    auto [rc, out] = complete("topic echo \"\"");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_EQ(out, "demo/pattern demo/relayed\n");
    std::tie(rc, out) = complete("topic hz demo/r");
    EXPECT_EQ(out, "demo/relayed\n");
    std::tie(rc, out) = complete("param set \"\"");
    EXPECT_EQ(out, "publisher relay subscriber\n");
    std::tie(rc, out) = complete("node info s");
    EXPECT_EQ(out, "subscriber\n");
}

TEST(CliUsage, BadValuesExit2NamingOptionAndText) {
    const std::string holo = test::bin("holo");
    struct Case {
        std::string args, message;
    };
    const Case cases[] = {
        {"topic hz X --duration abc",
         "--duration: expected a number of seconds above 0, found 'abc'"},
        {"topic echo X --count 1.5", "--count: expected a whole number above 0, found '1.5'"},
        {"topic echo X --timeout -1",
         "--timeout: expected a number of seconds above 0, found '-1'"},
        {"topic hz", "NAME is required"},
        {"topic frobnicate", "unknown verb 'frobnicate'; verbs: list, info, hz, bw, echo"},
        {"node restart relay rate", "expected key:=value, found 'rate'"},
        {"node --timeout 0 list", "--timeout: expected a number of seconds above 0, found '0'"},
        {"param set publisher", "ASSIGNMENTS is required"},
        {"param set publisher frame_id 'my cam'",
         "a parameter value cannot contain white space, found 'my cam'"},
        {"topic hz X --duration 1e300",
         "--duration: expected a number of seconds up to 10000000, found '1e300'"},
        {"launch --duration soon launch/demo.yaml",
         "--duration: expected a non-negative number of seconds, found 'soon'"},
        {"launch", "FILE"},
        {"bag record -o x.mcap --duration 0 t",
         "--duration: expected a number of seconds above 0, found '0'"},
        {"bag record -o x.mcap", "at least one topic (or -a)"},
        {"bag play x.mcap --rate fast", "--rate: expected a number above 0, found 'fast'"},
    };
    for (const auto& c : cases) {
        auto [rc, out] = test::run(holo + " " + c.args);
        EXPECT_EQ(rc, 2) << c.args << ": " << out;
        EXPECT_NE(out.find(c.message), std::string::npos) << c.args << ": " << out;
    }
}

}  // namespace
}  // namespace holo
