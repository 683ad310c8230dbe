#include "shared/eval/report.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <unistd.h>

#include "shared/eval/budget.hpp"
#include "shared/eval/io.hpp"

namespace holo::eval {
namespace fs = std::filesystem;
namespace {

const RunResult* find(const Report& r, const std::string& e, const std::string& o, const std::string& m) {
    for (const auto& x : r.runs)
        if (x.exhibit == e && x.object == o && x.method == m && x.knob == "base") return &x;
    return nullptr;
}

std::string format_wall(double s) {
    int t = int(s + 0.5);
    return t >= 60 ? fmt::format("{} min {} s", t / 60, t % 60) : fmt::format("{} s", t);
}

std::string e2(double mse) { return std::isfinite(mse) ? fmt::format("{:.2f}", mse * 100.0) : "n/a"; }

std::vector<std::string> exhibits_of(const Report& r) {
    std::vector<std::string> out;
    for (const auto& x : r.runs)
        if (std::find(out.begin(), out.end(), x.exhibit) == out.end()) out.push_back(x.exhibit);
    return out;
}

std::string table1(const Report& r, CsvTable& csv) {
    std::vector<std::string> methods = {"ours", "ibl", "ssrt"};
    for (const auto& x : r.runs)
        if (x.knob == "base" && std::find(methods.begin(), methods.end(), x.method) == methods.end() && x.method != "pt")
            methods.push_back(x.method);
    std::vector<std::string> header = {"exhibit", "object"};
    for (const auto& m : methods) header.push_back(m);
    header.push_back("ours / ibl");
    header.push_back("region px");
    std::vector<std::vector<std::string>> rows;
    for (const auto& e : exhibits_of(r))
        for (const auto& o : r.profile.objects) {
            std::vector<std::string> row = {e, o};
            size_t px = 0;
            for (const auto& m : methods) {
                const RunResult* x = find(r, e, o, m);
                row.push_back(x && x->error.pixels ? e2(x->error.mse) : "not run");
                if (x) {
                    csv.add_row({e, o, m, num(x->error.mse, 6), std::to_string(x->error.pixels)});
                    px = std::max(px, x->error.pixels);
                }
            }
            const RunResult *a = find(r, e, o, "ours"), *b = find(r, e, o, "ibl");
            row.push_back(a && b && a->error.pixels && b->error.pixels && b->error.mse > 0
                              ? fmt::format("{:.2f}", a->error.mse / b->error.mse)
                              : "n/a");
            row.push_back(std::to_string(px));
            rows.push_back(row);
        }
    return "MSE (x 10^-2) of the four views in the dynamic foreground reflection region, display-"
           "encoded RGB in [0, 1], pooled over the scored frames; `ours / ibl` < 1 means ours is "
           "better:\n\n" + markdown_table(header, rows);
}

// Table 1 with the camera sensor model off (knob "sensor" = "off"), when the profile ran it.
std::string table1_ideal(const Report& r) {
    std::vector<std::string> methods;
    for (const auto& x : r.runs)
        if (x.knob == "sensor" && std::find(methods.begin(), methods.end(), x.method) == methods.end())
            methods.push_back(x.method);
    if (methods.empty()) return "";
    auto get = [&](const std::string& e, const std::string& o, const std::string& m) -> const RunResult* {
        for (const auto& x : r.runs)
            if (x.exhibit == e && x.object == o && x.method == m && x.knob == "sensor") return &x;
        return nullptr;
    };
    std::vector<std::string> header = {"exhibit", "object"};
    for (const auto& m : methods) header.push_back(m + " (sensor off)");
    header.push_back("ours / ibl (sensor off)");
    header.push_back("ours / ibl (sensor on)");
    std::vector<std::vector<std::string>> rows;
    for (const auto& e : exhibits_of(r)) {
        const std::string& o = r.profile.objects.front();
        std::vector<std::string> row = {e, o};
        bool any = false;
        for (const auto& m : methods) {
            const RunResult* x = get(e, o, m);
            any |= x != nullptr;
            row.push_back(x && x->error.pixels ? e2(x->error.mse) : "not run");
        }
        if (!any) continue;
        auto ratio = [](const RunResult* a, const RunResult* b) {
            return a && b && a->error.pixels && b->error.pixels && b->error.mse > 0
                       ? fmt::format("{:.2f}", a->error.mse / b->error.mse)
                       : std::string("n/a");
        };
        row.push_back(ratio(get(e, o, "ours"), get(e, o, "ibl")));
        row.push_back(ratio(find(r, e, o, "ours"), find(r, e, o, "ibl")));
        rows.push_back(row);
    }
    return "The same runs with the cameras' sensor model switched off (exact depth, noise-free "
           "colour; the background subtractor, depth filter and merger still run), MSE x 10^-2. "
           "The paper's synthetic Table 1 extracted its point cloud directly from noise-free frames.\n\n" +
           markdown_table(header, rows);
}

std::string table3(const Report& r) {
    std::vector<std::vector<std::string>> rows;
    const std::vector<std::string> steps = {"step1", "step2", "step3", "step4", "step5"};
    for (const auto& e : exhibits_of(r))
        for (const std::string m : {"ours", "ibl"}) {
            const RunResult* x = find(r, e, r.profile.objects.front(), m);
            if (!x) continue;
            std::vector<std::string> row = {e, m};
            double sum = 0.0;
            for (const auto& s : steps) {
                auto it = x->steps.find(s);
                bool have = it != x->steps.end() && std::isfinite(it->second);
                row.push_back(have ? fmt::format("{:.2f}", it->second) : "-");
                if (have) sum += it->second;
            }
            row.push_back(sum > 0 ? fmt::format("{:.1f}", 1000.0 / sum) : "n/a");
            row.push_back(x->pipeline_fps > 0 ? fmt::format("{:.1f}", x->pipeline_fps) : "n/a");
            rows.push_back(row);
        }
    if (rows.empty()) return "No graph run of ours or ibl: Table 3 not produced.\n";
    return "Per-step time (ms per frame, mean over the replay) and fps. `fps (sum)` = 1000 / sum of "
           "the steps (the paper's steps ran one after another); `fps (graph)` = frames the lockstep "
           "graph delivered per second (processes overlap, lockstep waits included).\n\n" +
           markdown_table({"exhibit", "method", "step 1", "step 2", "step 3", "step 4", "step 5",
                           "fps (sum)", "fps (graph)"}, rows);
}

std::string mcpt_table(const Report& r) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& e : exhibits_of(r)) {
        const std::string& o = r.profile.objects.front();
        const RunResult* ours = find(r, e, o, "ours");
        for (const std::string m : {"mcpt", "pt"}) {
            std::vector<TradeoffPoint> curve;
            for (const auto& x : r.runs)
                if (x.exhibit == e && x.object == o && x.method == m && (m == "pt" || x.knob == "spp") &&
                    x.frame.count > 0 && x.error.pixels > 0)
                    curve.push_back({x.frame.median_ms, x.error.mse});
            if (curve.empty()) continue;
            if (!ours) {
                rows.push_back({e, m, "ours not run", "", "", "", ""});
                continue;
            }
            const double ot = ours->frame.median_ms, oe = ours->error.mse;
            McptComparison c = compare_to_mcpt(ot, oe, curve);
            // The curve as compare_to_mcpt sees it: by time, error as a running minimum.
            std::sort(curve.begin(), curve.end(), [](auto& a, auto& b) { return a.time_ms < b.time_ms; });
            double t0 = curve.front().time_ms, t1 = curve.back().time_ms, e0 = curve.front().error, e1 = e0;
            for (const auto& p : curve) e1 = std::min(e1, p.error);
            std::string t_at, speed, e_at, ratio;
            if (c.mcpt_time_at_our_mse_ms) {
                t_at = fmt::format("{:.1f}", *c.mcpt_time_at_our_mse_ms);
                speed = fmt::format("{:.2f}", *c.speedup());
            } else if (oe >= e0) {  // MCPT's fastest point is already as good as ours
                t_at = fmt::format("<= {:.1f} (its fastest point is better)", t0);
                speed = fmt::format("<= {:.2f}", t0 / ot);
            } else if (oe < e1) {
                t_at = fmt::format("> {:.1f} (not reached in the sweep)", t1);
                speed = fmt::format("> {:.2f}", t1 / ot);
            } else {
                t_at = speed = "n/a";
            }
            if (c.mcpt_mse_at_our_time) {
                e_at = e2(*c.mcpt_mse_at_our_time);
                ratio = fmt::format("{:.2f}", *c.mse_ratio());
            } else if (ot < t0) {  // ours is faster than MCPT's cheapest point
                e_at = fmt::format(">= {} (ours is faster than its fastest point)", e2(e0));
                ratio = fmt::format(">= {:.2f}", e0 / oe);
            } else {
                e_at = fmt::format("<= {} (ours is slower than its slowest point)", e2(e1));
                ratio = fmt::format("<= {:.2f}", e1 / oe);
            }
            rows.push_back({e, m, fmt::format("{:.1f} ms / {}", ot, e2(oe)), t_at, speed, e_at, ratio});
        }
    }
    if (rows.empty()) return "No MCPT sweep: comparison not produced.\n";
    return "MCPT against ours (object " + r.profile.objects.front() +
           "). `pt` = the ground-truth path tracer at low spp (full scene geometry, 5 bounces, CPU, "
           "timed in holo eval); `mcpt` = the tracer node's one-bounce MCPT on the reconstructed "
           "foreground (through the graph). Times are medians per frame of the reflection step (the "
           "tracer node without its lockstep publish wait; for pt the four views), MSE x 10^-2. Log-log "
           "interpolation inside the sweep; outside it only the bound the sweep proves is given. "
           "`speed-up of ours` = MCPT's time at our MSE / our time (> 1: ours is faster at equal MSE); "
           "`MSE ratio` = MCPT's MSE at our time / our MSE (> 1: ours is more accurate at equal time).\n\n" +
           markdown_table({"exhibit", "mcpt kind", "ours (time / MSE)", "MCPT time at our MSE (ms)",
                           "speed-up of ours", "MCPT MSE at our time", "MSE ratio"}, rows);
}

