#pragma once
// What `holo node info` and `holo param get` show of a node in a running launch: the parameters
// it runs with (as run_node builds them from its command line) and its ports' topics. Pure
// functions over the launch model; the supervisor adds the live state.

#include <string>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/launch/model.hpp"
#include "shared/params/params.hpp"

namespace holo::launch {

/// The parameters node `n` runs with, merged in run_node's order (shared/node/node.cpp): the
/// params file's text (`params_text`, empty for none), the launch file's inline `params:`, then
/// `overrides` (key:=value from `holo node restart` / `holo param set`). Values keep their origin.
Result<Params> node_params(const NodeDecl& n, const std::string& params_text,
                           const std::vector<std::string>& overrides);

/// One set value: the dotted key ("filter.sigma"), its text (lists as flow YAML) and where it
/// came from ("launch/demo.yaml:17", "command line").
struct ParamLine {
    std::string key;
    std::string value;
    std::string origin;
};
/// Every value set in `p`, in file order, nested maps flattened to dotted keys.
std::vector<ParamLine> param_lines(Params& p);
/// The lines whose key is `key` or lies below it (`key.`...); all of them for an empty key.
std::vector<ParamLine> select_params(const std::vector<ParamLine>& all, const std::string& key);
/// "key: value  # origin" per line.
std::string format_params(const std::vector<ParamLine>& lines);

}  // namespace holo::launch
