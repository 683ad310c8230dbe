#include "shared/launch/introspect.hpp"

#include <fmt/format.h>

#include <cstdlib>

namespace holo::launch {

Result<Params> node_params(const NodeDecl& n, const std::string& params_text,
                           const std::vector<std::string>& overrides) {
    Params p;
    if (!n.params_file.empty()) {
        auto f = Params::from_string(params_text, n.params_file);
        if (!f) return f.error();
        p = std::move(f).value();
    }
    // param_args is "--origin FILE:LINE --param key:=value" quadruples (model.cpp).
    Location origin{"launch file"};
    for (size_t i = 0; i + 1 < n.param_args.size(); i += 2) {
        const std::string& flag = n.param_args[i];
        const std::string& v = n.param_args[i + 1];
        if (flag == "--origin") {
            const size_t c = v.rfind(':');
            origin = Location{v, 0, 0};
            if (c != std::string::npos && c + 1 < v.size() &&
                v.find_first_not_of("0123456789", c + 1) == std::string::npos)
                origin = Location{v.substr(0, c), std::atoi(v.c_str() + c + 1), 0};
        } else if (flag == "--param") {
            if (auto r = p.set(v, origin); !r) return r.error();
        }
    }
    for (const auto& o : overrides)
        if (auto r = p.set(o, Location{"command line"}); !r) return r.error();
    return p;
}

namespace {

void flatten(Params& p, const std::string& path, std::vector<ParamLine>& out) {
    for (const auto& k : p.keys()) {
        const std::string key = path.empty() ? k : path + "." + k;
        const std::string origin = p.location(k).str();
        switch (p.kind(k)) {
            case Params::Kind::kMap: {
                Params sub = p.sub(k);
                flatten(sub, key, out);
                break;
            }
            case Params::Kind::kList: {
                std::string v = p.flow(k);
                std::erase(v, '"');  // flow() quotes every scalar; shown as written
                out.push_back({key, v, origin});
                break;
            }
            case Params::Kind::kNull:
                out.push_back({key, "null", origin});
                break;
            default:
                out.push_back({key, p.get<std::string>(k, ""), origin});
                break;
        }
    }
}

}  // namespace

std::vector<ParamLine> param_lines(Params& p) {
    std::vector<ParamLine> out;
    flatten(p, "", out);
    return out;
}

std::vector<ParamLine> select_params(const std::vector<ParamLine>& all, const std::string& key) {
    if (key.empty()) return all;
    std::vector<ParamLine> out;
    for (const auto& l : all)
        if (l.key == key || l.key.starts_with(key + ".")) out.push_back(l);
    return out;
}

std::string format_params(const std::vector<ParamLine>& lines) {
    std::string out;
    for (const auto& l : lines) out += fmt::format("{}: {}  # {}\n", l.key, l.value, l.origin);
    return out;
}

}  // namespace holo::launch
