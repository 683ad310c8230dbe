// The reflection_tracer's quality governor under a CPU hog (issue 14; docs/perf/governor.md). The
// whole graph of tests/governor/governor_launch.yaml runs live (a recorded session looped by four
// bag cameras, the foreground nodes, the merger, the governed tracer at 4 x 256^2 views and the
// compositor) with the living room's front (configs/exhibits/fronts/living_room_ours.yaml).
//   The governor gets the front's levels 0..j, j a middle level (the best one within 3 x the
//   cheapest's CPU ms), so that its best level runs several frames a second here.
//   1. Calibration: at a budget nothing reaches (10 s) the governor stays at level j; the
//      tracer's frame time there, T, is measured on this machine, now.
//   2. The tracer is restarted with the governor and the budget B = kBudgetOverLevel x T (level j
//      fits, with the governor's margin for stepping up), then runs without a hog: it holds a
//      level L0 (about j). When the machine's other load changed in between so much that the
//      calibration no longer holds (the governor at the cheapest level, or its frame time under
//      kStaleBelow x B), the pair is measured again (at most three times).
//   3. A busy loop on core 0 (the hog) starves the graph: the governor steps down to a
//      level below L0 and the tracer's frame time holds within 10 % of B.
//   4. The hog stops: the governor steps back up above the level it held under the hog.
// Every figure is compared with one measured in the same run (T, the levels with and without the
// hog), so a slower or busier machine changes T, not the outcome. Every wait has a deadline.
// HOLO_GOVERNOR_TRACE=file.csv writes the samples (time, phase, level, smoothed and last frame ms,
// budget) and runs longer phases plus a last one without the governor at the best level under the
// hog (the baseline of docs/perf/governor.md; scripts/perf/governor_chart.sh).

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "nodes/reflection_tracer/governor.hpp"
#include "shared/testing/temp_dir.hpp"
#include "tests/launch/launch_test_util.hpp"

namespace holo {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr double kBudgetOverLevel = 1.3;  // B / T: level j fits (T <= 0.8 B, the up margin)
constexpr double kStaleBelow = 0.55;      // no hog, frame time below this x B: the calibration is stale
constexpr const char* kHog = "exec taskset -c 0 sh -c 'while :; do :; done'";
constexpr double kHoldWithin = 1.10;     // under the hog: frame time <= 1.1 B

struct Sample {
    double t = 0;
    std::string phase;
    int level = -1, top = -1;
    double smoothed_ms = 0, last_ms = 0, budget_ms = 0;
};

/// The governor's note in the tracer's row of `holo node list`
/// ("quality 2/4 (scale 0.75 ss 1): 28.1 ms of 33.0 (last 30.2)"); false when absent.
bool parse_note(const std::string& list, Sample& s) {
    std::istringstream in(list);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("reflection_tracer ", 0) != 0) continue;
        const size_t q = line.find("quality ");
        if (q == std::string::npos) return false;
        if (std::sscanf(line.c_str() + q, "quality %d/%d", &s.level, &s.top) != 2) return false;
        const size_t c = line.find("): ", q);
        if (c == std::string::npos) return false;
        return std::sscanf(line.c_str() + c, "): %lf ms of %lf (last %lf)", &s.smoothed_ms, &s.budget_ms, &s.last_ms) == 3;
    }
    return false;
}

double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0 : s / double(v.size());
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

class GovernorRun {
public:
    GovernorRun(test::LaunchProcess& l, Clock::time_point t0) : l_(l), t0_(t0) {}
    /// Polls the tracer's note every 200 ms for `seconds` (or until `stop` holds) and keeps the samples.
    template <typename Stop>
    void sample(const std::string& phase, double seconds, Stop stop) {
        const auto end = Clock::now() + std::chrono::duration<double>(seconds);
        while (Clock::now() < end) {
            Sample s;
            if (parse_note(l_.request("list", 5).text, s)) {
                s.t = std::chrono::duration<double>(Clock::now() - t0_).count();
                s.phase = phase;
                all_.push_back(s);
                if (stop(s)) return;
            }
            std::this_thread::sleep_for(200ms);
        }
    }
    void sample(const std::string& phase, double seconds) {
        sample(phase, seconds, [](const Sample&) { return false; });
    }
    /// Samples of `phase` after the first `skip` share of it.
    std::vector<Sample> tail(const std::string& phase, double skip) const {
        std::vector<Sample> p;
        for (const Sample& s : all_)
            if (s.phase == phase) p.push_back(s);
        return std::vector<Sample>(p.begin() + std::ptrdiff_t(double(p.size()) * skip), p.end());
    }
    const std::vector<Sample>& all() const { return all_; }

private:
    test::LaunchProcess& l_;
    Clock::time_point t0_;
    std::vector<Sample> all_;
};

