#include "shared/eval/config.hpp"

#include <algorithm>

#include "shared/params/params.hpp"

namespace holo::eval {

std::string substitute(std::string text, const std::map<std::string, std::string>& vars) {
    for (const auto& [k, v] : vars) {
        const std::string key = "{" + k + "}";
        for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + v.size()))
            text.replace(at, key.size(), v);
    }
    return text;
}

bool glob_match(const std::string& pattern, const std::string& name) {
    if (!pattern.empty() && pattern.back() == '*')
        return name.compare(0, pattern.size() - 1, pattern, 0, pattern.size() - 1) == 0;
    return pattern == name;
}

Result<EvalConfig> load_eval_config(const std::string& path) {
    auto p = Params::from_file(path);
    if (!p) return p.error();
    Params& root = *p;
    EvalConfig c;
    c.file = path;
    Params g = root.sub("graph");
    c.graph.launch = g.get<std::string>("launch", "");
    c.graph.views_topic = g.get<std::string>("views_topic", c.graph.views_topic);
    c.graph.tracer_node = g.get<std::string>("tracer_node", c.graph.tracer_node);
    c.graph.cloud_topic = g.get<std::string>("cloud_topic", "");
    c.graph.args = g.get_list<std::string>("args", {});
    c.graph.background_frames = g.get<int>("background_frames", 0, Range<int>{0, 10000});
    Params gate = g.sub("gate");
    c.graph.gate_cameras = gate.get_list<std::string>("cameras", {});
    c.graph.gate_after = gate.get_list<std::string>("after", {});
    if (c.graph.gate_cameras.size() != c.graph.gate_after.size())
        gate.add_error("after", "needs one ring per camera ring");
    Params ma = g.sub("method_args");
    for (const auto& m : ma.keys()) c.graph.method_args[m] = ma.get_list<std::string>(m, {});
    Params ka = g.sub("knob_args");
    for (const auto& k : ka.keys()) c.graph.knob_args[k] = ka.get<std::string>(k, "");
    Params cg = g.sub("cpu_groups");
    for (const auto& k : cg.keys()) c.graph.cpu_groups.push_back({k, cg.get_list<std::string>(k, {})});
    Params t3 = g.sub("table3");
    for (const auto& m : t3.keys()) {
        Params steps = t3.sub(m);
        for (const auto& s : steps.keys())
            c.graph.table3[m].push_back({s, steps.get_list<std::string>(s, {})});
    }
    Params profiles = root.sub("profiles");
    for (const auto& name : profiles.keys()) {
        Params q = profiles.sub(name);
        Profile pr;
        pr.name = name;
        pr.exhibits = q.get_list<std::string>("exhibits", {});
        pr.objects = q.get_list<std::string>("objects", {});
        pr.methods = q.get_list<std::string>("methods", {});
        pr.start_frame = q.get<int>("start_frame", 0, Range<int>{0, 100000});
        pr.frames = q.get<int>("frames", pr.frames, Range<int>{1, 100000});
        pr.eval_frames = q.get_list<int>("eval_frames", {}, std::nullopt, Range<int>{0, 100000});
        pr.view_size = q.get<int>("view_size", pr.view_size, Range<int>{8, 4096});
        std::vector<int> cam = q.get_list<int>("camera_size", {}, std::nullopt, Range<int>{16, 4096});
        if (cam.size() == 2) pr.camera_width = cam[0], pr.camera_height = cam[1];
        else if (!cam.empty()) q.add_error("camera_size", "expected [width, height]");
        pr.gt_spp = q.get<int>("gt_spp", pr.gt_spp, Range<int>{1, 1 << 20});
        pr.mcpt_spp = q.get_list<int>("mcpt_spp", {}, std::nullopt, Range<int>{1, 1 << 20});
        pr.sweep_exhibits = q.get_list<std::string>("sweep_exhibits", {});
        if (pr.sweep_exhibits.empty() && !pr.exhibits.empty()) pr.sweep_exhibits = {pr.exhibits.front()};
        pr.sweep_every_exhibit = q.get_list<std::string>("sweep_every_exhibit", {});
        pr.stability = q.get_list<std::string>("stability", {});
        pr.ideal_sensor_methods = q.get_list<std::string>("ideal_sensor_methods", {});
        for (const auto& m : pr.ideal_sensor_methods)
            if (!c.graph.method_args.count(m))
                q.add_error("ideal_sensor_methods", "method '" + m + "' has no graph.method_args entry");
        {
            Params rq = q.sub("require");
            pr.ours_over_ibl_max = rq.get<double>("ours_over_ibl_max", 0.0, Range<double>{0.0, 100.0});
        }
        {
            Params b = q.sub("budget");
            static const std::vector<std::string> kStages = {"mask", "depth", "cloud", "radiance", "static", "psi_r"};
            pr.budget_stages = b.get_list<std::string>("stages", {});
            for (const auto& st : pr.budget_stages)
                if (std::find(kStages.begin(), kStages.end(), st) == kStages.end())
                    b.add_error("stages", "unknown stage '" + st + "' (allowed: mask, depth, cloud, radiance, static, psi_r)");
            pr.budget_all_only = b.get_choice("steps", "cumulative", {"cumulative", "all"}) == "all";
            pr.budget_spp_factor = b.get<int>("spp_factor", pr.budget_spp_factor, Range<int>{1, 64});
            pr.budget_floor_max = b.get<double>("floor_max", 0.0, Range<double>{0.0, 100.0});
            if (!pr.budget_stages.empty() && std::find(pr.methods.begin(), pr.methods.end(), "ours") == pr.methods.end())
                b.add_error("stages", "the budget swaps stages of ours: the profile's methods must list ours");
        }
        Params sw = q.sub("sweeps");
        for (const auto& m : sw.keys()) {
            Params knobs = sw.sub(m);
            for (const auto& k : knobs.keys()) {
                if (!c.graph.knob_args.count(k))
                    knobs.add_error(k, "no graph.knob_args entry for this knob");
                pr.sweeps[m].push_back({k, knobs.get_list<std::string>(k, {})});
            }
        }
        for (int f : pr.eval_frames)
            if (f < pr.start_frame || f >= pr.start_frame + pr.frames)
                q.add_error("eval_frames", "every evaluated frame must be in [start_frame, start_frame + frames)");
        for (const auto& m : pr.methods)
            if (!c.graph.method_args.count(m))
                q.add_error("methods", "method '" + m + "' has no graph.method_args entry");
        c.profiles[name] = std::move(pr);
    }
    return root.result(std::move(c));
}

}  // namespace holo::eval
