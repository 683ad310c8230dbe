// Replays the launch fuzz seed corpus (shared/launch/fuzz/corpus, launch/, tests/launch/data)
// through fuzz_one, plus deterministic mutations of every seed (truncation at many lengths, byte
// flips, inserted YAML punctuation), with any compiler: the part of fuzzing that runs on every
// build. Also pins down the inputs the libFuzzer target found or that the limits exist for.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "shared/launch/fuzz/fuzz_one.hpp"

namespace holo::launch {
namespace {

std::vector<std::string> seeds() {
    std::vector<std::string> out;
    for (const char* dir : {"/shared/launch/fuzz/corpus", "/launch", "/tests/launch/data"})
        for (const auto& e : std::filesystem::recursive_directory_iterator(std::string(HOLO_SOURCE_DIR) + dir)) {
            if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
            std::ifstream in(e.path(), std::ios::binary);
            std::stringstream ss;
            ss << in.rdbuf();
            out.push_back(ss.str());
        }
    return out;
}

void run(const std::string& s) { fuzz::fuzz_one(reinterpret_cast<const uint8_t*>(s.data()), s.size()); }

/// load() through the fuzz target's in-memory files; the error text ("" when it loaded).
std::string load_error(const std::string& input) {
    const auto files = fuzz::split_files(input);
    LoadOptions o;
    o.read_file = [&](const std::string& path) -> Result<std::string> {
        auto it = files.find(std::filesystem::path(path).lexically_normal().string());
        if (it == files.end()) return make_error("{}: no such file", path);
        return it->second;
    };
    auto m = load(std::string(fuzz::kDir) + "/main.yaml", o);
    return m ? "" : m.error().message;
}

TEST(LaunchFuzzCorpus, SeedsLoad) {
    auto s = seeds();
    ASSERT_GE(s.size(), 20u);
    for (const auto& seed : s) run(seed);
    // The multi-file seed loads whole: its include is served from memory.
    std::ifstream in(std::string(HOLO_SOURCE_DIR) + "/shared/launch/fuzz/corpus/include_args.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(load_error(ss.str()), "");
}

TEST(LaunchFuzzCorpus, ConditionsSeedLoads) {
    // if:/unless: on includes, topics and nodes, twins sharing a name, a disabled include of a
    // file that does not exist, expect_writer: the seed loads whole, and so with the other value.
    std::ifstream in(std::string(HOLO_SOURCE_DIR) + "/shared/launch/fuzz/corpus/conditions.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(load_error(ss.str()), "");
    std::string flipped = ss.str();
    const size_t at = flipped.find("default: \"false\"");
    ASSERT_NE(at, std::string::npos);
    flipped.replace(at, 16, "default: \"true\"");
    EXPECT_EQ(load_error(flipped), "");
    std::string bad = ss.str();
    bad.replace(bad.find("default: \"1\""), 12, "default: \"on\"");
    EXPECT_NE(load_error(bad).find("expected one of {true, false, 1, 0}, found 'on'"), std::string::npos)
        << load_error(bad);
}

TEST(LaunchFuzzCorpus, MutatedSeedsNeverCrash) {
    uint64_t runs = 0;
    const char kPunct[] = ":-[]{}&*!|>'\"%@`#,?$()\n ";
    for (const auto& seed : seeds()) {
        if (seed.empty()) continue;
        const size_t step = std::max<size_t>(1, seed.size() / 61);
        for (size_t n = 0; n < seed.size(); n += step, ++runs) run(seed.substr(0, n));
        uint64_t x = 0x9E3779B97F4A7C15ull ^ seed.size();
        for (int k = 0; k < 60; ++k, runs += 2) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            std::string m = seed;
            m[x % m.size()] ^= static_cast<char>(1u << ((x >> 40) % 8));
            run(m);
            std::string p = seed;
            p.insert(p.begin() + static_cast<long>((x >> 20) % p.size()), kPunct[(x >> 50) % (sizeof(kPunct) - 1)]);
            run(p);
        }
    }
    EXPECT_GT(runs, 3000u);
}

TEST(LaunchFuzzCorpus, IncludesStayInMemory) {
    // Paths out of the fuzz directory are "no such file", never read from disk.
    const std::string e = load_error("launch:\n  - include: {file: ../../../../etc/hostname}\n");
    EXPECT_NE(e.find("include: no such launch file '../../../../etc/hostname'"), std::string::npos) << e;
}

TEST(LaunchFuzzCorpus, AliasExpansionIsBounded) {
    // "Billion laughs": 9 levels of 10 aliases each would be 10^9 values once expanded.
    std::string y = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
    for (int i = 1; i < 9; ++i) {
        y += fmt::format("a{}: &a{} [", i, i);
        for (int k = 0; k < 10; ++k) y += fmt::format("{}*a{}", k ? ", " : "", i - 1);
        y += "]\n";
    }
    auto p = Params::from_string(y, "laughs.yaml");
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.error().message.find("laughs.yaml: more than 250000 values (aliases expanding?)"), std::string::npos)
        << p.error().message;
    run("launch:\n  - node: {name: n, executable: demo_publisher, params: {" + y.substr(0, 0) + "}}\n" + y);
}

// Found by the libFuzzer target: an alias inside its own anchor (`&n {q: [*n]}`) is a cycle; the
// tree conversion recursed until the stack overflowed (in holo launch and in any node whose
// params file had one).
TEST(LaunchFuzzCorpus, RecursiveAliasIsAnErrorNotAStackOverflow) {
    auto p = Params::from_string("node: &n {name: x, q: [1, *n]}\n", "cycle.yaml");
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.error().message.find("cycle.yaml: values nested more than 200 deep (an alias inside its own anchor?)"),
              std::string::npos)
        << p.error().message;
    std::ifstream in(std::string(HOLO_SOURCE_DIR) + "/shared/launch/fuzz/corpus/regress_recursive_alias.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string e = load_error(ss.str());
    EXPECT_NE(e.find("nested more than 200 deep"), std::string::npos) << e;
    Params q;
    EXPECT_FALSE(q.set("k:=&a [*a]", Location{"command line"}).ok());
}

// Found with the fuzz target's check that parses each --param back as the node does (on
// hand-written inputs; 27k libFuzzer runs had not reached them): an empty parameter name made the
// node refuse it, a name with ':=' changed meaning, a NUL or other control character in a value
// did not survive the command line.
TEST(LaunchFuzzCorpus, InlineParamsReachTheNodeUnchanged) {
    for (const char* key : {"\"\"", "\"a:=b\"", "a.b"}) {
        const std::string e =
            load_error(fmt::format("launch:\n  - node: {{name: n, executable: x, params: {{{}: 1}}}}\n", key));
        EXPECT_NE(e.find("cannot be passed to the node"), std::string::npos) << key << ": " << e;
    }
    const auto files = fuzz::split_files("launch:\n  - node: {name: n, executable: x, params: {a: \"\\0b\\tc\\x7f\"}}\n");
    LoadOptions o;
    o.read_file = [&](const std::string& path) -> Result<std::string> { return files.at(path); };
    auto m = load(std::string(fuzz::kDir) + "/main.yaml", o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    ASSERT_EQ(m->nodes[0].param_args.size(), 4u);
    const std::string& arg = m->nodes[0].param_args[3];
    EXPECT_EQ(arg, "a:=\"\\x00b\\x09c\\x7f\"");
    Params p;
    ASSERT_TRUE(p.set(arg, Location{"command line"}).ok());
    EXPECT_EQ(p.get<std::string>("a", ""), std::string("\0b\tc\x7f", 5));
}

TEST(LaunchFuzzCorpus, DoublingArgumentsAreBounded) {
    std::string y = "launch:\n  - arg: {name: a0, default: \"xxxxxxxxxxxxxxxx\"}\n";
    for (int i = 1; i < 40; ++i) y += fmt::format("  - arg: {{name: a{}, default: \"$(var a{})$(var a{})\"}}\n", i, i - 1, i - 1);
    const std::string e = load_error(y);
    EXPECT_NE(e.find("expand to more than 65536 bytes"), std::string::npos) << e.substr(0, 500);
}

TEST(LaunchFuzzCorpus, IncludeFanOutIsBounded) {
    // Each file includes the next 10 times, 8 deep: 10^8 reads without the limit.
    std::string in = "launch:\n";
    for (int d = 0; d < 8; ++d) {
        for (int k = 0; k < 10; ++k) in += fmt::format("  - include: {{file: f{}.yaml}}\n", d + 1);
        in += fmt::format("#@file f{}.yaml\nlaunch:\n", d + 1);
    }
    in += "  - topic: {name: t/x, type: holo/Blob, slot_size: 1KiB}\n";
    const std::string e = load_error(in);
    EXPECT_NE(e.find("more than 1000 launch files read"), std::string::npos) << e.substr(0, 500);
}

}  // namespace
}  // namespace holo::launch
