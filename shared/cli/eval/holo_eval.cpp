// holo-eval: the `holo eval` verb. Runs every exhibit x virtual object x method of a profile of
// configs/scenarios/eval.yaml through the real graph in lockstep (deterministic), scores the four
// views against cached path-traced ground truth (`holo scene gt`), sweeps the quality knobs and
// MCPT's samples per pixel, and writes Markdown tables, CSV and PNG charts.
//
//   holo eval [--quick] [--out DIR] [--work DIR] [--config FILE] [--profile NAME]
//             [--exhibits a,b] [--exhibit FILE]... [--objects a,b] [--methods a,b] [--no-graph]
//             [--threads N]
//   holo eval --stability [name,...]     the scenarios of configs/scenarios/stability.yaml
//
// --quick: profile "quick", output in <build>/eval_quick (docs/results is only written by a full
// run). --exhibit FILE (repeatable): score that exhibit file, wherever it lies, instead of the
// profile's exhibits (named by the file's stem). --no-graph: skip the graph runs (ground truth and
// the path-traced MCPT sweep only). Each base run's four views are saved under <out>/images/ as
// display PNG and linear EXR.
// Exit codes: 0 ok; 1 a stage failed or a stability scenario did not hold (the summary names which
// and why); 2 usage or bad config; 3 everything ran and held except the profile's ours-vs-IBL
// criterion (ours lost its lead over IBL: a failure of the method, not of the harness; CTest
// eval_quick fails on it like on any other exit code but 0).
//
// The stages, in the order main() runs them: plan_variants (one exhibit file per exhibit x object,
// and the sensor-off copies), plan_graph_jobs (base runs and sweeps), plan_progress (the progress
// bar's jobs), run_ground_truth, run_mcpt_sweep, run_graph_jobs (run_one_graph: launch, score,
// time), check_lead (the profile's criterion), the stability scenarios, finish (report, charts,
// exit code). The library code they call is in shared/eval/.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "shared/cli/common/args.hpp"
#include "shared/core/atomic_file.hpp"
#include "shared/core/strings.hpp"
#include "shared/eval/budget.hpp"
#include "shared/eval/config.hpp"
#include "shared/eval/front_export.hpp"
#include "shared/eval/graph_runner.hpp"
#include "shared/eval/ground_truth.hpp"
#include "shared/eval/io.hpp"
#include "shared/eval/metrics.hpp"
#include "shared/eval/logged_run.hpp"
#include "shared/eval/progress.hpp"
#include "shared/eval/report.hpp"
#include "shared/eval/stability.hpp"
#include "shared/eval/variants.hpp"
#include "shared/pathtracer/pathtracer.hpp"
#include "shared/scene/ray_scene.hpp"
#include "shared/scene/scene.hpp"

namespace fs = std::filesystem;
using namespace holo;
using namespace holo::eval;

