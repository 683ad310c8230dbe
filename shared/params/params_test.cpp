#include "shared/params/params.hpp"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace holo {
namespace {

Params load(const char* text, const char* name = "cfg.yaml") {
    auto p = Params::from_string(text, name);
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message);
    return p.ok() ? p.value() : Params{};
}

TEST(Params, TypedGettersReturnValuesAndDefaults) {
    Params p = load("rate_hz: 12.5\ncount: 7\nname: cam0\nflag: yes\nsizes: [1, 2, 3]\n");
    EXPECT_DOUBLE_EQ(p.get("rate_hz", 30.0), 12.5);
    EXPECT_EQ(p.get("count", 1), 7);
    EXPECT_EQ(p.get<std::string>("name", "x"), "cam0");
    EXPECT_TRUE(p.get("flag", false));
    EXPECT_EQ(p.get_list<int>("sizes", {}), (std::vector<int>{1, 2, 3}));
    EXPECT_EQ(p.get("missing", 42), 42);
    EXPECT_TRUE(p.finish().ok());
}

TEST(Params, UnknownKeyNamesFileLineAndKnownKeys) {
    Params p = load("rate_hz: 10\nrat_hz: 11\n", "params/demo.yaml");
    (void)p.get("rate_hz", 1.0);
    auto r = p.finish();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("params/demo.yaml:2:"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("rat_hz: unknown key"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("known keys here: rate_hz"), std::string::npos) << r.error().message;
}

TEST(Params, OutOfRangeNamesRangeAndFound) {
    Params p = load("a: 1\nrate_hz: 5000\n");
    (void)p.get("a", 0);
    EXPECT_DOUBLE_EQ(p.get("rate_hz", 30.0, Range<double>{0.1, 1000.0}), 30.0);
    auto r = p.finish();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cfg.yaml:2:10: rate_hz: expected a value in [0.1, 1000], found '5000'"),
              std::string::npos)
        << r.error().message;
}

TEST(Params, WrongTypeAndChoice) {
    Params p = load("count: lots\nmode: slow\n");
    EXPECT_EQ(p.get("count", 3), 3);
    EXPECT_EQ(p.get_choice("mode", "fast", {"fast", "exact"}), "fast");
    auto r = p.finish();
    ASSERT_FALSE(r.ok());
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("cfg.yaml:1:8: count: expected an integer, found 'lots'"), std::string::npos) << m;
    EXPECT_NE(m.find("cfg.yaml:2:7: mode: expected one of {fast, exact}, found 'slow'"), std::string::npos) << m;
}

TEST(Params, NestedMapsReportDottedKeys) {
    Params p = load("filter:\n  sigma: 2\n  sigmaa: 3\n");
    Params f = p.sub("filter");
    EXPECT_EQ(f.get("sigma", 0.0), 2.0);
    Params absent = p.sub("absent");
    EXPECT_EQ(absent.get("x", 9), 9);
    auto r = p.finish();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cfg.yaml:3:3: filter.sigmaa: unknown key"), std::string::npos)
        << r.error().message;
}

TEST(Params, OverridesAndMergeKeepOrigins) {
    Params p = load("rate_hz: 10\nfilter: {sigma: 1}\n");
    Params inline_p = load("filter: {sigma: 2, radius: 4}\n", "launch/demo.yaml");
    p.merge(inline_p);
    ASSERT_TRUE(p.set("rate_hz:=20", Location{"command line"}).ok());
    ASSERT_TRUE(p.set("filter.radius:=abc", Location{"command line"}).ok());
    EXPECT_FALSE(p.set("no_assignment", Location{"command line"}).ok());
    EXPECT_EQ(p.get("rate_hz", 0), 20);
    Params f = p.sub("filter");
    EXPECT_EQ(f.get("sigma", 0), 2);
    EXPECT_EQ(f.location("sigma").file, "launch/demo.yaml");
    EXPECT_EQ(f.get("radius", 1), 1);
    auto r = p.finish();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("command line: filter.radius: expected an integer, found 'abc'"),
              std::string::npos)
        << r.error().message;
}

