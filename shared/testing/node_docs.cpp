#include "shared/testing/node_docs.hpp"

#include <chrono>
#include <fstream>

#include "shared/testing/node_process.hpp"

namespace holo::testing {

std::set<std::string> readme_param_keys(const std::string& readme) {
    std::ifstream f(readme);
    std::set<std::string> keys;
    std::string line;
    bool in_params = false;
    while (std::getline(f, line)) {
        if (line.starts_with("## ")) in_params = line == "## Parameters";
        if (in_params && line.starts_with("| `")) keys.insert(line.substr(3, line.find('`', 3) - 3));
    }
    return keys;
}

std::set<std::string> node_param_keys(const std::string& exe) {
    const std::string out = run({bin(exe), "--name", "docs", "no_such_key:=1"}, std::chrono::seconds(20)).text;
    std::set<std::string> keys;
    const size_t at = out.find("known keys here: ");
    if (at == std::string::npos) return keys;
    const std::string list = out.substr(at + 17, out.find('\n', at) - at - 17);
    for (size_t b = 0; b < list.size();) {
        const size_t e = list.find(", ", b);
        keys.insert(list.substr(b, e == std::string::npos ? std::string::npos : e - b));
        b = e == std::string::npos ? list.size() : e + 2;
    }
    return keys;
}

}  // namespace holo::testing
