#include "shared/eval/stability.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <numeric>

#include <fmt/format.h>
#include <unistd.h>

#include "shared/eval/graph_runner.hpp"
#include "shared/eval/ground_truth.hpp"
#include "shared/eval/io.hpp"
#include "shared/eval/metrics.hpp"
#include "shared/eval/logged_run.hpp"
#include "shared/eval/variants.hpp"
#include "shared/params/params.hpp"
#include "shared/ring/ring.hpp"

namespace holo::eval {
namespace fs = std::filesystem;
namespace {

double mean_over(const std::vector<double>& s, int from, int to) {
    double sum = 0.0;
    int n = 0;
    for (int i = std::max(0, from); i < std::min<int>(to, int(s.size())); ++i)
        if (std::isfinite(s[size_t(i)])) sum += s[size_t(i)], ++n;
    return n ? sum / n : std::nan("");
}

const std::vector<double>* get(const std::map<std::string, std::vector<double>>& m, const std::string& k) {
    auto it = m.find(k);
    return it == m.end() ? nullptr : &it->second;
}

int signal_number(const std::string& s) {
    if (s == "KILL") return SIGKILL;
    if (s == "STOP") return SIGSTOP;
    if (s == "TERM") return SIGTERM;
    return 0;
}

}  // namespace

Result<StabilityConfig> load_stability_config(const std::string& path) {
    auto p = Params::from_file(path);
    if (!p) return p.error();
    StabilityConfig c;
    Params d = p->sub("defaults");
    c.view_size = d.get<int>("view_size", c.view_size, Range<int>{8, 1024});
    c.gt_spp = d.get<int>("gt_spp", c.gt_spp, Range<int>{1, 1 << 20});
    c.methods = d.get_list<std::string>("methods", {"ours", "ibl"});
    std::vector<int> cam = d.get_list<int>("camera_size", {}, std::nullopt, Range<int>{16, 4096});
    if (cam.size() == 2) c.camera_width = cam[0], c.camera_height = cam[1];
    Params sc = p->sub("scenarios");
    for (const auto& name : sc.keys()) {
        Params s = sc.sub(name);
        Scenario x;
        x.name = name;
        x.exhibit = s.get<std::string>("exhibit", name);
        x.holds = s.get<std::string>("holds", "");
        x.frames = s.get<int>("frames", x.frames, Range<int>{2, 10000});
        x.event_frame = s.get<int>("event_frame", -1, Range<int>{-1, 10000});
        auto read_check = [&](Params ck) {
            ScenarioCheck c;
            c.kind = ck.get_choice("kind", "settles", {"better_than", "settles", "no_spikes", "continues", "bounded_by"});
            c.method = ck.get<std::string>("method", "ours");
            c.other = ck.get<std::string>("other", "ibl");
            c.reference = ck.get_choice("reference", "before", {"before", "other_late"});
            c.metric = ck.get_choice("metric", "whole", {"whole", "region"});
            c.from = ck.get<int>("from", 0, Range<int>{0, 10000});
            c.to = ck.get<int>("to", x.frames, Range<int>{0, 10000});
            c.within = ck.get<int>("within", 10, Range<int>{1, 10000});
            c.factor = ck.get<double>("factor", 1.0, Range<double>{0.0, 1000.0});
            c.min_delivered = ck.get<double>("min_delivered", 0.9, Range<double>{0.0, 1.0});
            return c;
        };
        x.check = read_check(s.sub("check"));
        for (auto& a : s.sub_list("also")) x.also.push_back(read_check(a));
        Params a = s.sub("action");
        x.action.at = a.get<int>("at", -1, Range<int>{-1, 10000});
        x.action.topic = a.get<std::string>("topic", "");
        x.action.signal = a.get_choice("signal", "KILL", {"KILL", "STOP", "TERM"});
        x.methods = s.get_list<std::string>("methods", {});
        c.scenarios.push_back(x);
    }
    return p->result(std::move(c));
}

CheckResult evaluate_check(const ScenarioCheck& c, const std::map<std::string, std::vector<double>>& series) {
    CheckResult r;
    // The dynamic-region series are stored under "<method>@region".
    const std::string suffix = c.metric == "region" ? "@region" : "";
    const std::string where = c.metric == "region" ? " (dynamic region)" : "";
    const auto* m = get(series, c.method + suffix);
    if (!m) {
        r.detail = fmt::format("no series for {}{}", c.method, where);
        return r;
    }
    const int n = int(m->size());
    if (c.kind == "better_than") {
        const auto* o = get(series, c.other + suffix);
        if (!o) {
            r.detail = fmt::format("no series for {}{}", c.other, where);
            return r;
        }
        double a = mean_over(*m, c.from, c.to), b = mean_over(*o, c.from, c.to);
        r.holds = std::isfinite(a) && std::isfinite(b) && a < b;
        r.detail = fmt::format("mean over frames {}-{}{}: {} {:.5f}, {} {:.5f}", c.from, c.to - 1, where, c.method, a,
                               c.other, b);
    } else if (c.kind == "settles") {
        double ref;
        if (c.reference == "before") {
            ref = mean_over(*m, 0, c.from);
        } else {
            const auto* o = get(series, c.other + suffix);
            ref = o ? mean_over(*o, n - 15, n) : std::nan("");
        }
        double threshold = c.factor * ref;
        auto after = frames_until_settled(*m, size_t(c.from), threshold, 3);
        r.holds = std::isfinite(ref) && after && int(*after) <= c.within;
        r.detail = fmt::format("reference {:.5f} ({}), threshold {:.5f}; settled {} frames after {} (allowed {})", ref,
                               c.reference, threshold, after ? std::to_string(*after) : std::string("never"), c.from,
                               c.within);
    } else if (c.kind == "no_spikes") {
        std::vector<double> v;
        for (double x : *m)
            if (std::isfinite(x)) v.push_back(x);
        if (v.empty()) {
            r.detail = "no finite frame";
            return r;
        }
        std::vector<double> sorted = v;
        std::sort(sorted.begin(), sorted.end());
        const size_t h = sorted.size() / 2;
        double median = sorted.size() % 2 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
        double worst = *std::max_element(v.begin(), v.end());
        r.holds = worst <= c.factor * median;
        r.detail = fmt::format("median {:.5f}, max {:.5f} ({:.2f}x, allowed {:.2f}x)", median, worst,
                               median > 0 ? worst / median : std::nan(""), c.factor);
    } else if (c.kind == "bounded_by") {
        const auto* o = get(series, c.other + suffix);
        if (!o) {
            r.detail = fmt::format("no series for {}{}", c.other, where);
            return r;
        }
        double worst = 0.0;
        int worst_at = -1, compared = 0;
        for (int i = std::max(0, c.from); i < std::min({c.to, n, int(o->size())}); ++i) {
            double a = (*m)[size_t(i)], b = (*o)[size_t(i)];
            if (!std::isfinite(a) || !std::isfinite(b) || b <= 0) continue;
            ++compared;
            if (a / b > worst) worst = a / b, worst_at = i;
        }
        r.holds = compared > 0 && worst <= c.factor;
        r.detail = fmt::format("frames {}-{}: worst {} / {} = {:.2f} at frame {} (allowed {:.2f}x, {} frames compared)",
                               c.from, c.to - 1, c.method, c.other, worst, worst_at, c.factor, compared);
    } else if (c.kind == "continues") {
        int delivered = 0, total = 0;
        for (int i = c.from; i < n; ++i, ++total) delivered += std::isfinite((*m)[size_t(i)]);
        double frac = total ? double(delivered) / total : 0.0;
        double before = mean_over(*m, 0, c.from), after = mean_over(*m, c.from, n);
        r.holds = frac >= c.min_delivered && std::isfinite(after) && after <= c.factor * before;
        r.detail = fmt::format("{} of {} frames after {} delivered ({:.0f}%, need {:.0f}%); mean error before {:.5f}, "
                               "after {:.5f} (allowed {:.2f}x)", delivered, total, c.from, 100 * frac,
                               100 * c.min_delivered, before, after, c.factor);
    }
    return r;
}

namespace {

std::vector<const Scenario*> selected(const StabilityConfig& cfg, const std::vector<std::string>& only) {
    std::vector<const Scenario*> todo;
    for (const auto& s : cfg.scenarios)
        if (only.empty() || std::find(only.begin(), only.end(), s.name) != only.end()) todo.push_back(&s);
    return todo;
}

}  // namespace

void add_stability_jobs(const StabilityContext& ctx, const StabilityConfig& cfg,
                        const std::vector<std::string>& only, Progress& progress) {
    const double px4 = 4.0 * cfg.view_size * cfg.view_size;
    for (const auto* s : selected(cfg, only)) {
        progress.add_job("gt", px4 * cfg.gt_spp * 3.0 * s->frames, 1.2e6);
        if (ctx.graph_available)
            for (size_t m = 0; m < (s->methods.empty() ? cfg.methods : s->methods).size(); ++m)
                progress.add_job("graph", s->frames, 2.0);
    }
}

namespace {

// The scenario's exhibit at the evaluation's view (and camera) size, written under ctx.work.
Result<fs::path> write_scenario_variant(const StabilityContext& ctx, const StabilityConfig& cfg, const Scenario& s) {
    fs::path exhibit = ctx.root / "configs/scenarios" / (s.exhibit + ".yaml");
    if (!fs::exists(exhibit)) exhibit = ctx.root / "configs/exhibits" / (s.exhibit + ".yaml");
    const fs::path variant = ctx.work / "exhibits" / ("stability_" + s.name + ".yaml");
    VariantSpec spec;
    spec.exhibit = exhibit;
    spec.overrides = {{"views.width", std::to_string(cfg.view_size)}, {"views.height", std::to_string(cfg.view_size)}};
    if (cfg.camera_width > 0) {
        spec.overrides["cameras.width"] = std::to_string(cfg.camera_width);
        spec.overrides["cameras.height"] = std::to_string(cfg.camera_height);
    }
    if (auto w = write_variant(spec, variant); !w) return w.error();
    return variant;
}

// The ground truth of every frame of the scenario; nullopt, with the failure noted, when a frame's
// cannot be had.
std::optional<std::vector<GtFrame>> scenario_truth(const StabilityContext& ctx, const StabilityConfig& cfg,
                                                   const Scenario& s, const fs::path& variant, Progress& progress,
                                                   std::vector<std::string>& failures) {
    const double px4 = 4.0 * cfg.view_size * cfg.view_size;
    std::vector<GtFrame> gt(size_t(s.frames));
    progress.start("gt", px4 * cfg.gt_spp * 3.0 * s.frames, fmt::format("gt {} ({} frames)", s.name, s.frames));
    for (int f = 0; f < s.frames; ++f) {
        GtRequest rq;
        rq.exhibit = variant;
        rq.frame = f;
        rq.spp = cfg.gt_spp;
        rq.threads = ctx.threads;
        auto g = ensure_gt(ctx.holo_scene, rq, ctx.work / "gt" / ("stability_" + s.name) / fmt::format("f{:05d}", f),
                           ctx.work / "logs" / fmt::format("gt_stability_{}.log", s.name));
        if (!g) {
            failures.push_back(fmt::format("stability {}: ground truth frame {}: {}", s.name, f, g.error().message));
            progress.finish();
            return std::nullopt;
        }
        gt[size_t(f)] = std::move(g).value();
        progress.update(double(f + 1) / s.frames);
    }
    progress.finish();
    return gt;
}

// The lockstep run of one method over the scenario's frames (frame f is seq bg + f).
GraphRun scenario_run(const StabilityContext& ctx, const StabilityConfig& cfg, const Scenario& s,
                      const fs::path& variant, const std::string& method, Progress& progress) {
    GraphRun run = base_graph_run(ctx.holo_launch, ctx.root / ctx.graph.launch, ctx.graph);
    const auto vars = graph_arg_values(variant, s.frames, 0, ctx.graph, cfg.view_size);
    for (const auto& a : ctx.graph.args) run.args.push_back(substitute(a, vars));
    if (ctx.graph.method_args.count(method))
        for (const auto& a : ctx.graph.method_args.at(method)) run.args.push_back(substitute(a, vars));
    run.prefix = fmt::format("st{}_{}_{}", ::getpid(), s.name, method);
    const uint64_t bg = uint64_t(ctx.graph.background_frames);
    for (int f = 0; f < s.frames; ++f) run.wanted.insert(bg + uint64_t(f));
    run.last_seq = bg + uint64_t(s.frames - 1);
    run.log = ctx.work / "logs" / fmt::format("graph_{}.log", run.prefix);
    const int frames = s.frames;
    run.on_frame = [&progress, bg, frames](uint64_t seq) {
        progress.update(double(seq + 1 - std::min(seq + 1, bg)) / frames);
    };
    return run;
}

// The scenario's action (a signal to the writer of a topic at a frame), armed on a run's hooks;
// `acted` and `note` say what was done and must outlive the run.
struct ScenarioActionState {
    pid_t acted = 0;
    std::string note;
};

void arm_action(GraphRun& run, const Scenario& s, uint64_t bg, ScenarioActionState& a) {
    if (s.action.at < 0) return;
    run.on_frame_action = [&s, bg, &a](uint64_t seq, const std::string& prefix) {
        if (a.acted || seq < bg + uint64_t(s.action.at)) return;
        auto st = ring::topic_stats(prefix, s.action.topic);
        if (!st || st->writer_pid <= 0) {
            a.note = fmt::format("no writer on {} at frame {}", s.action.topic, seq - bg);
            a.acted = -1;
            return;
        }
        a.acted = st->writer_pid;  // a node this run's launcher started
        ::kill(a.acted, signal_number(s.action.signal));
        a.note = fmt::format("SIG{} to pid {} (writer of {}) at frame {}", s.action.signal, a.acted, s.action.topic,
                             seq - bg);
    };
    run.before_stop = [&s, &a](const std::string&) {
        if (a.acted > 0 && s.action.signal == "STOP") ::kill(a.acted, SIGCONT);
    };
}

// Per frame of a run: the error over the whole object, over the frame's dynamic region (Table
// 1's; NaN in frames without one) and the foreground points the merger produced (the cloud ring,
// read live: a frame the reader missed is NaN).
struct FrameSeries {
    std::vector<double> error, region_error, points;
};

FrameSeries frame_series(const GraphResult& g, const std::vector<GtFrame>& gt, int frames, uint64_t bg) {
    FrameSeries out;
    out.error.assign(size_t(frames), std::nan(""));
    out.region_error = out.points = out.error;
    for (int f = 0; f < frames; ++f) {
        if (auto it = g.cloud_points.find(bg + uint64_t(f)); it != g.cloud_points.end())
            out.points[size_t(f)] = it->second;
        auto it = g.views.find(bg + uint64_t(f));
        if (it == g.views.end()) continue;
        std::vector<RegionError> parts, region_parts;
        for (size_t k = 0; k < 4; ++k)
            if (it->second.radiance[k].size() == gt[size_t(f)].radiance[k].size()) {
                cv::Mat shown = to_display(it->second.radiance[k]), truth = to_display(gt[size_t(f)].radiance[k]);
                parts.push_back(mse_in_region(shown, truth, gt[size_t(f)].coverage[k]));
                region_parts.push_back(mse_in_region(shown, truth, gt[size_t(f)].region[k]));
            }
        if (parts.size() == 4) out.error[size_t(f)] = pool(parts).mse;
        if (region_parts.size() == 4) {
            RegionError r = pool(region_parts);
            if (r.pixels > 0) out.region_error[size_t(f)] = r.mse;
        }
    }
    return out;
}

std::string run_note(const Scenario& s, const GraphResult& g, const FrameSeries& fs_, const std::string& action_note) {
    std::string points_note;
    if (s.event_frame > 0)
        points_note = fmt::format("; foreground points per frame {:.0f} before frame {}, {:.0f} from it on",
                                  mean_over(fs_.points, 0, s.event_frame), s.event_frame,
                                  mean_over(fs_.points, s.event_frame, s.frames));
    else
        points_note = fmt::format("; foreground points per frame {:.0f}", mean_over(fs_.points, 0, s.frames));
    return fmt::format("{} frames delivered, {} skipped by the lockstep reader{}{}", g.delivered.size(), g.views_missed,
                       action_note.empty() ? "" : "; " + action_note, points_note);
}

// The scenario's check and its further checks over the methods' series.
CheckResult scenario_verdict(const Scenario& s, const std::map<std::string, std::vector<double>>& series) {
    CheckResult cr = evaluate_check(s.check, series);
    for (const auto& extra : s.also) {
        CheckResult e = evaluate_check(extra, series);
        cr.holds = cr.holds && e.holds;
        cr.detail += "; and " + e.detail + (e.holds ? "" : " (fails)");
    }
    return cr;
}

// One scenario: ground truth, each method's run, the verdict; its row of the table.
Result<void> run_scenario(const StabilityContext& ctx, const StabilityConfig& cfg, const Scenario& s,
                          Progress& progress, CsvTable& csv, std::vector<std::vector<std::string>>& rows,
                          std::vector<std::string>& failures, std::vector<std::string>* verdicts) {
    auto variant = write_scenario_variant(ctx, cfg, s);
    if (!variant) return variant.error();
    const auto gt = scenario_truth(ctx, cfg, s, *variant, progress, failures);
    if (!gt) return {};
    if (!ctx.graph_available) {
        rows.push_back({s.name, s.holds, "not run", "graph not available"});
        return {};
    }
    if (auto pf = prefill_camera_cache(ctx.holo_scene, *variant, 0, s.frames,
                                       ctx.work / "logs" / fmt::format("cameras_stability_{}.log", s.name));
        !pf) {
        // Not fatal: the drivers render their frames themselves (the camera gate keeps them in step).
    }
    const uint64_t bg = uint64_t(ctx.graph.background_frames);
    std::map<std::string, std::vector<double>> series;
    std::map<std::string, std::string> run_notes;
    for (const auto& method : s.methods.empty() ? cfg.methods : s.methods) {
        progress.start("graph", s.frames, fmt::format("stability {} {}", s.name, method));
        GraphRun run = scenario_run(ctx, cfg, s, *variant, method, progress);
        ScenarioActionState action;
        arm_action(run, s, bg, action);
        auto g = run_graph(run);
        progress.finish();
        if (!g) {
            failures.push_back(fmt::format("stability {} {}: {}", s.name, method, g.error().message));
            continue;
        }
        const FrameSeries fsr = frame_series(*g, *gt, s.frames, bg);
        for (int f = 0; f < s.frames; ++f)
            csv.add_row({s.name, method, std::to_string(f), num(fsr.error[size_t(f)], 6), std::to_string(s.event_frame),
                         num(fsr.points[size_t(f)], 8), num(fsr.region_error[size_t(f)], 6)});
        series[method] = fsr.error;
        series[method + "@region"] = fsr.region_error;
        run_notes[method] = run_note(s, *g, fsr, action.note);
    }
    const CheckResult cr = scenario_verdict(s, series);
    std::string notes;
    for (const auto& [m, n] : run_notes) notes += m + ": " + n + ". ";
    rows.push_back({s.name, s.holds, cr.holds ? "holds" : "DOES NOT HOLD", cr.detail + ". " + notes});
    if (!cr.holds) failures.push_back(fmt::format("stability {}: does not hold: {}", s.name, cr.detail));
    if (verdicts) verdicts->push_back(fmt::format("{}: {}: {}", s.name, cr.holds ? "holds" : "DOES NOT HOLD", cr.detail));
    return {};
}

}  // namespace

Result<void> run_stability(const StabilityContext& ctx, const StabilityConfig& cfg,
                           const std::vector<std::string>& only, Progress& progress,
                           std::vector<std::string>& failures, std::vector<std::string>* verdicts) {
    for (const auto& n : only)
        if (std::none_of(cfg.scenarios.begin(), cfg.scenarios.end(), [&](const Scenario& s) { return s.name == n; }))
            failures.push_back(fmt::format("stability: no scenario '{}' in configs/scenarios/stability.yaml", n));
    const double t0 = progress.elapsed_s();
    CsvTable csv({"scenario", "method", "frame", "error", "event_frame", "fg_points", "region_error"});
    std::string md = "# Stability scenarios\n\nGenerated by `holo eval` from "
                     "`configs/scenarios/stability.yaml`; do not edit (rerun instead). Error per frame = MSE "
                     "(display-encoded RGB) over every pixel the object covers in the four views, against "
                     "path-traced ground truth of that frame. Charts: `stability_<scenario>.png`.\n\n";
    if (ctx.provenance) md += provenance_markdown(*ctx.provenance) + "\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto* s : selected(cfg, only)) {
        if (stop_requested()) {
            failures.push_back("stopped by a signal");
            break;
        }
        if (auto r = run_scenario(ctx, cfg, *s, progress, csv, rows, failures, verdicts); !r) return r;
    }
    md += markdown_table({"scenario", "what holds means", "verdict", "numbers"}, rows);
    md += fmt::format("\nWall time of these scenarios: {} (ground truth from the cache where present).\n",
                      format_duration(progress.elapsed_s() - t0));
    if (std::none_of(cfg.scenarios.begin(), cfg.scenarios.end(), [](const Scenario& s) { return s.name == "exposure_jump"; }))
        md += "\nScenario not expressible yet: a sudden exposure change (the exhibit format has no camera "
              "exposure schedule).\n";
    if (auto w = write_text_file(ctx.out / "stability.csv", csv.str()); !w) return w;
    return write_text_file(ctx.out / "stability.md", md);
}

}  // namespace holo::eval