// Table 3 from CPU time: per frame, what each group of processes spent (user + system), which
// does not depend on how many other jobs shared the machine, and the frame rate that leaves on
// the machine's cores if nothing else ran.
std::string table3_cpu(const Report& r) {
    std::vector<std::string> groups;
    for (const auto& x : r.runs)
        if (!x.cpu_group_order.empty()) {
            groups = x.cpu_group_order;
            break;
        }
    if (groups.empty()) return "";
    const long cores = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
    std::vector<std::vector<std::string>> rows;
    for (const auto& e : exhibits_of(r))
        for (const std::string m : {"ours", "ibl", "ssrt"}) {
            const RunResult* x = find(r, e, r.profile.objects.front(), m);
            if (!x || x->cpu_ms_per_frame.empty()) continue;
            std::vector<std::string> row = {e, m};
            double sum = 0.0;
            for (const auto& g : groups) {
                auto it = x->cpu_ms_per_frame.find(g);
                bool have = it != x->cpu_ms_per_frame.end() && std::isfinite(it->second);
                row.push_back(have ? fmt::format("{:.1f}", it->second) : "-");
                if (have) sum += it->second;
            }
            row.push_back(fmt::format("{:.1f}", sum));
            row.push_back(sum > 0 ? fmt::format("{:.1f}", 1000.0 * double(cores) / sum) : "n/a");
            rows.push_back(row);
        }
    if (rows.empty()) return "";
    std::vector<std::string> header = {"exhibit", "method"};
    for (const auto& g : groups) header.push_back(g);
    header.push_back("total");
    header.push_back(fmt::format("fps on {} cores", cores));
    return fmt::format("CPU time (user + system, ms per frame) of each group of node processes between the "
                       "third played frame and the last scored one, from /proc/<pid>/stat; `fps on {} cores` "
                       "= {} x 1000 / total, the rate these costs allow if the graph had the machine to "
                       "itself.\n\n", cores, cores) +
           markdown_table(header, rows);
}

}  // namespace

