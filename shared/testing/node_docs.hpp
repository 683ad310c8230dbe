#pragma once
// A node's documented parameters against the ones it reads: every node README has a
// `## Parameters` table whose first column is the backquoted key, and every node lists the keys
// it knows when given an unknown one ("known keys here: a, b, c"). Tests compare the two sets.

#include <set>
#include <string>

namespace holo::testing {

/// The keys in the `## Parameters` table of the README at `readme` (a path).
std::set<std::string> readme_param_keys(const std::string& readme);

/// The keys node executable `exe` (in the build's bin/) reads, from its unknown-key error;
/// empty when it printed no list.
std::set<std::string> node_param_keys(const std::string& exe);

}  // namespace holo::testing
