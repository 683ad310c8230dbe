// holo-node (`holo node`): lists, describes, restarts, stops and starts the nodes of a running
// launch through its control socket (shared/launch/control.hpp).
// Exit codes: 0 done; 1 the launcher refused or could not be reached; 2 a usage error.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "shared/cli/common/args.hpp"
#include "shared/launch/control.hpp"

namespace {

constexpr const char* kStates =
    "list STATE: pending, starting, running, stalled (no heartbeat for 5 s, or the node's "
    "watchdog_s),\n"
    "starved (an input's writer is failed, stalled, backing off or stopped; DETAIL names it), "
    "backoff,\n"
    "stopping, stopped, exited, failed (DETAIL: why).";

int launches() {
    for (const auto& s : holo::launch::list_sockets()) {
        auto r = holo::launch::request(s, "info", 2.0);
        std::printf("%-20s %s  %s\n", std::filesystem::path(s).stem().c_str(), s.c_str(),
                    r && r->ok ? "running" : "stale (no launcher answers)");
    }
    return 0;
}

int send(const holo::cli::LaunchTarget& t, const std::string& line, double timeout) {
    auto path = holo::launch::select_socket(t.launch_name, t.socket);
    if (!path) {
        std::fprintf(stderr, "holo node: %s\n", path.error().message.c_str());
        return 1;
    }
    auto reply = holo::launch::request(*path, line, timeout);
    if (!reply) {
        std::fprintf(stderr, "holo node: %s\n", reply.error().message.c_str());
        return 1;
    }
    std::fputs(reply->text.c_str(), reply->ok ? stdout : stderr);
    return reply->ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"List, describe, restart, stop and start the nodes of a running launch.",
                 "holo node"};
    holo::cli::configure(app);
    app.footer(kStates);
    holo::cli::LaunchTarget target;
    holo::cli::add_launch_options(app, target);
    double timeout = 60;
    app.add_option("--timeout", timeout,
                   "seconds for the whole exchange: connect, request, reply (default 60)")
        ->check(holo::cli::positive_seconds());
    app.require_subcommand(1);

    bool verbose = false;
    auto* list = holo::cli::add_verb(app, "list", "state, pid, restarts, rates of every node");
    list->add_flag("-v,--verbose", verbose, "also each node's steps and ports");

    std::string name;
    auto* info = holo::cli::add_verb(
        app, "info", "one node: executable, state, topics it writes and reads, parameters");
    info->add_option("NAME", name, "the node")->required();

    std::vector<std::string> overrides;
    bool reload = false;
    auto* restart = holo::cli::add_verb(
        app, "restart", "restart one node (the others keep running), with overrides");
    restart->add_option("NAME", name, "the node")->required();
    restart->add_option("OVERRIDES", overrides, "key:=value parameters it runs with from now on")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->check(holo::cli::assignment());
    restart->add_flag("--reload-params", reload,
                      "read the launch file and params file again (drops overrides)");

    auto* stop = holo::cli::add_verb(app, "stop", "stop one node (not respawned until started)");
    stop->add_option("NAME", name, "the node")->required();
    auto* start = holo::cli::add_verb(app, "start", "start a stopped or failed node");
    start->add_option("NAME", name, "the node")->required();
    auto* all = holo::cli::add_verb(app, "launches", "running launches and their control sockets");

    if (auto code = holo::cli::parse(app, argc, argv)) return *code;
    if (*all) return launches();
    if (*list) return send(target, verbose ? "list -v" : "list", timeout);
    if (*info) return send(target, "node " + name, timeout);
    std::string line = (*restart ? "restart " : *stop ? "stop " : "start ") + name;
    for (const auto& o : overrides) line += " " + o;
    if (reload) line += " --reload-params";
    return send(target, line, timeout);
}
