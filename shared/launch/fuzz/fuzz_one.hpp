#pragma once
// One fuzz input through the launch-file parser: launch::load() (YAML, substitutions, includes,
// every key check) and, on a model that loaded, the graph checks (check_graph) with ports that
// stand-in executables declare. Shared by the libFuzzer target and the corpus-replay test, so
// both exercise the same paths. Must never crash, hang or leak.
//
// Nothing touches the disk: the input is one or more launch files served from memory through
// LoadOptions::read_file. The input is the main file, optionally followed by more files, each
// starting at a line "#@file NAME" (NAME relative to the main file's directory), so includes are
// fuzzed too; an include that resolves anywhere else is simply "no such file", it cannot escape.
// No executable is run (validate() would spawn `--describe`; the stand-ins replace it). Each
// node's inline params are parsed back the way the node does (Params::set), which must succeed.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "msgs/camera.hpp"
#include "msgs/test_pattern.hpp"
#include "shared/launch/model.hpp"

namespace holo::launch::fuzz {

inline constexpr std::string_view kDir = "/holo-launch-fuzz";
inline constexpr std::string_view kFileMark = "#@file ";

/// Splits an input into virtual files: path -> text. The first is kDir/main.yaml.
inline std::map<std::string, std::string> split_files(std::string_view in) {
    std::map<std::string, std::string> files;
    std::string name = "main.yaml";
    size_t start = 0;
    while (true) {
        size_t at = in.find(kFileMark, start);
        while (at != std::string_view::npos && at != 0 && in[at - 1] != '\n') at = in.find(kFileMark, at + 1);
        const std::string_view body = in.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start);
        const std::string path = (std::filesystem::path(std::string(kDir)) / name).lexically_normal().string();
        files.emplace(path, std::string(body));
        if (at == std::string_view::npos) break;
        const size_t eol = in.find('\n', at);
        name = std::string(in.substr(at + kFileMark.size(), eol == std::string_view::npos ? std::string_view::npos
                                                                                           : eol - at - kFileMark.size()));
        if (name.empty()) name = "unnamed.yaml";
        if (eol == std::string_view::npos) {
            files.emplace((std::filesystem::path(std::string(kDir)) / name).lexically_normal().string(), "");
            break;
        }
        start = eol + 1;
    }
    return files;
}

/// Ports of a few stand-in executables (what `--describe` would print); others stay unknown.
inline bool stand_in_ports(const std::string& exe, std::vector<PortDecl>& ports) {
    if (exe == "demo_publisher") ports = {output<msgs::Blob>("out")};
    else if (exe == "demo_relay") ports = {input<msgs::Blob>("in"), output<msgs::Blob>("out")};
    else if (exe == "demo_subscriber") ports = {input<msgs::Blob>("in")};
    else if (exe == "camera_driver") ports = {output<msgs::RgbdFrame>("rgbd")};
    else if (exe == "bag_player" || exe == "bag_recorder") ports = {};
    else return false;
    return true;
}

inline void fuzz_one(const uint8_t* data, size_t size) {
    const auto files = split_files(std::string_view(reinterpret_cast<const char*>(data), size));
    LoadOptions o;
    o.bin_dir = std::string(kDir) + "/bin";
    o.read_file = [&files](const std::string& path) -> Result<std::string> {
        auto it = files.find(std::filesystem::path(path).lexically_normal().string());
        if (it == files.end()) return make_error("{}: no such file", path);
        return it->second;
    };
    auto m = load(std::string(kDir) + "/main.yaml", o);
    if (!m) return;
    for (auto& n : m->nodes) n.ports_known = stand_in_ports(n.executable, n.ports);
    std::vector<std::string> errors;
    check_graph(*m, errors);
    for (const auto& n : m->nodes) {
        (void)bindings(n);
        // The node parses what the launcher passes it (--param key:=value, shared/node): every
        // parameter of a launch file that loaded must come through, or the node would refuse it.
        // And it must mean the same there: read back, the value is what the launcher sent.
        Params p;
        for (size_t i = 0; i + 3 < n.param_args.size(); i += 4) {
            const std::string& arg = n.param_args[i + 3];
            auto fail = [&](const std::string& why) {
                std::fprintf(stderr, "launcher passes '%s': %s\n", arg.c_str(), why.c_str());
                std::abort();
            };
            if (arg.find('\0') != std::string::npos) fail("a NUL cannot travel in argv");
            if (auto r = p.set(arg, Location{"fuzz"}); !r) fail("the node rejects it: " + r.error().message);
            const size_t at = arg.find(":=");
            const std::string path = arg.substr(0, at), value = arg.substr(at + 2);
            Params cur = p;
            size_t start = 0;
            for (size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1)
                cur = cur.sub(path.substr(start, dot - start));
            if (const std::string back = cur.flow(path.substr(start)); back != value)
                fail("the node reads it back as '" + back + "'");
        }
    }
}

}  // namespace holo::launch::fuzz
