#pragma once
// A node's Config parsed from YAML text as a launch file's `params:` would give it, for the nodes'
// config tests. Header-only (shared/params only).

#include "shared/core/result.hpp"
#include "shared/params/params.hpp"

namespace holo::testing {

/// Node::Config::parse over `yaml`; errors name "launch/test.yaml" and the line.
template <typename Node>
Result<typename Node::Config> parse_node_config(const char* yaml) {
    auto p = Params::from_string(yaml, "launch/test.yaml");
    if (!p) return p.error();
    return Node::Config::parse(p.value());
}

}  // namespace holo::testing
