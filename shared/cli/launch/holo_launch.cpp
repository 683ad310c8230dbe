// holo-launch (`holo launch`): runs a launch file, or checks it with --check (docs/launch_format.md).
// Exit codes: 0 a clean stop (or a valid file with --check); 1 a bad launch file or a node that
// failed for good; 2 a usage error.

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "shared/cli/common/args.hpp"
#include "shared/launch/control.hpp"
#include "shared/launch/model.hpp"
#include "shared/launch/supervisor.hpp"
#include "shared/log/log.hpp"

namespace {

struct Cli {
    std::string file, name;
    bool check = false, print = false, clean = false;
    holo::launch::SupervisorOptions so;
    std::vector<std::string> args;
};

/// Fills `cli` from the arguments; an exit code when main should return at once.
std::optional<int> parse(int argc, char** argv, Cli& cli) {
    CLI::App app{"Start a launch file's node graph and supervise it; --check validates it without starting anything "
                 "(docs/launch_format.md).",
                 "holo launch"};
    holo::cli::configure(app);
    std::vector<std::string> words;
    app.add_option("FILE", words, "the launch file, then arg:=value overrides of its arguments (in any order)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_flag("--check", cli.check,
                 "validate (keys, args, executables, params files, ports, topic types and writers) without "
                 "starting anything; errors name file:line");
    app.add_flag("--print", cli.print, "with --check: also print the topics and each node's command line");
    app.add_flag("--clean", cli.clean, "remove what SIGKILLed launches left in /dev/shm (every start does it too)");
    app.add_option("--name", cli.name, "launch name (default: the file's stem); selects it for `holo node`");
    app.add_option("--prefix", cli.so.prefix, "shm prefix of its rings (default: the launch name)");
    app.add_option("--socket", cli.so.socket_path,
                   "control socket (default: $XDG_RUNTIME_DIR/holo/NAME.sock or /tmp/holo-$UID/NAME.sock)")
        ->type_name("PATH");
    app.add_option("--duration", cli.so.duration_s, "stop cleanly after S seconds")
        ->check(holo::cli::nonnegative_seconds());
    app.add_option("--stop-timeout", cli.so.stop_timeout_s, "SIGTERM -> SIGKILL delay when stopping nodes (default 5)")
        ->check(holo::cli::nonnegative_seconds());
    app.add_option("--bin-dir", cli.so.bin_dir, "where holo_<executable> binaries are (default: this program's directory)")
        ->type_name("DIR");
    if (auto code = holo::cli::parse(app, argc, argv)) return code;
    for (const auto& w : words) {
        if (w.find(":=") != std::string::npos) cli.args.push_back(w);
        else if (cli.file.empty()) cli.file = w;
        else {
            std::fprintf(stderr, "holo launch: more than one launch file ('%s', '%s')\n", cli.file.c_str(), w.c_str());
            return holo::cli::kExitUsage;
        }
    }
    if (!cli.clean && cli.file.empty()) {
        std::fprintf(stderr, "holo launch: FILE is required (a launch file, or --clean)\nrun 'holo launch --help' for "
                             "the usage\n");
        return holo::cli::kExitUsage;
    }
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
