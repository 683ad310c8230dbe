// The driver's pure parts: the committed evaluation plan and stability scenarios parse, the
// Table 3 / argument helpers, and each stability check on hand-made series (one that holds and
// one that does not, so no check can pass vacuously).
#include <cmath>

#include <gtest/gtest.h>

#include "shared/eval/config.hpp"
#include "shared/eval/stability.hpp"

namespace holo::eval {
namespace {

const std::string kRoot = HOLO_SOURCE_DIR;

TEST(EvalConfig, CommittedPlanParses) {
    auto c = load_eval_config(kRoot + "/configs/scenarios/eval.yaml");
    ASSERT_TRUE(c) << c.error().message;
    ASSERT_TRUE(c->profiles.count("quick") && c->profiles.count("full"));
    const Profile& q = c->profiles.at("quick");
    EXPECT_EQ(q.exhibits, std::vector<std::string>{"living_room"});
    for (int f : q.eval_frames) {
        EXPECT_GE(f, q.start_frame);
        EXPECT_LT(f, q.start_frame + q.frames);
    }
    EXPECT_TRUE(c->graph.method_args.count("ours") && c->graph.method_args.count("ibl"));
}

TEST(EvalConfig, UnknownKeyAndUnknownMethodAreErrors) {
    auto p = std::filesystem::temp_directory_path() / ("holo_eval_cfg_" + std::to_string(::getpid()) + ".yaml");
    {
        FILE* f = std::fopen(p.c_str(), "w");
        std::fputs("graph:\n  launch: x.yaml\n  method_args: {ours: []}\n  typo_key: 1\n"
                   "profiles:\n  quick: {methods: [ours, nope], frames: 4, eval_frames: [9]}\n", f);
        std::fclose(f);
    }
    auto c = load_eval_config(p.string());
    ASSERT_FALSE(c);
    const std::string& m = c.error().message;
    EXPECT_NE(m.find("typo_key"), std::string::npos) << m;
    EXPECT_NE(m.find("method 'nope'"), std::string::npos) << m;
    EXPECT_NE(m.find("eval_frames"), std::string::npos) << m;
    std::filesystem::remove(p);
}

TEST(EvalConfig, SubstituteAndGlob) {
    EXPECT_EQ(substitute("exhibit:={exhibit} n={frames}{frames}", {{"exhibit", "a.yaml"}, {"frames", "3"}}),
              "exhibit:=a.yaml n=33");
    EXPECT_EQ(substitute("{unknown}", {{"x", "y"}}), "{unknown}");
    EXPECT_TRUE(glob_match("camera_driver*", "camera_driver_cam2"));
    EXPECT_TRUE(glob_match("reflection_tracer", "reflection_tracer"));
    EXPECT_FALSE(glob_match("reflection_tracer", "reflection_tracer2"));
    EXPECT_FALSE(glob_match("cam*", "ca"));
}

TEST(Stability, CommittedScenariosParse) {
    auto c = load_stability_config(kRoot + "/configs/scenarios/stability.yaml");
    ASSERT_TRUE(c) << c.error().message;
    EXPECT_GE(c->scenarios.size(), 6u);
    for (const auto& s : c->scenarios) {
        EXPECT_FALSE(s.holds.empty()) << s.name << ": every scenario says what holds means";
        EXPECT_TRUE(std::filesystem::exists(kRoot + "/configs/scenarios/" + s.exhibit + ".yaml") ||
                    std::filesystem::exists(kRoot + "/configs/exhibits/" + s.exhibit + ".yaml"))
            << s.exhibit;
    }
}

std::vector<double> ramp(std::initializer_list<double> v) { return std::vector<double>(v); }

TEST(Stability, BetterThan) {
    ScenarioCheck c{.kind = "better_than", .method = "ours", .other = "ibl", .from = 1, .to = 3};
    auto yes = evaluate_check(c, {{"ours", ramp({9, 1, 1, 9})}, {"ibl", ramp({0, 2, 2, 0})}});
    EXPECT_TRUE(yes.holds) << yes.detail;
    auto no = evaluate_check(c, {{"ours", ramp({0, 3, 3, 0})}, {"ibl", ramp({9, 2, 2, 9})}});
    EXPECT_FALSE(no.holds) << no.detail;
    EXPECT_FALSE(evaluate_check(c, {{"ours", ramp({1, 1, 1})}}).holds);  // no ibl series
}

// metric: region reads the "<method>@region" series (the dynamic region's error per frame, NaN in
// frames without a region) and says so; the whole-object series are not consulted.
TEST(Stability, BetterThanInTheDynamicRegion) {
    ScenarioCheck c{.kind = "better_than", .method = "ours", .other = "ibl", .metric = "region", .from = 0, .to = 3};
    const double nan = std::nan("");
    std::map<std::string, std::vector<double>> s = {{"ours", ramp({5, 5, 5})}, {"ibl", ramp({1, 1, 1})},
                                                    {"ours@region", ramp({nan, 0.1, 0.2})},
                                                    {"ibl@region", ramp({nan, 0.3, 0.3})}};
    auto r = evaluate_check(c, s);
    EXPECT_TRUE(r.holds) << r.detail;  // the whole object says the opposite
    EXPECT_NE(r.detail.find("dynamic region"), std::string::npos) << r.detail;
    c.metric = "whole";
    EXPECT_FALSE(evaluate_check(c, s).holds);
    c.metric = "region";
    s.erase("ibl@region");
    EXPECT_FALSE(evaluate_check(c, s).holds);
}

TEST(Stability, SettlesAgainstBeforeAndOtherLate) {
    ScenarioCheck c{.kind = "settles", .method = "ours", .reference = "before", .from = 2, .within = 3, .factor = 2.0};
    // Before: mean 1 -> threshold 2. From frame 2: 5, 4, 1.5, 1.5, 1.5 -> settled after 2 frames.
    auto yes = evaluate_check(c, {{"ours", ramp({1, 1, 5, 4, 1.5, 1.5, 1.5})}});
    EXPECT_TRUE(yes.holds) << yes.detail;
    c.within = 1;
    EXPECT_FALSE(evaluate_check(c, {{"ours", ramp({1, 1, 5, 4, 1.5, 1.5, 1.5})}}).holds);
    ScenarioCheck o{.kind = "settles", .method = "ours", .other = "ibl", .reference = "other_late", .from = 0,
                    .within = 20, .factor = 1.25};
    std::vector<double> ibl(20, 1.0), ours(20, 3.0);  // a ghost that never fades
    EXPECT_FALSE(evaluate_check(o, {{"ours", ours}, {"ibl", ibl}}).holds);
    for (size_t i = 5; i < 20; ++i) ours[i] = 1.1;
    auto faded = evaluate_check(o, {{"ours", ours}, {"ibl", ibl}});
    EXPECT_TRUE(faded.holds) << faded.detail;
}

TEST(Stability, NoSpikesAndContinues) {
    ScenarioCheck s{.kind = "no_spikes", .method = "ours", .factor = 3.0};
    // Median of {0.9, 1, 1.2, x} = 1.1: the limit is 3.3.
    EXPECT_TRUE(evaluate_check(s, {{"ours", ramp({1, 1.2, 0.9, 3.2})}}).holds);
    EXPECT_FALSE(evaluate_check(s, {{"ours", ramp({1, 1.2, 0.9, 3.4})}}).holds);
    ScenarioCheck c{.kind = "continues", .method = "ours", .from = 2, .factor = 3.0, .min_delivered = 0.75};
    const double nan = std::nan("");
    EXPECT_TRUE(evaluate_check(c, {{"ours", ramp({1, 1, 2, nan, 2, 2, 2})}}).holds);   // 4 of 5 delivered
    EXPECT_FALSE(evaluate_check(c, {{"ours", ramp({1, 1, 2, nan, nan, 2, 2})}}).holds); // 3 of 5
    EXPECT_FALSE(evaluate_check(c, {{"ours", ramp({1, 1, 4, 4, 4, 4, 4})}}).holds);     // 4x worse
}

TEST(Stability, BoundedByEveryFrame) {
    ScenarioCheck c{.kind = "bounded_by", .method = "ours", .other = "ibl", .from = 1, .to = 4, .factor = 1.5};
    const double nan = std::nan("");
    // Frames 1..3: ratios 1.0, 1.4, (nan skipped); frame 0 and 4 are outside the window.
    auto yes = evaluate_check(c, {{"ours", ramp({9, 2, 2.8, nan, 9})}, {"ibl", ramp({1, 2, 2, 2, 1})}});
    EXPECT_TRUE(yes.holds) << yes.detail;
    auto no = evaluate_check(c, {{"ours", ramp({1, 2, 3.2, 2, 1})}, {"ibl", ramp({1, 2, 2, 2, 1})}});
    EXPECT_FALSE(no.holds) << no.detail;  // 1.6x at frame 2
    EXPECT_FALSE(evaluate_check(c, {{"ours", ramp({1, nan, nan, nan})}, {"ibl", ramp({1, 1, 1, 1})}}).holds);
}

TEST(EvalConfig, ProfilesCarryTheirCriteria) {
    auto c = load_eval_config(kRoot + "/configs/scenarios/eval.yaml");
    ASSERT_TRUE(c) << c.error().message;
    const Profile& q = c->profiles.at("quick");
    // Issue 6: the quick evaluation fails when ours loses its lead over IBL or a stability
    // scenario does not hold, so both must be configured for it.
    EXPECT_GT(q.ours_over_ibl_max, 0.0);
    EXPECT_LE(q.ours_over_ibl_max, 1.0);
    EXPECT_FALSE(q.stability.empty());
    auto st = load_stability_config(kRoot + "/configs/scenarios/stability.yaml");
    ASSERT_TRUE(st) << st.error().message;
    for (const auto& n : q.stability) {
        bool found = n == "all";
        for (const auto& s : st->scenarios) found |= s.name == n;
        EXPECT_TRUE(found) << n;
    }
}

// The error budget's profiles: the suite's check swaps every tracer stage and has a floor
// criterion; an unknown stage is an error naming it and the allowed ones.
TEST(EvalConfig, BudgetProfilesAndAnUnknownStage) {
    auto c = load_eval_config(kRoot + "/configs/scenarios/eval.yaml");
    ASSERT_TRUE(c) << c.error().message;
    const Profile& b = c->profiles.at("budget_check");
    EXPECT_EQ(b.budget_stages, (std::vector<std::string>{"radiance", "static", "psi_r"}));
    EXPECT_TRUE(b.budget_all_only);
    EXPECT_GT(b.budget_floor_max, 1.0);
    EXPECT_TRUE(c->profiles.at("full").budget_stages.empty());

    auto p = std::filesystem::temp_directory_path() / ("holo_eval_budget_" + std::to_string(::getpid()) + ".yaml");
    {
        FILE* f = std::fopen(p.c_str(), "w");
        std::fputs("graph:\n  launch: x.yaml\n  method_args: {ours: []}\n"
                   "profiles:\n  q: {methods: [ours], frames: 4, eval_frames: [1],\n"
                   "      budget: {stages: [mask, shading], steps: all}}\n", f);
        std::fclose(f);
    }
    auto bad = load_eval_config(p.string());
    std::filesystem::remove(p);
    ASSERT_FALSE(bad);
    const std::string& m = bad.error().message;
    EXPECT_NE(m.find(".yaml:6:"), std::string::npos) << m;  // the line of the stages list
    EXPECT_NE(m.find("budget.stages"), std::string::npos) << m;
    EXPECT_NE(m.find("'shading'"), std::string::npos) << m;
    EXPECT_NE(m.find("psi_r"), std::string::npos) << m;
}

}  // namespace
}  // namespace holo::eval