std::string provenance_markdown(const Provenance& p) {
    std::string dirty = p.dirty_list.empty()
                            ? "no file differed from it"
                            : "these files of the shared tree differed from it (work in progress, built too): " +
                                  p.dirty_list;
    std::string s = fmt::format("Command: `{}`. Source: commit `{}` ({}); {}. Started {}", p.command,
                                p.commit.empty() ? "unknown" : p.commit, p.commit_subject, dirty, p.started);
    if (p.wall_s > 0) s += fmt::format(", wall time {}", format_wall(p.wall_s));
    s += fmt::format(". Machine: {}, no GPU, shared with other sessions (load average {} at the start",
                     p.machine, p.load_start);
    if (!p.load_end.empty()) s += ", " + p.load_end + " at the end";
    s += ").\n";
    return s;
}

std::vector<bool> front_flags(const std::vector<const RunResult*>& runs) {
    // The front of the methods that work from the cameras' input (ours, ibl, ssrt, mcpt). `pt` is
    // the ground-truth renderer itself at fewer samples, with the true scene geometry: drawn as
    // the reference curve, not a competitor.
    std::vector<TradeoffPoint> pts;
    std::vector<size_t> index;
    for (size_t i = 0; i < runs.size(); ++i)
        if (runs[i]->method != "pt") {
            pts.push_back({runs[i]->frame.median_ms, runs[i]->error.mse});
            index.push_back(i);
        }
    std::vector<bool> flags(runs.size(), false);
    for (size_t i : pareto_front(pts)) flags[index[i]] = true;
    return flags;
}

