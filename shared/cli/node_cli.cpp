// holo-node (`holo node`): lists, restarts, stops and starts the nodes of a running launch
// through its control socket (shared/launch/control.hpp).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "shared/launch/control.hpp"

namespace {

constexpr const char* kUsage =
    "usage: holo node list [-v]                                 state, pid, restarts, rates (-v: steps, ports)\n"
    "       holo node restart NAME [key:=value ...] [--reload-params]   restart one node; others keep running\n"
    "       holo node stop NAME | holo node start NAME\n"
    "       holo node launches                                   running launches and their sockets\n"
    "options (any verb): --launch NAME | --socket PATH  (default: the only running launch)\n"
    "                    --timeout S  (the whole exchange: connect, request, reply; default 60)\n"
    "list STATE: pending, starting, running, stalled (no heartbeat for 5 s, or the node's watchdog_s),\n"
    "starved (an input's writer is failed, stalled, backing off or stopped; DETAIL names it), backoff,\n"
    "stopping, stopped, exited, failed (DETAIL: why).\n";

}  // namespace

int main(int argc, char** argv) {
    std::string launch_name, socket;
    double timeout = 60;
    std::vector<std::string> words;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--launch" || a == "--socket" || a == "--timeout") && i + 1 < argc) {
            const std::string v = argv[++i];
            if (a == "--launch") launch_name = v;
            else if (a == "--socket") socket = v;
            else {
                char* end = nullptr;
                timeout = std::strtod(v.c_str(), &end);
                if (end == v.c_str() || *end || !(timeout > 0)) {
                    std::fprintf(stderr, "holo node: --timeout expects a positive number of seconds, found '%s'\n",
                                 v.c_str());
                    return 2;
                }
            }
        } else if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        } else {
            words.push_back(a);
        }
    }
    if (words.empty()) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    const std::string verb = words[0];
    if (verb == "launches") {
        for (const auto& s : holo::launch::list_sockets()) {
            auto r = holo::launch::request(s, "info", 2.0);
            std::printf("%-20s %s  %s\n", std::filesystem::path(s).stem().c_str(), s.c_str(),
                        r && r->ok ? "running" : "stale (no launcher answers)");
        }
        return 0;
    }
    std::string line;
    if (verb == "list") {
        line = "list";
        for (size_t i = 1; i < words.size(); ++i)
            if (words[i] == "-v") line += " -v";
            else {
                std::fprintf(stderr, "holo node list: unexpected '%s'\n", words[i].c_str());
                return 2;
            }
    } else if (verb == "restart" || verb == "stop" || verb == "start") {
        if (words.size() < 2) {
            std::fprintf(stderr, "holo node %s: needs a node name\n%s", verb.c_str(), kUsage);
            return 2;
        }
        if (verb != "restart" && words.size() > 2) {
            std::fprintf(stderr, "holo node %s: takes only a node name\n", verb.c_str());
            return 2;
        }
        for (const auto& w : words) line += (line.empty() ? "" : " ") + w;
    } else {
        std::fprintf(stderr, "holo node: unknown verb '%s'\n%s", verb.c_str(), kUsage);
        return 2;
    }
    auto path = holo::launch::select_socket(launch_name, socket);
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
