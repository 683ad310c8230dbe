#include "shared/core/strings.hpp"

namespace holo::strings {

std::vector<std::string> split(std::string_view s, char sep) {
    std::vector<std::string> out;
    size_t at = 0;
    while (at <= s.size()) {
        size_t c = s.find(sep, at);
        if (c == std::string_view::npos) c = s.size();
        if (c > at) out.emplace_back(s.substr(at, c - at));
        at = c + 1;
    }
    return out;
}

}  // namespace holo::strings