namespace {

struct Cli {
    std::string profile = "full";
    std::string config;
    fs::path out, work;
    std::vector<std::string> exhibits, objects, methods;
    bool no_graph = false;
    bool stability = false;
    std::vector<std::string> scenarios;
    int threads = 0;
    fs::path export_front, from;  ///< --export-front FILE [--from DIR]
};

/// Fills `cli` from the arguments (CLI11, shared/cli/common/args.hpp); an exit code when main
/// should return at once (help: 0, a bad argument: 2).
std::optional<int> parse_cli(int argc, char** argv, Cli& cli) {
    CLI::App app{"Score methods against path-traced ground truth: Tables 1-3, sweeps, stability (shared/eval/README.md).",
                 "holo eval"};
    holo::cli::configure(app);
    bool quick = false;
    std::string exhibits, objects, methods, out, work, export_front, from;
    std::vector<std::string> exhibit_files, stability;
    app.add_flag("--quick", quick, "the quick profile (--profile quick)");
    app.add_option("--profile", cli.profile, "the profile of the evaluation config (default full)")->type_name("NAME");
    app.add_option("--config", cli.config, "the evaluation config (default configs/scenarios/eval.yaml)")
        ->type_name("FILE");
    app.add_option("--out", out, "where the report goes")->type_name("DIR");
    app.add_option("--work", work, "the work folder (runs, ground truth)")->type_name("DIR");
    app.add_option("--exhibits", exhibits, "only these exhibits (comma-separated names)")->type_name("a,b");
    app.add_option("--exhibit", exhibit_files, "an exhibit file, named by its stem (repeatable)")
        ->type_name("FILE")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--objects", objects, "only these objects (comma-separated)")->type_name("a,b");
    app.add_option("--methods", methods, "only these methods (comma-separated)")->type_name("a,b");
    app.add_flag("--no-graph", cli.no_graph, "score without running the node graph");
    app.add_option("--threads", cli.threads, "worker threads (0: one per core)")
        ->check(holo::cli::whole_number(0, 1024));
    auto* stab = app.add_option("--stability", stability, "only the stability scenarios (optionally these, comma-separated)")
                     ->expected(0, 1)
                     ->type_name("[name,...]");
    app.add_option("--export-front", export_front, "write the governor's front of a sweep to FILE")->type_name("FILE");
    app.add_option("--from", from, "with --export-front: the sweep's output folder")->type_name("DIR");
    if (auto code = holo::cli::parse(app, argc, argv)) return code;
    if (quick) cli.profile = "quick";
    cli.out = out;
    cli.work = work;
    cli.export_front = export_front;
    cli.from = from;
    if (!exhibits.empty()) cli.exhibits = strings::split(exhibits);
    cli.exhibits.insert(cli.exhibits.end(), exhibit_files.begin(), exhibit_files.end());
    if (!objects.empty()) cli.objects = strings::split(objects);
    if (!methods.empty()) cli.methods = strings::split(methods);
    cli.stability = stab->count() > 0;
    if (!stability.empty() && !stability[0].empty()) cli.scenarios = strings::split(stability[0]);
    return std::nullopt;
}

fs::path bin_dir() {
    std::error_code ec;
    fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path(HOLO_BINARY_DIR) / "bin" : self.parent_path();
}

// A method's per-frame reflection time: the tracer node's NodeTiming total, mean over frames.
// The `publish` step is left out: in lockstep it includes waiting for the slowest reader to release
// a slot (back-pressure), which is not the method's work.
TimingStats tracer_time(const GraphResult& g, const std::string& tracer_node) {
    std::vector<double> ms;
    for (const auto& t : g.timings)
        if (glob_match(tracer_node + "*", t.timing.node)) {
            double total = t.timing.total_ms;
            for (uint32_t s = 0; s < std::min<uint32_t>(t.timing.step_count, msgs::NodeTiming::kMaxSteps); ++s)
                if (std::string(t.timing.step_name[s], strnlen(t.timing.step_name[s], sizeof(t.timing.step_name[s]))) ==
                    "publish")
                    total -= t.timing.step_ms[s];
            ms.push_back(std::max(0.0, total));
        }
    return timing_stats(ms);
}

// Mean per-frame time of each paper step: per frame (seq), sum the matching steps of every
// matching node, then average over frames that had any.
std::map<std::string, double> paper_steps(
    const GraphResult& g, const std::vector<std::pair<std::string, std::vector<std::string>>>& map) {
    std::map<std::string, double> out;
    for (const auto& [step, patterns] : map) {
        std::map<uint64_t, double> per_frame;
        for (const auto& rec : g.timings) {
            const auto& t = rec.timing;
            std::string node(t.node, strnlen(t.node, sizeof(t.node)));
            for (const auto& pat : patterns) {
                size_t colon = pat.find(':');
                std::string np = pat.substr(0, colon);
                if (!glob_match(np, node)) continue;
                if (colon == std::string::npos) {
                    per_frame[t.header.seq] += t.total_ms;
                    continue;
                }
                std::string sp = pat.substr(colon + 1);
                for (uint32_t s = 0; s < std::min<uint32_t>(t.step_count, msgs::NodeTiming::kMaxSteps); ++s) {
                    std::string name(t.step_name[s], strnlen(t.step_name[s], sizeof(t.step_name[s])));
                    if (glob_match(sp, name)) per_frame[t.header.seq] += t.step_ms[s];
                }
            }
        }
        double sum = 0.0;
        for (const auto& [seq, ms] : per_frame) sum += ms;
        out[step] = per_frame.empty() ? std::nan("") : sum / double(per_frame.size());
    }
    return out;
}

// Pooled region error of the four views of `vs` against the ground truth. Views of another size
// (the view_size sweep) are resampled to the ground truth's size first, as a display would show
// them: area averaging when larger, bilinear when smaller; the same square aspect is required.
Result<RegionError> score_views(const ViewSet& vs, const GtFrame& gt) {
    std::vector<RegionError> parts;
    for (size_t k = 0; k < 4; ++k) {
        cv::Mat img = vs.radiance[k];
        const cv::Size want = gt.radiance[k].size();
        if (img.empty()) return make_error("view {} is empty", k);
        if (img.size() != want) {
            if (img.cols * want.height != img.rows * want.width)
                return make_error("view {} is {}x{}, ground truth {}x{} (another aspect)", k, img.cols, img.rows,
                                  want.width, want.height);
            cv::Mat r;
            cv::resize(img, r, want, 0, 0, img.cols > want.width ? cv::INTER_AREA : cv::INTER_LINEAR);
            img = r;
        }
        parts.push_back(mse_in_region(to_display(img), to_display(gt.radiance[k]), gt.region[k]));
    }
    return pool(parts);
}

// Mean per-frame time of every step the tracer node reports (its NodeTiming step names).
std::map<std::string, double> tracer_steps(const GraphResult& g, const std::string& tracer_node) {
    std::map<std::string, std::pair<double, int>> acc;
    for (const auto& rec : g.timings) {
        const auto& t = rec.timing;
        std::string node(t.node, strnlen(t.node, sizeof(t.node)));
        if (!glob_match(tracer_node + "*", node)) continue;
        for (uint32_t s = 0; s < std::min<uint32_t>(t.step_count, msgs::NodeTiming::kMaxSteps); ++s) {
            std::string name(t.step_name[s], strnlen(t.step_name[s], sizeof(t.step_name[s])));
            acc[name].first += t.step_ms[s];
            acc[name].second += 1;
        }
    }
    std::map<std::string, double> out;
    for (const auto& [k, v] : acc) out[k] = v.first / std::max(1, v.second);
    return out;
}

// Output of a short command (git, lscpu) for the provenance lines; "" when it fails.
std::string capture(const std::string& cmd) {
    std::string out;
    if (FILE* f = ::popen(cmd.c_str(), "r")) {
        char buf[512];
        while (std::fgets(buf, sizeof(buf), f)) out += buf;
        ::pclose(f);
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    return out;
}

std::string utc_now() {
    std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
    return buf;
}

std::string load_average() {
    std::string l = capture("cut -d' ' -f1-3 /proc/loadavg");
    return l.empty() ? "?" : l;
}

// Where the numbers come from: the command, the source tree's commit (and whether tracked files
// differed from it), the machine, start time and load.
Provenance provenance(const fs::path& root, int argc, char** argv) {
    Provenance p;
    // The command as a reader can repeat it: a --work / --out folder outside the repository is
    // written as $WORK (and $WORK/...), one inside it relative to the repository, so no machine's
    // paths end up in the committed results.
    p.command = "holo eval";
    std::string work;
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--work" && i + 1 < argc) work = fs::weakly_canonical(argv[i + 1]).string();
    auto portable = [&](const std::string& path) {
        const std::string abs = fs::weakly_canonical(path).string();
        const std::string r = fs::weakly_canonical(root).string();
        if (abs.rfind(r + "/", 0) == 0) return abs.substr(r.size() + 1);
        if (!work.empty() && (abs == work || abs.rfind(work + "/", 0) == 0)) return "$WORK" + abs.substr(work.size());
        return std::string("$DIR");
    };
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        p.command += " " + a;
        if ((a == "--work" || a == "--out" || a == "--exhibit" || a == "--config") && i + 1 < argc)
            p.command += " " + portable(argv[++i]);
    }
    const std::string q = "git -C '" + root.string() + "' ";
    p.commit = capture(q + "rev-parse HEAD 2>/dev/null");
    p.commit_subject = capture(q + "log -1 --format=%s 2>/dev/null");
    p.dirty_files = capture(q + "status --porcelain --untracked-files=no 2>/dev/null | wc -l");
    // The names, tracked and untracked (others' work in progress in the shared tree is built too).
    p.dirty_list = capture(q + "status --porcelain 2>/dev/null | cut -c4- | tr '\\n' ' '");
    p.machine = capture("lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1") + ", " +
                std::to_string(::sysconf(_SC_NPROCESSORS_ONLN)) + " cores";
    p.started = utc_now();
    p.load_start = load_average();
    return p;
}

struct Variant {
    std::string exhibit, object;
    fs::path file;
    std::map<int, GtFrame> gt;  // by frame
    int ideal_of = -1;          // >= 0: the sensor-off copy of variants[ideal_of] (same ground truth)
};

struct GraphJob {
    size_t variant;
    std::string method, knob, value;
    /// >= 0: a run that plays the profile's frames up to this scored frame and scores only it (the
    /// error budget's truth runs: a frame of truth takes longer than the upstream nodes' lockstep
    /// writers wait, so it must be the last frame played). Runs of one job split by frame are
    /// pooled into one result.
    int frame = -1;
};

/// One evaluation: what it runs and what it found so far.
struct Eval {
    Cli cli;
    fs::path root = HOLO_SOURCE_DIR;
    fs::path holo_scene, holo_launch, launch_file;
    EvalConfig cfg;
    Profile prof;
    Report rep;
    bool graph = true;
    Progress progress;
    std::vector<Variant> variants;
    std::vector<GraphJob> graph_jobs;
    std::optional<StabilityConfig> stab;
    std::vector<std::string> stab_names;
    int failures = 0;
    int lead_failures = 0;  // of those, the ours-vs-IBL criterion

