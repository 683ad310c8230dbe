// holo-launch (`holo launch`): runs a launch file, or checks it with --check (docs/launch_format.md).

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "shared/launch/control.hpp"
#include "shared/launch/model.hpp"
#include "shared/launch/supervisor.hpp"
#include "shared/log/log.hpp"

namespace {

constexpr const char* kUsage =
    "usage: holo launch FILE.yaml [arg:=value ...] [options]\n"
    "       holo launch --check FILE.yaml [arg:=value ...]\n"
    "       holo launch --clean   remove what SIGKILLed launches left in /dev/shm (every start does it too)\n"
    "options:\n"
    "  --check            validate (keys, args, executables, params files, ports, topic types and\n"
    "                     writers) without starting anything; errors name file:line\n"
    "  --print            with --check: also print the topics and each node's command line\n"
    "  --name NAME        launch name (default: the file's stem); selects it for `holo node`\n"
    "  --prefix PREFIX    shm prefix of its rings (default: the launch name)\n"
    "  --socket PATH      control socket (default: $XDG_RUNTIME_DIR/holo/NAME.sock or /tmp/holo-$UID/NAME.sock)\n"
    "  --duration S       stop cleanly after S seconds\n"
    "  --stop-timeout S   SIGTERM -> SIGKILL delay when stopping nodes (default 5)\n"
    "  --bin-dir DIR      where holo_<executable> binaries are (default: this program's directory)\n";

int usage(int code) {
    std::fputs(kUsage, code == 0 ? stdout : stderr);
    return code;
}

struct Cli {
    std::string file, name;
    bool check = false, print = false, clean = false;
    holo::launch::SupervisorOptions so;
    std::vector<std::string> args;
};

/// Fills `cli` from the arguments; an exit code when main should return at once.
std::optional<int> parse(int argc, char** argv, Cli& cli) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&](std::string& out) {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "holo launch: %s needs a value\n", a.c_str());
                return false;
            }
            out = argv[++i];
            return true;
        };
        auto number = [&](double& out) {
            std::string v;
            if (!value(v)) return false;
            char* end = nullptr;
            out = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end || out < 0) {
                std::fprintf(stderr, "holo launch: %s expects a non-negative number of seconds, found '%s'\n", a.c_str(),
                             v.c_str());
                return false;
            }
            return true;
        };
        bool ok = true;
        if (a == "--help" || a == "-h") return usage(0);
        else if (a == "--check") cli.check = true;
        else if (a == "--clean") cli.clean = true;
        else if (a == "--print") cli.print = true;
        else if (a == "--name") ok = value(cli.name);
        else if (a == "--prefix") ok = value(cli.so.prefix);
        else if (a == "--socket") ok = value(cli.so.socket_path);
        else if (a == "--bin-dir") ok = value(cli.so.bin_dir);
        else if (a == "--duration") ok = number(cli.so.duration_s);
        else if (a == "--stop-timeout") ok = number(cli.so.stop_timeout_s);
        else if (a.find(":=") != std::string::npos && a[0] != '-') cli.args.push_back(a);
        else if (a[0] == '-') {
            std::fprintf(stderr, "holo launch: unknown option '%s'\n", a.c_str());
            return usage(2);
        } else if (cli.file.empty()) cli.file = a;
        else {
            std::fprintf(stderr, "holo launch: more than one launch file ('%s', '%s')\n", cli.file.c_str(), a.c_str());
            return usage(2);
        }
        if (!ok) return 2;
    }
    if (!cli.clean && cli.file.empty()) return usage(2);
    return std::nullopt;
}

/// `--clean`: what SIGKILLed launches left in /dev/shm and their control sockets.
int clean() {
    const auto removed = holo::launch::reclaim_stale_launches();
    for (const auto& n : removed) std::printf("removed %s\n", n.c_str());
    const auto sockets = holo::launch::remove_stale_sockets();
    for (const auto& n : sockets) std::printf("removed %s\n", n.c_str());
    std::printf("%zu stale segment(s) of dead launches removed\n", removed.size());
    std::printf("%zu stale control socket(s) of dead launches removed\n", sockets.size());
    return 0;
}

/// `--check [--print]`: the topics, each node's command line and what if/unless left out.
int report_check(const Cli& cli, const holo::launch::LaunchModel& model) {
    if (cli.print) {
        const std::string prefix = cli.so.prefix.empty() ? holo::launch::default_prefix(model.name) : cli.so.prefix;
        for (const auto& t : model.topics)
            std::printf("topic %s %s slot_size %llu slots %s\n", t.name.c_str(), t.type.c_str(),
                        static_cast<unsigned long long>(t.slot_size), t.slots ? std::to_string(t.slots).c_str() : "auto");
        for (const auto& n : model.nodes) {
            std::string line = "node " + n.name + ":";
            for (const auto& a : holo::launch::node_command(n, prefix, "", "", {}))
                line += " " + (a.find_first_of(" \"'{}[]") == std::string::npos ? a : "'" + a + "'");
            std::printf("%s\n", line.c_str());
        }
        for (const auto& s : model.skipped) std::printf("skipped %s\n", s.c_str());
    }
    std::printf("%s: ok (%zu nodes, %zu topics", cli.file.c_str(), model.nodes.size(), model.topics.size());
    if (!model.skipped.empty()) std::printf("; %zu entries left out by if/unless", model.skipped.size());
    std::printf(")\n");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    holo::log::init("launch");
    Cli cli;
    if (auto code = parse(argc, argv, cli)) return *code;
    if (cli.clean) return clean();
    holo::launch::LoadOptions lo;
    lo.arg_overrides = cli.args;
    lo.bin_dir = cli.so.bin_dir;
    auto model = holo::launch::load(cli.file, lo);
    if (!model) {
        std::fprintf(stderr, "%s\n", model.error().message.c_str());
        return 1;
    }
    if (!cli.name.empty()) model->name = cli.name;
    if (auto r = holo::launch::validate(*model); !r) {
        std::fprintf(stderr, "%s\n", r.error().message.c_str());
        return 1;
    }
    if (cli.check) return report_check(cli, *model);
    for (const auto& s : model->skipped) holo::log::info("left out by if/unless: {}", s);
    cli.so.arg_overrides = cli.args;
    return holo::launch::supervise(std::move(model).value(), cli.so);
}