std::vector<double> levels(const std::vector<Sample>& v) {
    std::vector<double> out;
    for (const Sample& s : v) out.push_back(s.level);
    return out;
}

// The median of the samples' smoothed frame times (those that have one).
double median_smoothed_ms(const std::vector<Sample>& v) {
    std::vector<double> ms;
    for (const Sample& s : v)
        if (s.smoothed_ms > 0) ms.push_back(s.smoothed_ms);
    return median(ms);
}

TEST(Governor, StepsDownUnderACpuHogHoldsTheBudgetAndStepsBackUp) {
    const char* trace = std::getenv("HOLO_GOVERNOR_TRACE");
    const double stretch = trace ? 2.0 : 1.0;  // longer phases for the chart
    const std::string front_path = testing::source("configs/exhibits/fronts/living_room_ours.yaml");
    auto front = rt::load_front(front_path);
    ASSERT_TRUE(front.ok()) << front.error().message;
    ASSERT_GE(front->levels.size(), 3u) << front_path;

    size_t j = 1;
    while (j + 2 < front->levels.size() && front->levels[j + 1].cpu_ms <= 3.0 * front->levels[0].cpu_ms) ++j;
    testing::TempDir dir("governor");
    const std::string part = dir.file("front.yaml");  // the front's levels 0..j, as exported
    {
        std::ofstream out(part);
        out << fmt::format("exhibit: {}\nmethod: {}\nsource: \"levels 0..{} of {}\"\nlevels:\n", front->exhibit,
                           front->method, j, front_path);
        for (size_t i = 0; i <= j; ++i) {
            const rt::FrontLevel& v = front->levels[i];
            out << fmt::format("  - {{render_scale: {}, supersample: {}, frame_ms: {}, cpu_ms: {}, error: {}}}\n",
                               v.knobs.render_scale, v.knobs.supersample, v.frame_ms, v.cpu_ms, v.error);
        }
    }

    const std::string name = test::unique_name("gov");
    test::LaunchProcess l(testing::source("tests/governor/governor_launch.yaml"), name,
                          {"frame_budget_ms:=10000", "governor_front:=" + part});
    ASSERT_TRUE(l.wait_all("running", 15, 90)) << l.request("list").text << l.log();
    const auto t0 = Clock::now();
    GovernorRun run(l, t0);

    // 1. Level j's knobs without the governor: its frame time T (the tracer's mean step total).
    // 2. The budget, no hog (measured again while the calibration does not hold).
    double t_level = 0, budget = 0, level_quiet = 0, quiet_ms = 0;
    std::string quiet_phase;
    for (int attempt = 0; attempt < 3; ++attempt) {
        if (attempt > 0) {
            auto off = l.request("restart reflection_tracer frame_budget_ms:=10000", 120);
            ASSERT_TRUE(off.ok) << off.text;
        }
        // At a budget nothing reaches the governor stays at its best level, j: the last frame's
        // time in its status line, sampled after the first frames (psi_r traced, caches warm).
        std::this_thread::sleep_for(2s);
        const std::string cal_phase = fmt::format("calibrate_{}", attempt + 1);
        run.sample(cal_phase, 5);
        std::vector<double> cal;
        for (const Sample& c : run.tail(cal_phase, 0.0))
            if (c.level == int(j) && c.last_ms > 0) cal.push_back(c.last_ms);
        ASSERT_GE(cal.size(), 5u) << "the tracer's row never showed the governor's note:\n" << l.request("list").text;
        t_level = median(cal);
        budget = kBudgetOverLevel * t_level;
        auto r = l.request(fmt::format("restart reflection_tracer frame_budget_ms:={:.1f}", budget), 120);
        ASSERT_TRUE(r.ok) << r.text << l.log();
        quiet_phase = attempt == 0 ? "no_hog" : fmt::format("no_hog_{}", attempt + 1);
        run.sample(quiet_phase, 8 * stretch);
        const std::vector<Sample> quiet = run.tail(quiet_phase, 0.4);
        ASSERT_GE(quiet.size(), 5u) << "the tracer's row never showed the governor's note:\n" << l.request("list").text;
        level_quiet = mean(levels(quiet));
        quiet_ms = median_smoothed_ms(quiet);
        if (level_quiet >= 1.0 && quiet_ms >= kStaleBelow * budget) break;
        std::printf("calibrated %.1f ms at level %zu (budget %.1f), but without the hog the governor held level %.2f "
                    "at %.1f ms: the machine's other load changed; measuring again\n",
                    t_level, j, budget, level_quiet, quiet_ms);
    }
    ASSERT_GE(level_quiet, 1.0) << "even without the hog the governor needs the cheapest level (budget " << budget
                                << " ms): the machine's other load leaves the hog nothing to show";
    ASSERT_GE(quiet_ms, kStaleBelow * budget) << "the machine's other load kept changing: three calibrations stale";

    // 3. A hog on one core. Control: when the governor did not step down and the frame time did
    //    not rise either, the machine's other load fell as the hog started (other tests ending)
    //    and the hog showed nothing; the quiet phase and the hog are repeated once.
    std::optional<testing::NodeProcess> hog;
    double level_hog = 0, ms_hog = 0;
    for (int attempt = 0; attempt < 2; ++attempt) {
        if (attempt > 0) {
            hog->stop(SIGKILL, 1s);
            run.sample("no_hog_before_2", 8 * stretch);
            const std::vector<Sample> quiet = run.tail("no_hog_before_2", 0.4);
            ASSERT_GE(quiet.size(), 5u);
            level_quiet = mean(levels(quiet));
            quiet_ms = median_smoothed_ms(quiet);
        }
        auto h = testing::NodeProcess::spawn_shell(kHog);
        ASSERT_TRUE(h.ok()) << h.error().message;
        hog = std::move(h).value();
        const std::string phase = attempt == 0 ? "hog" : "hog_2";
        run.sample(phase, 12 * stretch);
        const std::vector<Sample> loaded = run.tail(phase, 0.4);
        ASSERT_GE(loaded.size(), 5u);
        level_hog = mean(levels(loaded));
        ms_hog = median_smoothed_ms(loaded);
        if (level_hog < level_quiet || ms_hog > 1.1 * quiet_ms) break;
        std::printf("under the hog: level %.2f at %.1f ms, without it %.2f at %.1f ms: the hog showed nothing (the "
                    "machine's other load fell); once more\n", level_hog, ms_hog, level_quiet, quiet_ms);
    }

    // 4. The hog stops: back up (the first up-step ends the phase, unless tracing for the chart).
    hog->stop(SIGKILL, 1s);
    run.sample("after", 16 * stretch, [&](const Sample& s) { return !trace && s.level > level_hog; });
    const std::vector<Sample> after = run.tail("after", 0.0);
    ASSERT_FALSE(after.empty());
    double max_after = -1;
    for (const Sample& s : after) max_after = std::max(max_after, double(s.level));

    // The baseline for the chart: level j held whatever it takes (as calibrated), under the same hog.
    double ms_ungoverned = 0;
    if (trace) {
        auto u = l.request("restart reflection_tracer frame_budget_ms:=10000", 120);
        EXPECT_TRUE(u.ok) << u.text;
        auto hog2 = testing::NodeProcess::spawn_shell(kHog);
        ASSERT_TRUE(hog2.ok());
        std::this_thread::sleep_for(3s);
        run.sample("baseline_hog", 10);
        hog2->stop(SIGKILL, 1s);
        std::vector<double> ms;
        for (const Sample& b : run.tail("baseline_hog", 0.0))
            if (b.level == int(j) && b.last_ms > 0) ms.push_back(b.last_ms);
        ms_ungoverned = median(ms);
        std::ofstream out(trace);
        out << "t_s,phase,level,top,smoothed_ms,last_ms,budget_ms\n";
        for (const Sample& s : run.all())
            if (s.phase != "baseline_hog") out << fmt::format("{:.2f},{},{},{},{:.2f},{:.2f},{:.2f}\n", s.t, s.phase, s.level, s.top, s.smoothed_ms,
                               s.last_ms, s.budget_ms);
        out << fmt::format("# level {} ({}) held at any cost: {:.2f} ms without the hog (calibration); {:.2f} ms under it\n",
                           j, rt::level_label(front->levels[j]), t_level, ms_ungoverned);
    }

    std::printf("level %zu (%s) held at any cost: T %.1f ms; budget %.1f ms; mean level without hog %.2f, with hog "
                "%.2f (frame %.1f ms = %.2f x budget), after the hog up to %.0f%s\n",
                j, rt::level_label(front->levels[j]).c_str(), t_level, budget, level_quiet, level_hog, ms_hog,
                ms_hog / budget, max_after,
                trace ? fmt::format("; level {} held at any cost under the hog {:.1f} ms", j, ms_ungoverned).c_str() : "");
    EXPECT_LT(level_hog, level_quiet) << "the governor did not step down under the hog";
    EXPECT_LE(ms_hog, kHoldWithin * budget) << "frame time under the hog not within 10 % of the budget";
    EXPECT_GT(max_after, level_hog) << "the governor did not step back up once the hog stopped";
}

}  // namespace
}  // namespace holo