    void fail(std::string what) {
        rep.failures.push_back(std::move(what));
        ++failures;
    }
    StabilityContext stability_context() const {
        StabilityContext ctx{root, cli.work, cli.out, holo_scene, holo_launch, cfg.graph, cli.threads, graph};
        ctx.provenance = &rep.provenance;
        return ctx;
    }
    double view_px4() const { return 4.0 * prof.view_size * prof.view_size; }
    uint64_t seq_of(int frame) const { return uint64_t(cfg.graph.background_frames + frame - prof.start_frame); }
};

/// The configuration, the profile with the command line's overrides, the tools and output folders.
/// An exit code when the evaluation cannot start.
std::optional<int> configure(Eval& ev, int argc, char** argv) {
    Cli& cli = ev.cli;
    if (cli.config.empty()) cli.config = (ev.root / "configs/scenarios/eval.yaml").string();
    auto cfg = load_eval_config(cli.config);
    if (!cfg) {
        std::fprintf(stderr, "holo eval: %s\n", cfg.error().message.c_str());
        return 2;
    }
    ev.cfg = std::move(cfg).value();
    if (!ev.cfg.profiles.count(cli.profile)) {
        std::fprintf(stderr, "holo eval: %s: no profile '%s'\n", cli.config.c_str(), cli.profile.c_str());
        return 2;
    }
    Profile& prof = ev.prof = ev.cfg.profiles[cli.profile];
    if (!cli.exhibits.empty()) prof.exhibits = cli.exhibits;
    if (!cli.objects.empty()) prof.objects = cli.objects;
    if (!cli.methods.empty()) prof.methods = cli.methods;
    if (prof.exhibits.size() == 1 && prof.exhibits[0] == "all") {
        prof.exhibits.clear();
        for (const auto& e : fs::directory_iterator(ev.root / "configs/exhibits"))
            if (e.path().extension() == ".yaml") prof.exhibits.push_back(e.path().stem().string());
        std::sort(prof.exhibits.begin(), prof.exhibits.end());
    }
    if (cli.work.empty()) cli.work = fs::path(HOLO_BINARY_DIR) / ("eval_" + prof.name);
    if (cli.out.empty())
        cli.out = prof.name == "full" ? ev.root / "docs/results"
                                      : fs::path(HOLO_BINARY_DIR) / ("eval_" + prof.name) / "results";
    const fs::path bins = bin_dir();
    ev.holo_scene = bins / "holo-scene";
    ev.holo_launch = bins / "holo-launch";
    ev.launch_file = ev.root / ev.cfg.graph.launch;

    ev.rep.provenance = provenance(ev.root, argc, argv);
    ev.rep.profile = prof;
    ev.rep.config_file = cli.config;
    ev.rep.out = cli.out;
    if (!fs::exists(ev.holo_scene)) {
        std::fprintf(stderr, "holo eval: %s not built (ground truth needs it)\n", ev.holo_scene.c_str());
        return 1;
    }
    ev.graph = !cli.no_graph;
    if (ev.graph && (!fs::exists(ev.holo_launch) || !fs::exists(ev.launch_file))) {
        ev.rep.blocked.push_back(fmt::format("graph runs skipped: {} {}",
                                             fs::exists(ev.holo_launch) ? "" : ev.holo_launch.string() + " not built;",
                                             fs::exists(ev.launch_file) ? "" : ev.launch_file.string() + " does not exist"));
        ev.graph = false;
    }
    if (cli.no_graph) ev.rep.blocked.push_back("graph runs skipped (--no-graph)");
    return std::nullopt;
}

/// `holo eval --export-front FILE [--from DIR]`: the reflection_tracer governor's front from the
/// runs.csv of the profile's finished sweep (in DIR, default the profile's --out), for the
/// profile's first exhibit, object and method.
int run_export_front(Eval& ev) {
    FrontExportOptions o;
    o.exhibit = ev.prof.sweep_exhibits.empty() ? ev.prof.exhibits.front() : ev.prof.sweep_exhibits.front();
    o.object = ev.prof.objects.front();
    o.method = ev.prof.methods.front();
    for (const std::string& a : ev.cfg.graph.args)  // the base run's value of a governed parameter
        for (auto& [name, v] : o.base)
            if (a.rfind(name + ":=", 0) == 0) v = a.substr(name.size() + 2);
    o.knob_args = ev.cfg.graph.knob_args;
    const fs::path from = ev.cli.from.empty() ? ev.cli.out : ev.cli.from;
    o.source = fmt::format("holo eval --profile {0}, then holo eval --profile {0} --export-front {1}; commit {2}, {3}",
                           ev.prof.name, ev.cli.export_front.string(), ev.rep.provenance.commit, ev.rep.provenance.machine);
    auto text = export_front(from / "runs.csv", o);
    if (!text) {
        std::fprintf(stderr, "holo eval: --export-front: %s\n", text.error().message.c_str());
        return 1;
    }
    if (auto w = files::write_file_atomic(ev.cli.export_front, *text); !w) {
        std::fprintf(stderr, "holo eval: --export-front: %s\n", w.error().message.c_str());
        return 1;
    }
    std::fprintf(stderr, "holo eval: the front of %s x %s x %s in %s\n", o.exhibit.c_str(), o.object.c_str(),
                 o.method.c_str(), ev.cli.export_front.c_str());
    return 0;
}

/// `holo eval --stability`: only the scenarios, their report and charts.
int run_stability_only(Eval& ev) {
    auto sc = load_stability_config((ev.root / "configs/scenarios/stability.yaml").string());
    if (!sc) {
        std::fprintf(stderr, "holo eval: %s\n", sc.error().message.c_str());
        return 2;
    }
    const StabilityContext ctx = ev.stability_context();
    std::vector<std::string> failures;
    add_stability_jobs(ctx, *sc, ev.cli.scenarios, ev.progress);
    if (auto r = run_stability(ctx, *sc, ev.cli.scenarios, ev.progress, failures, nullptr); !r) {
        std::fprintf(stderr, "holo eval: %s\n", r.error().message.c_str());
        return 1;
    }
    if (ev.graph) {
        const fs::path plot = ev.root / "scripts/eval/plot_results.py";
        auto pr = run({"/usr/bin/python3", plot.string(), "--in", ev.cli.out.string(), "--out", ev.cli.out.string()},
                      ev.cli.work / "logs" / "plot_stability.log", std::chrono::minutes(5));
        if (!pr) failures.push_back("charts: " + pr.error().message);
    }
    std::fprintf(stderr, "holo eval --stability: results in %s/stability.md (%s)\n", ev.cli.out.c_str(),
                 format_duration(ev.progress.elapsed_s()).c_str());
    for (const auto& f : failures) std::fprintf(stderr, "  FAILED %s\n", f.c_str());
    for (const auto& b : ev.rep.blocked) std::fprintf(stderr, "  SKIPPED %s\n", b.c_str());
    return failures.empty() ? 0 : 1;
}

/// One exhibit file per exhibit x object at the profile's sizes, plus a sensor-off copy of each
/// exhibit's first object when the profile names ideal-sensor methods.
Result<void> plan_variants(Eval& ev) {
    const Profile& prof = ev.prof;
    // A profile names exhibits of configs/exhibits (or configs/scenarios); --exhibit FILE gives any
    // exhibit file, named in the results by its stem.
    auto exhibit_file = [&](const std::string& e) {
        if (e.find('/') != std::string::npos || fs::path(e).extension() == ".yaml") return fs::absolute(e);
        fs::path a = ev.root / "configs/exhibits" / (e + ".yaml");
        return fs::exists(a) ? a : ev.root / "configs/scenarios" / (e + ".yaml");
    };
    for (const auto& named : prof.exhibits)
        for (const auto& o : prof.objects) {
            const fs::path exhibit_path = exhibit_file(named);
            if (!fs::exists(exhibit_path)) return make_error("{}: no such exhibit file (exhibit '{}')", exhibit_path.string(), named);
            const std::string e = exhibit_path.stem().string();
            Variant v{e, o, ev.cli.work / "exhibits" / fmt::format("{}__{}.yaml", e, o), {}};
            VariantSpec spec;
            spec.exhibit = exhibit_path;
            spec.object = ev.root / "configs/scenarios/objects" / (o + ".yaml");
            spec.overrides = {{"views.width", std::to_string(prof.view_size)},
                              {"views.height", std::to_string(prof.view_size)}};
            if (prof.camera_width > 0) {
                spec.overrides["cameras.width"] = std::to_string(prof.camera_width);
                spec.overrides["cameras.height"] = std::to_string(prof.camera_height);
            }
            spec.name = e + "_" + o;
            if (auto r = write_variant(spec, v.file); !r) return r;
            ev.variants.push_back(std::move(v));
            if (o != prof.objects.front() || prof.ideal_sensor_methods.empty()) continue;
            Variant iv{e, o, ev.cli.work / "exhibits" / fmt::format("{}__{}__ideal_sensor.yaml", e, o), {},
                       int(ev.variants.size()) - 1};
            spec.overrides["sensor.enabled"] = "false";
            spec.name = e + "_" + o + "_ideal_sensor";
            if (auto r = write_variant(spec, iv.file); !r) return r;
            ev.variants.push_back(std::move(iv));
        }
    return ok();
}

/// The graph runs: every method's base run per variant, the sensor-off runs, and the sweeps on the
/// first object of the sweep exhibits (or of every exhibit for the methods in sweep_every_exhibit).
void plan_graph_jobs(Eval& ev) {
    const Profile& prof = ev.prof;
    auto contains = [](const std::vector<std::string>& v, const std::string& x) {
        return std::find(v.begin(), v.end(), x) != v.end();
    };
    for (size_t vi = 0; vi < ev.variants.size(); ++vi) {
        const Variant& v = ev.variants[vi];
        if (v.ideal_of >= 0) {
            for (const auto& m : prof.ideal_sensor_methods) ev.graph_jobs.push_back({vi, m, "sensor", "off"});
            continue;
        }
        std::vector<std::string> methods = prof.methods;
        for (const auto& [m, sw] : prof.sweeps)
            if (!contains(methods, m)) methods.push_back(m);
        for (const auto& m : methods) {
            if (contains(prof.methods, m)) ev.graph_jobs.push_back({vi, m, "base", "-"});
            if (m == "ours")  // the error budget (shared/eval/budget.hpp): ours with stages swapped
                for (size_t i = prof.budget_all_only ? prof.budget_stages.size() - 1 : 0; i < prof.budget_stages.size(); ++i)
                    for (int f : prof.eval_frames)
                        ev.graph_jobs.push_back({vi, m, "truth", budget_step_value(prof.budget_stages, i), f});
            if (v.object != prof.objects.front() || !prof.sweeps.count(m)) continue;
            if (!contains(prof.sweep_every_exhibit, m) && !contains(prof.sweep_exhibits, v.exhibit)) continue;
            for (const auto& sw : prof.sweeps.at(m))
                for (const auto& val : sw.values) ev.graph_jobs.push_back({vi, m, sw.knob, val});
        }
    }
}

/// The progress bar's jobs (with their expected costs) and the profile's stability scenarios.
std::optional<int> plan_progress(Eval& ev) {
    const Profile& prof = ev.prof;
    ev.stab_names = prof.stability;
    if (ev.stab_names.size() == 1 && ev.stab_names[0] == "all") ev.stab_names.clear();
    if (!prof.stability.empty()) {
        auto sc = load_stability_config((ev.root / "configs/scenarios/stability.yaml").string());
        if (!sc) {
            std::fprintf(stderr, "holo eval: %s\n", sc.error().message.c_str());
            return 2;
        }
        ev.stab = std::move(sc).value();
        add_stability_jobs(ev.stability_context(), *ev.stab, ev.stab_names, ev.progress);
    }
    const double px4 = ev.view_px4();
    for (const auto& v : ev.variants)
        if (v.ideal_of < 0)
            for (size_t i = 0; i < prof.eval_frames.size(); ++i) {
                ev.progress.add_job("gt", px4 * prof.gt_spp * 2.0 * 1.5, 1.2e6);
                if (!prof.budget_stages.empty())
                    ev.progress.add_job("gt", px4 * prof.gt_spp * prof.budget_spp_factor * 2.0 * 1.5, 1.2e6);
            }
    for (const auto& v : ev.variants) {
        if (v.object != prof.objects.front() || v.ideal_of >= 0) continue;
        for (int spp : prof.mcpt_spp) ev.progress.add_job("pt", px4 * spp * 1.5 * prof.eval_frames.size(), 1.2e6);
    }
    if (ev.graph)
        for (size_t i = 0; i < ev.graph_jobs.size(); ++i) ev.progress.add_job("graph", ev.prof.frames, 2.0);
    return std::nullopt;
}

/// The error budget's noise floor of one frame (budget.hpp): the ground truth at spp_factor x
/// gt_spp with another seed, scored against the gt_spp one like a method's views.
/// The ground truth of frame f of variant v at spp samples per pixel and seed, cached in
/// work/gt/<exhibit>__<object>/<name> (log gt_<exhibit>__<object>_f<f><log_suffix>.log), timed as
/// the progress job `what`.
Result<GtFrame> variant_truth(Eval& ev, const Variant& v, int f, int spp, uint64_t seed, const std::string& name,
                              const std::string& log_suffix, const std::string& what) {
    ev.progress.start("gt", ev.view_px4() * spp * 3.0, what);
    GtRequest rq;
    rq.exhibit = v.file;
    rq.frame = f;
    rq.spp = spp;
    rq.seed = seed;
    rq.threads = ev.cli.threads;
    auto gt = ensure_gt(ev.holo_scene, rq, ev.cli.work / "gt" / fmt::format("{}__{}", v.exhibit, v.object) / name,
                        ev.cli.work / "logs" / fmt::format("gt_{}__{}_f{}{}.log", v.exhibit, v.object, f, log_suffix));
    ev.progress.finish();
    return gt;
}

void run_noise_floor(Eval& ev, Variant& v, int f) {
    const Profile& prof = ev.prof;
    auto hi = variant_truth(ev, v, f, prof.gt_spp * prof.budget_spp_factor, 2,
                            fmt::format("f{:05d}_x{}_seed2", f, prof.budget_spp_factor), "_floor",
                            fmt::format("noise floor {} {} f{}", v.exhibit, v.object, f));
    if (!hi) {
        ev.fail(fmt::format("noise floor {} {} frame {}: {}", v.exhibit, v.object, f, hi.error().message));
        return;
    }
    ViewSet vs;
    vs.radiance = hi->radiance;
    vs.coverage = hi->coverage;
    auto e = score_views(vs, v.gt.at(f));
    if (!e) {
        ev.fail(fmt::format("noise floor {} {} frame {}: {}", v.exhibit, v.object, f, e.error().message));
        return;
    }
    RegionError& acc = ev.rep.budget_floor[{v.exhibit, v.object}];
    const RegionError parts[] = {acc, *e};
    acc = pool(parts);
}

/// The path-traced ground truth of every scored frame (cached by `holo scene gt`).
void run_ground_truth(Eval& ev) {
    const Profile& prof = ev.prof;
    for (auto& v : ev.variants) {
        if (v.ideal_of >= 0) {  // the sensor only changes the cameras: the same ground truth
            v.gt = ev.variants[size_t(v.ideal_of)].gt;
            continue;
        }
        for (int f : prof.eval_frames) {
            auto gt = variant_truth(ev, v, f, prof.gt_spp, 1, fmt::format("f{:05d}", f), "",
                                    fmt::format("gt {} {} f{}", v.exhibit, v.object, f));
            if (!gt) {
                ev.fail(fmt::format("ground truth {} {} frame {}: {}", v.exhibit, v.object, f, gt.error().message));
                continue;
            }
            v.gt[f] = std::move(gt).value();
            if (!prof.budget_stages.empty()) run_noise_floor(ev, v, f);
            size_t region = 0;
            for (const auto& r : v.gt[f].region) region += size_t(cv::countNonZero(r));
            ev.rep.gt_region_px[{v.exhibit, v.object, f}] = region;
        }
    }
}

/// MCPT over spp: the ground-truth path tracer itself at low spp with another seed (the same full
/// scene geometry, CPU, 5 bounces), timed here, scored against the high-spp reference.
void run_mcpt_sweep(Eval& ev) {
    const Profile& prof = ev.prof;
    for (auto& v : ev.variants) {
        if (v.object != prof.objects.front() || v.gt.empty() || v.ideal_of >= 0) continue;
        auto ex = scene::load_exhibit(v.file);
        if (!ex) {
            ev.fail(fmt::format("{}: {}", v.file.string(), ex.error().message));
            continue;
        }
        auto rs = scene::RayScene::build(*ex, {});
        if (!rs) {
            ev.fail(fmt::format("{}: {}", v.file.string(), rs.error().message));
            continue;
        }
        for (int spp : prof.mcpt_spp) {
            ev.progress.start("pt", ev.view_px4() * spp * 1.5 * prof.eval_frames.size(),
                              fmt::format("pt {} spp {}", v.exhibit, spp));
            std::vector<RegionError> parts;
            std::vector<double> frame_ms;
            for (const auto& [f, gt] : v.gt) {
                (*rs)->set_time(ex->timeline.frame_time(f));
                pathtracer::Options opt;
                opt.spp = spp;
                opt.pass_spp = spp;
                opt.seed = 1000003u + uint64_t(spp);  // independent of the reference's seed 1
                opt.threads = ev.cli.threads;
                ViewSet vs;
                double ms = 0.0;
                for (int k = 0; k < 4; ++k) {
                    auto img = pathtracer::render_view(**rs, ex->view_info(k), opt);
                    ms += img.seconds * 1000.0;
                    vs.radiance[size_t(k)] = img.radiance;
                    vs.coverage[size_t(k)] = img.coverage;
                }
                frame_ms.push_back(ms);
                if (auto e = score_views(vs, gt)) parts.push_back(*e);
            }
            ev.progress.finish();
            RunResult r;
            r.exhibit = v.exhibit;
            r.object = v.object;
            r.method = "pt";
            r.knob = "spp";
            r.value = std::to_string(spp);
            r.frame = timing_stats(frame_ms);
            r.error = pool(parts);
            if (r.error.pixels == 0)
                ev.fail(fmt::format("pt {} spp {}: the ground truth has no dynamic region pixel", v.exhibit, spp));
            ev.rep.runs.push_back(r);
        }
    }
}

/// The lockstep graph run of one job: the launch file's arguments with the variant, the method's
/// arguments and the swept knob; the frames to collect and the CPU-time window.
GraphRun graph_run_of(Eval& ev, const GraphJob& job, int run_id) {
    const Variant& v = ev.variants[job.variant];
    const GraphConfig& gc = ev.cfg.graph;
    GraphRun run = base_graph_run(ev.holo_launch, ev.launch_file, gc);
    const int frames = job.frame >= 0 ? job.frame - ev.prof.start_frame + 1 : ev.prof.frames;
    const auto vars = graph_arg_values(v.file, frames, ev.prof.start_frame, gc, ev.prof.view_size);
    std::string knob_arg;
    if (job.knob != "base" && job.knob != "sensor" && job.knob != "truth") knob_arg = substitute(gc.knob_args.at(job.knob), {{"value", job.value}});
    // A knob's template may set several launch arguments, separated by spaces.
    const std::vector<std::string> knob_args = strings::split(knob_arg, ' ');
    for (const auto& a : gc.args) {
        std::string s = substitute(a, vars);
        if (std::any_of(knob_args.begin(), knob_args.end(), [&](const std::string& k) {
                const size_t eq = k.find(":=");
                return eq != std::string::npos && s.rfind(k.substr(0, eq + 2), 0) == 0;
            }))
            continue;  // the sweep overrides it
        run.args.push_back(s);
    }
    for (const auto& a : gc.method_args.at(job.method)) run.args.push_back(substitute(a, vars));
    for (const auto& k : knob_args) run.args.push_back(k);
    if (job.knob == "truth") {  // budget.hpp: the stages' `truth` parameters, on the scored frames only
        std::string stages = job.value;
        std::replace(stages.begin(), stages.end(), '+', ',');
        run.args.push_back("truth:=" + stages);
        run.args.push_back(fmt::format("truth_spp:={}", ev.prof.budget_spp_factor * ev.prof.gt_spp));
        run.args.push_back(job.frame >= 0 ? fmt::format("truth_frames:={}", job.frame)
                                          : fmt::format("truth_frames:={}", fmt::join(ev.prof.eval_frames, ",")));
    }
    run.prefix = fmt::format("ev{}_{}", ::getpid(), run_id);
    for (int f : ev.prof.eval_frames)
        if (job.frame < 0 || f == job.frame) run.wanted.insert(ev.seq_of(f));
    run.last_seq = ev.seq_of(job.frame >= 0 ? job.frame
                                            : *std::max_element(ev.prof.eval_frames.begin(), ev.prof.eval_frames.end()));
    // CPU-time window: from the third played frame (start-up and the first frames' warm-up left
    // out) to the last scored one.
    run.cpu_from_seq = std::min(run.last_seq - 1, ev.seq_of(ev.prof.start_frame + 2));
    run.log = ev.cli.work / "logs" / fmt::format("graph_{}.log", run.prefix);
    run.on_frame = [&ev](uint64_t seq) {
        ev.progress.update(double(seq + 1) / (ev.prof.frames + ev.cfg.graph.background_frames));
    };
    return run;
}

/// Scores a finished graph run's views against the ground truth and reads its timings.
RunResult score_graph_run(Eval& ev, const GraphJob& job, const GraphResult& g) {
    const Variant& v = ev.variants[job.variant];
    const GraphConfig& gc = ev.cfg.graph;
    RunResult r;
    r.exhibit = v.exhibit;
    r.object = v.object;
    r.method = job.method;
    r.knob = job.knob;
    r.value = job.value;
    std::vector<RegionError> parts;
    for (const auto& [f, gt] : v.gt) {
        if (job.frame >= 0 && f != job.frame) continue;
        auto it = g.views.find(ev.seq_of(f));
        if (it == g.views.end()) {
            ev.rep.failures.push_back(fmt::format("graph {} {} {}: frame {} never delivered", v.exhibit, v.object, job.method, f));
            continue;
        }
        auto e = score_views(it->second, gt);
        if (!e) {
            ev.rep.failures.push_back(fmt::format("graph {} {} {}: {}", v.exhibit, v.object, job.method, e.error().message));
            continue;
        }
        parts.push_back(*e);
        r.per_frame.push_back({f, *e});
        if (job.knob == "base") {
            // Every view of the base runs: the display PNG (for the README) and the linear
            // radiance as EXR beside it (for scoring with other tools).
            for (size_t k = 0; k < 4; ++k) {
                const fs::path stem =
                    ev.cli.out / "images" / fmt::format("{}_{}_{}_f{}_view{}", v.exhibit, v.object, job.method, f, k);
                const cv::Mat& radiance = it->second.radiance[k];
                (void)write_png(fs::path(stem).concat(".png"), to_8bit(to_display(radiance)));
                (void)write_exr_rgb(fs::path(stem).concat(".exr"), radiance);
            }
        }
    }
    r.error = pool(parts);
    if (r.error.pixels == 0)
        ev.fail(fmt::format("graph {} {} {} {}={}: no pixel of the dynamic region scored", v.exhibit, v.object,
                            job.method, job.knob, job.value));
    r.frame = tracer_time(g, gc.tracer_node);
    if (r.frame.count == 0)
        ev.fail(fmt::format("graph {} {} {}: no NodeTiming from {}", v.exhibit, v.object, job.method, gc.tracer_node));
    if (gc.table3.count(job.method)) r.steps = paper_steps(g, gc.table3.at(job.method));
    r.tracer_steps = tracer_steps(g, gc.tracer_node);
    if (g.cpu_frames > 0) {
        for (const auto& [group, patterns] : gc.cpu_groups) {
            double ms = 0.0;
            bool any = false;
            for (const auto& [topic, cpu] : g.cpu_ms)
                for (const auto& pat : patterns)
                    if (glob_match(pat, topic)) ms += cpu, any = true;
            r.cpu_group_order.push_back(group);
            r.cpu_ms_per_frame[group] = any ? ms / double(g.cpu_frames) : std::nan("");
        }
    }
    r.views_missed = g.views_missed;
    r.gate_timeouts = g.gate_timeouts;
    double sum = 0.0;
    int n = 0;
    for (int f : ev.prof.eval_frames)
        if (auto it = g.cloud_points.find(ev.seq_of(f)); it != g.cloud_points.end()) sum += it->second, ++n;
    r.fg_points = n ? sum / n : std::nan("");
    r.frames_delivered = g.delivered.size();
    if (g.publish_ns.size() > 1)
        r.pipeline_fps = double(g.publish_ns.size() - 1) * 1e9 / double(g.publish_ns.back() - g.publish_ns.front());
    return r;
}

/// Every planned graph run, one after the other (each uses both cores).
void run_graph_jobs(Eval& ev) {
    int run_id = 0;
    for (const auto& job : ev.graph_jobs) {
        if (stop_requested()) {
            ev.fail("stopped by a signal before the remaining graph runs");
            break;
        }
        const Variant& v = ev.variants[job.variant];
        const int frames = job.frame >= 0 ? job.frame - ev.prof.start_frame + 1 : ev.prof.frames;
        ev.progress.start("graph", ev.prof.frames,
                          fmt::format("graph {} {} {} {}={}{}", v.exhibit, v.object, job.method, job.knob, job.value,
                                      job.frame >= 0 ? fmt::format(" f{}", job.frame) : ""));
        if (auto pf = prefill_camera_cache(ev.holo_scene, v.file, ev.prof.start_frame, frames,
                                           ev.cli.work / "logs" / fmt::format("cameras_{}__{}.log", v.exhibit, v.object));
            !pf) {
            // Not fatal: the drivers then render their frames themselves (slower start, the camera
            // gate still keeps them in step).
            const std::string note = fmt::format("camera frames of {} {} not pre-rendered: {}", v.exhibit, v.object,
                                                 pf.error().message.substr(0, pf.error().message.find('\n')));
            auto& blocked = ev.rep.blocked;
            if (std::find(blocked.begin(), blocked.end(), note) == blocked.end()) blocked.push_back(note);
        }
        auto g = run_graph(graph_run_of(ev, job, run_id++));
        ev.progress.finish();
        if (!g) {
            ev.fail(fmt::format("graph {} {} {} {}={}: {}", v.exhibit, v.object, job.method, job.knob, job.value,
                                g.error().message));
            continue;
        }
        RunResult r = score_graph_run(ev, job, *g);
        auto same = std::find_if(ev.rep.runs.begin(), ev.rep.runs.end(), [&](const RunResult& x) {
            return job.frame >= 0 && x.exhibit == r.exhibit && x.object == r.object && x.method == r.method &&
                   x.knob == r.knob && x.value == r.value;
        });
        if (same == ev.rep.runs.end()) {
            ev.rep.runs.push_back(std::move(r));
        } else {  // another frame of a job split by frame: one pooled error
            const RegionError parts[] = {same->error, r.error};
            same->error = pool(parts);
            same->frames_delivered += r.frames_delivered;
            same->per_frame.insert(same->per_frame.end(), r.per_frame.begin(), r.per_frame.end());
        }
    }
}

/// The profile's pass criterion: ours keeps its lead over IBL in the dynamic region.
void check_lead(Eval& ev) {
    if (ev.prof.ours_over_ibl_max <= 0.0) return;
    for (const auto& v : ev.variants) {
        if (v.ideal_of >= 0) continue;
        const RunResult *ours = nullptr, *ibl = nullptr;
        for (const auto& x : ev.rep.runs)
            if (x.exhibit == v.exhibit && x.object == v.object && x.knob == "base") {
                if (x.method == "ours") ours = &x;
                if (x.method == "ibl") ibl = &x;
            }
        Criterion c;
        c.what = fmt::format("{}/{}: ours' MSE < {:.2f} x IBL's in the dynamic region", v.exhibit, v.object,
                             ev.prof.ours_over_ibl_max);
        if (!ours || !ibl || ours->error.pixels == 0 || ibl->error.pixels == 0) {
            c.detail = "not measured (a run of ours or ibl failed or was not planned)";
        } else {
            c.holds = ours->error.mse < ev.prof.ours_over_ibl_max * ibl->error.mse;
            c.detail = fmt::format("ours {:.5f}, ibl {:.5f}: ours/ibl = {:.3f}", ours->error.mse, ibl->error.mse,
                                   ours->error.mse / ibl->error.mse);
        }
        if (!c.holds) {
            ev.fail("criterion: " + c.what + ": " + c.detail);
            ++ev.lead_failures;
        }
        ev.rep.criteria.push_back(c);
    }
}

/// The error budget's criterion: every stage swapped lands at the ground truth's noise floor.
void check_budget(Eval& ev) {
    for (Criterion& c : budget_criteria(ev.rep)) {
        if (!c.holds) ev.fail("criterion: " + c.what + ": " + c.detail);
        ev.rep.criteria.push_back(std::move(c));
    }
}

/// The profile's stability scenarios (docs/results/stability.md for a full run).
void run_profile_stability(Eval& ev) {
    if (!ev.stab) return;
    std::vector<std::string> sfail;
    if (auto r = run_stability(ev.stability_context(), *ev.stab, ev.stab_names, ev.progress, sfail,
                               &ev.rep.stability_verdicts);
        !r)
        ev.fail("stability: " + r.error().message);
    for (auto& f : sfail) ev.fail(std::move(f));
}

/// Writes the report and the charts, prints the summary, and returns the exit code.
int finish(Eval& ev) {
    ev.rep.provenance.wall_s = ev.progress.elapsed_s();
    ev.rep.provenance.load_end = load_average();
    if (auto w = write_report(ev.rep); !w) {
        std::fprintf(stderr, "holo eval: %s\n", w.error().message.c_str());
        return 1;
    }
    // Charts: the plotting script beside the sources (Debian's matplotlib).
    const fs::path plot = ev.root / "scripts/eval/plot_results.py";
    auto pr = run({"/usr/bin/python3", plot.string(), "--in", ev.cli.out.string(), "--out", ev.cli.out.string()},
                  ev.cli.work / "logs" / "plot.log", std::chrono::minutes(5));
    if (!pr) ev.fail("charts: " + pr.error().message);
    std::fprintf(stderr, "holo eval: %zu runs scored, %d failure(s); results in %s (%s)\n", ev.rep.runs.size(),
                 ev.failures, ev.cli.out.c_str(), format_duration(ev.progress.elapsed_s()).c_str());
    for (const auto& f : ev.rep.failures) std::fprintf(stderr, "  FAILED %s\n", f.c_str());
    for (const auto& b : ev.rep.blocked) std::fprintf(stderr, "  SKIPPED %s\n", b.c_str());
    if (ev.failures && ev.failures == ev.lead_failures) {
        std::fprintf(stderr, "holo eval: ours lost its lead over IBL (exit 3); everything else ran and held\n");
        return 3;
    }
    return ev.failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    install_stop_handlers();
    Eval ev;
    if (auto code = parse_cli(argc, argv, ev.cli)) return *code;
    if (auto code = configure(ev, argc, argv)) return *code;
    if (ev.cli.stability) return run_stability_only(ev);
    if (!ev.cli.export_front.empty()) return run_export_front(ev);
    if (auto r = plan_variants(ev); !r) {
        std::fprintf(stderr, "holo eval: %s\n", r.error().message.c_str());
        return 2;
    }
    plan_graph_jobs(ev);
    if (auto code = plan_progress(ev)) return *code;
    run_ground_truth(ev);
    run_mcpt_sweep(ev);
    if (ev.graph) run_graph_jobs(ev);
    check_lead(ev);
    check_budget(ev);
    run_profile_stability(ev);
    return finish(ev);
}