Result<void> write_report(const Report& r) {
    CsvTable runs({"exhibit", "object", "method", "knob", "value", "mse", "region_px", "frame_ms_mean", "frame_ms_median",
                   "frame_ms_p95", "timed_frames", "delivered", "pipeline_fps", "views_missed", "gate_timeouts", "fg_points", "steps", "tracer_steps", "cpu_ms_per_frame",
                   "frame_mse", "frame_region_px", "frame_over_ibl"});
    for (const auto& x : r.runs) {
        // Per scored frame: MSE, dynamic-region pixels and ours-style ratio to IBL's base run of
        // the same case and frame ("f70=...;f75=..."), so the spread behind the pooled number shows.
        const RunResult* ibl = find(r, x.exhibit, x.object, "ibl");
        std::string fmse, fpx, fratio;
        for (const auto& [f, e] : x.per_frame) {
            const char* sep = fmse.empty() ? "" : ";";
            fmse += fmt::format("{}f{}={}", sep, f, num(e.mse, 6));
            fpx += fmt::format("{}f{}={}", sep, f, e.pixels);
            double ratio = std::nan("");
            if (ibl)
                for (const auto& [g, b] : ibl->per_frame)
                    if (g == f && b.pixels && b.mse > 0) ratio = e.mse / b.mse;
            fratio += fmt::format("{}f{}={}", sep, f, num(ratio, 4));
        }
        std::string steps;
        for (const auto& [k, v] : x.steps) steps += fmt::format("{}{}={:.3f}", steps.empty() ? "" : ";", k, v);
        std::string cpu;
        for (const auto& [k, v] : x.cpu_ms_per_frame) cpu += fmt::format("{}{}={:.2f}", cpu.empty() ? "" : ";", k, v);
        std::string tsteps;
        for (const auto& [k, v] : x.tracer_steps) tsteps += fmt::format("{}{}={:.3f}", tsteps.empty() ? "" : ";", k, v);
        runs.add_row({x.exhibit, x.object, x.method, x.knob, x.value, num(x.error.mse, 6),
                      std::to_string(x.error.pixels), num(x.frame.mean_ms, 5), num(x.frame.median_ms, 5), num(x.frame.p95_ms, 5),
                      std::to_string(x.frame.count), std::to_string(x.frames_delivered), num(x.pipeline_fps, 4), std::to_string(x.views_missed), std::to_string(x.gate_timeouts), num(x.fg_points, 6), steps, tsteps, cpu, fmse, fpx, fratio});
    }
    CsvTable t1({"exhibit", "object", "method", "mse", "region_px"});
    std::string t1md = table1(r, t1);
    CsvTable sa({"exhibit", "object", "method", "knob", "value", "frame_ms", "mse", "on_front"});
    CsvTable sc({"exhibit", "method", "step", "fg_points", "view_pixels", "ms", "knob"});
    for (const auto& e : exhibits_of(r)) {
        std::vector<const RunResult*> rows;
        for (const auto& x : r.runs)
            if (x.exhibit == e && x.object == r.profile.objects.front() && x.frame.count > 0 && x.knob != "sensor" &&
                x.knob != "truth")  // the error budget's runs are not a speed setting
                rows.push_back(&x);
        std::vector<bool> front = front_flags(rows);
        for (size_t i = 0; i < rows.size(); ++i) {
            const RunResult& x = *rows[i];
            sa.add_row({e, x.object, x.method, x.knob, x.value, num(x.frame.median_ms, 6), num(x.error.mse, 6),
                        front[i] ? "1" : "0"});
            double pixels = 4.0 * r.profile.view_size * r.profile.view_size;
            double points = std::nan("");
            if (x.knob == "view_size") pixels = 4.0 * std::pow(std::atof(x.value.c_str()), 2);
            if (x.fg_points > 0) points = x.fg_points;
            if (x.method != "pt" && (x.knob == "base" || x.knob == "view_size" || x.knob == "points" ||
                                     x.knob == "voxel_m")) {
                sc.add_row({e, x.method, "total", num(points, 8), num(pixels, 8), num(x.frame.median_ms, 6), x.knob});
                for (const auto& [step, ms] : x.tracer_steps)
                    sc.add_row({e, x.method, step, num(points, 8), num(pixels, 8), num(ms, 6), x.knob});
            }
        }
    }
    std::string t3md = table3(r), mcmd = mcpt_table(r);
    if (std::string c = table3_cpu(r); !c.empty()) t3md += "\n### Table 3 from CPU time\n\n" + c;
    std::string summary = fmt::format("# holo eval: profile `{}`\n\nGenerated by `holo eval{}` from `{}`; "
                                      "do not edit (rerun instead).\n\n",
                                      r.profile.name, r.profile.name == "full" ? "" : " --profile " + r.profile.name,
                                      fs::path(r.config_file).filename().string());
    summary += fmt::format("Exhibits: {}. Objects: {}. Methods: {}. Frames {}..{} replayed, frames {} scored; "
                           "views {}x{}; ground truth {} spp, 5 bounces.\n\n",
                           fmt::join(r.profile.exhibits, ", "), fmt::join(r.profile.objects, ", "),
                           fmt::join(r.profile.methods, ", "), r.profile.start_frame,
                           r.profile.start_frame + r.profile.frames - 1, fmt::join(r.profile.eval_frames, ", "),
                           r.profile.view_size, r.profile.view_size, r.profile.gt_spp);
    summary += provenance_markdown(r.provenance) + "\n";
    if (!r.criteria.empty()) {
        summary += "## Pass criteria\n\n";
        for (const auto& c : r.criteria)
            summary += fmt::format("- {}: **{}** ({})\n", c.what, c.holds ? "holds" : "DOES NOT HOLD", c.detail);
        summary += "\n";
    }
    if (!r.stability_verdicts.empty()) {
        summary += "## Stability scenarios (details: stability.md)\n\n";
        for (const auto& v : r.stability_verdicts) summary += "- " + v + "\n";
        summary += "\n";
    }
    summary += "## Table 1\n\n" + t1md;
    if (std::string ti = table1_ideal(r); !ti.empty()) summary += "\n### Table 1 with the sensor model off\n\n" + ti;
    if (!r.profile.budget_stages.empty())
        summary += fmt::format("\n## Error budget\n\nStages of ours swapped for ground truth ({}): budget.md, budget.csv.\n",
                               fmt::join(r.profile.budget_stages, ", "));
    summary += "\n## Table 3\n\n" + t3md + "\n## MCPT comparison\n\n" + mcmd;
    summary += "\n## Ground-truth dynamic region (pixels over the four views)\n\n";
    std::vector<std::vector<std::string>> gtrows;
    for (const auto& [key, px] : r.gt_region_px)
        gtrows.push_back({std::get<0>(key), std::get<1>(key), std::to_string(std::get<2>(key)), std::to_string(px)});
    summary += markdown_table({"exhibit", "object", "frame", "region px"}, gtrows);
    if (!r.failures.empty() || !r.blocked.empty()) {
        summary += "\n## Not produced\n\n";
        for (const auto& f : r.failures) summary += "- FAILED: " + f + "\n";
        for (const auto& b : r.blocked) summary += "- SKIPPED: " + b + "\n";
    }
    for (auto [name, text] : std::vector<std::pair<std::string, std::string>>{
             {"runs.csv", runs.str()}, {"table1.csv", t1.str()}, {"speed_accuracy.csv", sa.str()},
             {"step_scaling.csv", sc.str()}, {"summary.md", summary}})
        if (auto w = write_text_file(r.out / name, text); !w) return w;
    return write_budget(r);
}

}  // namespace holo::eval
