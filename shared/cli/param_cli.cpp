// holo-param (`holo param`): reads and changes the parameters of a node in a running launch,
// through the launcher's control socket (shared/launch/control.hpp).
//   list NODE         every value the node runs with that the launch sets, with its origin
//   get NODE KEY      one of them (a nested map: every key below it)
//   set NODE KEY VALUE | set NODE KEY:=VALUE ...
// No node changes a parameter while it runs (run_node reads them once, at start-up), so `set`
// hot-restarts the node with the values as overrides, as `holo node restart NODE key:=value`
// does: the rings stay, every other node keeps running, and the overrides stay for later
// restarts. A value the node refuses (out of range, wrong type) leaves the node as it was: the
// launcher drops the refused overrides, and `set` starts the node again with what it ran with.
// Exit codes: 0 done; 1 the launcher or the node refused, or no launcher; 2 a usage error.

#include <cstdio>
#include <string>
#include <vector>

#include "shared/cli/common/args.hpp"
#include "shared/launch/control.hpp"

namespace {

holo::Result<holo::launch::Reply> ask(const std::string& socket, const std::string& line,
                                      double timeout) {
    return holo::launch::request(socket, line, timeout);
}

int shown(const holo::Result<holo::launch::Reply>& r) {
    if (!r) {
        std::fprintf(stderr, "holo param: %s\n", r.error().message.c_str());
        return 1;
    }
    std::fputs(r->text.c_str(), r->ok ? stdout : stderr);
    return r->ok ? 0 : 1;
}

/// KEY VALUE or KEY:=VALUE ... as key:=value words; empty with a message when malformed.
std::vector<std::string> assignments(const std::vector<std::string>& words, std::string& error) {
    std::vector<std::string> out;
    // The control protocol is one line of space-separated words: a value cannot hold white space.
    for (const auto& w : words)
        if (w.find_first_of(" \t\r\n") != std::string::npos) {
            error = "a parameter value cannot contain white space, found '" + w + "'";
            return {};
        }
    const bool pair = words.size() == 2 && words[0].find(":=") == std::string::npos &&
                      words[1].find(":=") == std::string::npos;
    if (pair) return {words[0] + ":=" + words[1]};
    for (const auto& w : words) {
        const size_t at = w.find(":=");
        if (at == std::string::npos || at == 0) {
            error = "expected KEY VALUE or KEY:=VALUE ..., found '" + w + "'";
            return {};
        }
        out.push_back(w);
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Read and change the parameters of a node in a running launch.", "holo param"};
    holo::cli::configure(app);
    app.footer(
        "No node changes a parameter while it runs: `set` hot-restarts the node with the new "
        "values as\n"
        "overrides (the rings stay, the other nodes keep running; the overrides stay for later "
        "restarts).\n"
        "A value the node refuses leaves it running with the values it had. `get` shows what the "
        "launch\n"
        "sets (params file, launch file, overrides); a key it does not set has the node's "
        "default.");
    holo::cli::LaunchTarget target;
    holo::cli::add_launch_options(app, target);
    double timeout = 60;
    app.add_option("--timeout", timeout, "seconds for each exchange with the launcher (default 60)")
        ->check(holo::cli::positive_seconds());
    app.require_subcommand(1);

    std::string node, key;
    std::vector<std::string> values;
    auto* list = holo::cli::add_verb(app, "list",
                                     "every parameter the launch sets for NODE, with its origin");
    list->add_option("NODE", node, "the node")->required();
    auto* get =
        holo::cli::add_verb(app, "get", "one parameter of NODE (a nested map: every key below it)");
    get->add_option("NODE", node, "the node")->required();
    get->add_option("KEY", key, "the parameter (dotted for nested maps: filter.sigma)")->required();
    auto* set =
        holo::cli::add_verb(app, "set", "change parameters of NODE: KEY VALUE, or KEY:=VALUE ...");
    set->add_option("NODE", node, "the node")->required();
    set->add_option("ASSIGNMENTS", values, "KEY VALUE, or one or more KEY:=VALUE")
        ->required()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);

    if (auto code = holo::cli::parse(app, argc, argv)) return *code;
    // A malformed assignment is a usage error whether or not a launch runs.
    std::string error;
    const auto words = *set ? assignments(values, error) : std::vector<std::string>{};
    if (*set && words.empty()) {
        std::fprintf(stderr, "holo param set: %s\nrun 'holo param set --help' for the usage\n",
                     error.c_str());
        return holo::cli::kExitUsage;
    }
    auto socket = holo::launch::select_socket(target.launch_name, target.socket);
    if (!socket) {
        std::fprintf(stderr, "holo param: %s\n", socket.error().message.c_str());
        return 1;
    }
    if (*list) return shown(ask(*socket, "params " + node, timeout));
    if (*get) return shown(ask(*socket, "params " + node + " " + key, timeout));

    std::string line = "restart " + node;
    for (const auto& w : words) line += " " + w;
    auto r = ask(*socket, line, timeout);
    if (!r) return shown(r);
    if (r->ok) {
        std::printf("%s: set %zu parameter(s) and restarted\n%s", node.c_str(), words.size(),
                    r->text.c_str());
        return 0;
    }
    // Refused: the launcher dropped the overrides; bring the node back with what it ran with
    // (unless it is not in the launch at all, or the launch is stopping).
    std::fprintf(stderr, "holo param set: %s refused the new value(s): %s", node.c_str(),
                 r->text.c_str());
    if (r->text.find("no node '") == std::string::npos &&
        r->text.find("shutting down") == std::string::npos) {
        auto back = ask(*socket, "start " + node, timeout);
        if (back && back->ok)
            std::fprintf(stderr, "holo param set: %s runs again with its previous parameters\n",
                         node.c_str());
        else
            std::fprintf(stderr, "holo param set: %s did not start again: %s", node.c_str(),
                         back ? back->text.c_str() : (back.error().message + "\n").c_str());
    }
    return 1;
}
