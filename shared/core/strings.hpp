#pragma once
// Small string helpers that more than one tool needs (one home for them).

#include <string>
#include <string_view>
#include <vector>

namespace holo::strings {

/// The non-empty pieces of `s` between `sep`s: split("a,,b", ',') is {"a", "b"}; split("") is {}.
std::vector<std::string> split(std::string_view s, char sep = ',');

}  // namespace holo::strings
