#include "shared/eval/front_export.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "shared/core/strings.hpp"

namespace holo::eval {

namespace {

/// The fields of one CSV line, empty ones kept (runs.csv has no quoted fields).
std::vector<std::string> fields(const std::string& line) {
    std::vector<std::string> f(1);
    for (char ch : line) {
        if (ch == ',') f.emplace_back();
        else if (ch != '\r') f.back() += ch;
    }
    return f;
}

struct Row {
    std::map<std::string, std::string> knobs;
    double frame_ms = 0, cpu_ms = 0, mse = 0;
};

Result<double> number(const std::string& text, const std::string& where) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0') return make_error("{}: expected a number, found '{}'", where, text);
    return v;
}

/// "tracer=16.92" out of "cameras=1.54;...;tracer=16.92" (0 when absent).
double tracer_cpu_ms(const std::string& groups) {
    for (const std::string& g : strings::split(groups, ';'))
        if (g.rfind("tracer=", 0) == 0) return std::atof(g.c_str() + 7);
    return 0;
}

}  // namespace

Result<std::string> export_front(const std::filesystem::path& runs_csv, const FrontExportOptions& o) {
    std::ifstream in(runs_csv);
    if (!in) return make_error("{}: cannot open (run the sweep first: holo eval --profile governor_front)", runs_csv.string());
    std::string line;
    if (!std::getline(in, line)) return make_error("{}: empty, expected runs.csv's header", runs_csv.string());
    const std::vector<std::string> header = fields(line);
    auto column = [&](const char* name) -> int {
        auto it = std::find(header.begin(), header.end(), name);
        return it == header.end() ? -1 : int(it - header.begin());
    };
    const int c_ex = column("exhibit"), c_ob = column("object"), c_me = column("method"), c_kn = column("knob"),
              c_va = column("value"), c_mse = column("mse"), c_ms = column("frame_ms_median"),
              c_cpu = column("cpu_ms_per_frame");
    for (const auto& [name, c] : {std::pair{"exhibit", c_ex}, {"object", c_ob}, {"method", c_me}, {"knob", c_kn},
                                  {"value", c_va}, {"mse", c_mse}, {"frame_ms_median", c_ms}})
        if (c < 0) return make_error("{}:1: no column '{}' (expected the header of holo eval's runs.csv)", runs_csv.string(), name);
    std::vector<Row> rows;
    for (int n = 2; std::getline(in, line); ++n) {
        const std::vector<std::string> f = fields(line);
        auto field = [&](int c) { return c >= 0 && c < int(f.size()) ? f[size_t(c)] : std::string(); };
        if (field(c_ex) != o.exhibit || field(c_ob) != o.object || field(c_me) != o.method) continue;
        const std::string knob = field(c_kn);
        Row r;
        r.knobs = o.base;
        if (knob != "base") {
            auto t = o.knob_args.find(knob);
            if (t == o.knob_args.end()) continue;
            std::string args = t->second;
            for (size_t at; (at = args.find("{value}")) != std::string::npos;) args.replace(at, 7, field(c_va));
            bool governed = true;
            for (const std::string& a : strings::split(args, ' ')) {
                const size_t eq = a.find(":=");
                const std::string name = a.substr(0, eq);
                if (eq == std::string::npos || !o.base.count(name)) governed = false;
                else r.knobs[name] = a.substr(eq + 2);
            }
            if (!governed) continue;
        }
        const std::string where = fmt::format("{}:{}", runs_csv.string(), n);
        auto ms = number(field(c_ms), where + ": frame_ms_median");
        if (!ms) return ms.error();
        auto mse = number(field(c_mse), where + ": mse");
        if (!mse) return mse.error();
        r.frame_ms = *ms;
        r.mse = *mse;
        r.cpu_ms = tracer_cpu_ms(field(c_cpu));
        if (r.cpu_ms > 0 && r.mse > 0) rows.push_back(r);
    }
    if (c_cpu < 0) return make_error("{}:1: no column 'cpu_ms_per_frame' (expected the header of holo eval's runs.csv)", runs_csv.string());
    if (rows.empty())
        return make_error("{}: no scored runs of {} x {} x {} that are the base or sweep only the governed parameters ({})",
                          runs_csv.string(), o.exhibit, o.object, o.method, [&] {
                              std::string k;
                              for (const auto& [name, v] : o.base) k += (k.empty() ? "" : ", ") + name;
                              return k;
                          }());
    // Pareto front in (CPU ms, MSE): cheapest first, each kept level more accurate than every
    // cheaper one (CPU time, not the lockstep wall time, which includes waiting for readers).
    std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.cpu_ms < b.cpu_ms; });
    std::vector<Row> front;
    for (const Row& r : rows)
        if (front.empty() || r.mse < front.back().mse) {
            if (!front.empty() && r.cpu_ms <= front.back().cpu_ms) front.pop_back();  // same cost, better
            front.push_back(r);
        }
    std::ostringstream out;
    out << "# The speed-accuracy front of reflection_tracer's quality governor (frame_budget_ms, governor_front):\n"
        << "# levels cheapest first, each costlier and more accurate than the one before. cpu_ms: the tracer's CPU ms\n"
        << "# per frame in holo eval's lockstep runs (the governor uses only the ratios between levels); frame_ms: its\n"
        << "# median frame time there (wall, with the waits for readers); error: MSE in the dynamic region against the\n"
        << "# ground truth. Written by holo eval --export-front; do not edit by hand, re-run the sweep.\n"
        << fmt::format("exhibit: {}\nmethod: {}\nsource: \"{}\"\nlevels:\n", o.exhibit, o.method, o.source);
    for (const Row& r : front) {
        out << "  - {";
        for (const auto& [k, v] : r.knobs) out << k << ": " << v << ", ";
        out << fmt::format("frame_ms: {:.3f}, cpu_ms: {:.2f}, error: {:.6g}}}\n", r.frame_ms, r.cpu_ms, r.mse);
    }
    return out.str();
}

}  // namespace holo::eval