TEST(Params, BytesWithUnits) {
    EXPECT_EQ(parse_bytes("2MiB"), 2u << 20);
    EXPECT_EQ(parse_bytes("512 KiB"), 512u << 10);
    EXPECT_EQ(parse_bytes("4096"), 4096u);
    EXPECT_EQ(parse_bytes("3MB"), 3000000u);
    EXPECT_FALSE(parse_bytes("2 parsecs"));
    EXPECT_FALSE(parse_bytes("MiB"));
    Params p = load("slot: 1GiB\n");
    EXPECT_EQ(p.get_bytes("slot", 0, {1, 1u << 20}), 0u);
    ASSERT_FALSE(p.finish().ok());
}

TEST(Params, FileErrors) {
    auto missing = Params::from_file("/nonexistent/x.yaml");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("/nonexistent/x.yaml: cannot read"), std::string::npos);
    const std::string path = ::testing::TempDir() + "/holo_params_bad.yaml";
    std::ofstream(path) << "a: 1\nb: [1, 2\n";
    auto bad = Params::from_file(path, "bad.yaml");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("bad.yaml:"), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("YAML syntax error"), std::string::npos);
    std::ofstream(path) << "- 1\n- 2\n";
    auto list = Params::from_file(path, "list.yaml");
    ASSERT_FALSE(list.ok());
    EXPECT_NE(list.error().message.find("expected a map of parameters"), std::string::npos);
    std::remove(path.c_str());
}

TEST(Params, ListOfMapsAndDumpRead) {
    Params p = load("items:\n  - {a: 1}\n  - {a: 2, b: 3}\n");
    auto items = p.sub_list("items");
    ASSERT_EQ(items.size(), 2u);
    EXPECT_EQ(items[0].get("a", 0), 1);
    EXPECT_EQ(items[1].get("a", 0), 2);
    auto r = p.finish();
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cfg.yaml:3:12: items[1].b: unknown key"), std::string::npos)
        << r.error().message;
    EXPECT_NE(p.dump_read().find("items[0].a: 1  # cfg.yaml:2:9"), std::string::npos) << p.dump_read();
}

}  // namespace
}  // namespace holo

namespace holo {
namespace {

TEST(Params, FlowRoundTripKeepsValuesAndQuotes) {
    Params p = Params::from_string("a: 5\nb: [1, \"x: y\", 'q\"']\nc: {d: true}\ne:\n", "f.yaml").value();
    const std::string a = p.flow("a"), b = p.flow("b"), c = p.flow("c"), e = p.flow("e");
    EXPECT_EQ(a, "\"5\"");
    EXPECT_EQ(e, "~");
    Params q;
    ASSERT_TRUE(q.set("a:=" + a, Location{"x"}).ok());
    ASSERT_TRUE(q.set("b:=" + b, Location{"x"}).ok());
    ASSERT_TRUE(q.set("c:=" + c, Location{"x"}).ok());
    EXPECT_EQ(q.get("a", 0), 5);
    EXPECT_EQ(q.get_list<std::string>("b", {}), (std::vector<std::string>{"1", "x: y", "q\""}));
    EXPECT_TRUE(q.sub("c").get("d", false));
    EXPECT_TRUE(q.finish().ok()) << q.finish().error().message;
    EXPECT_TRUE(p.finish().ok());
}

TEST(Params, MapScalarsSubstitutes) {
    Params p = Params::from_string("a: $(x)\nn: {b: [$(x), 2]}\n", "f.yaml").value();
    p.map_scalars([](const std::string& s, const Location&) { return s == "$(x)" ? std::string("7") : s; });
    EXPECT_EQ(p.get("a", 0), 7);
    EXPECT_EQ(p.sub("n").get_list<int>("b", {}), (std::vector<int>{7, 2}));
}

}  // namespace
}  // namespace holo
