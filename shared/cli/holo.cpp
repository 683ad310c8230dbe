// holo: the command-line entry point. `holo VERB args...` runs `holo-VERB args...` from the
// directory this program lives in, so each component ships its own verb (holo-launch,
// holo-node, holo-topic, ...). `holo --help` lists every holo-* executable found there, with the
// one-line summary below for the verbs the project ships (a verb added without one is listed too).

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

std::string self_dir() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
    if (n <= 0) return ".";
    std::string p(buf, static_cast<size_t>(n));
    return p.substr(0, p.find_last_of('/'));
}

std::vector<std::string> verbs(const std::string& dir) {
    std::vector<std::string> out;
    if (DIR* d = opendir(dir.c_str())) {
        while (dirent* e = readdir(d)) {
            const std::string name = e->d_name;
            if (name.rfind("holo-", 0) != 0 || name.size() <= 5) continue;
            if (access((dir + "/" + name).c_str(), X_OK) == 0) out.push_back(name.substr(5));
        }
        closedir(d);
    }
    std::sort(out.begin(), out.end());
    return out;
}

struct Summary {
    const char* verb;
    const char* what;
};
constexpr Summary kSummaries[] = {
    {"bag", "record, play, inspect, verify and recover MCAP bags of ring topics"},
    {"calibrate", "a camera's pose from images of a calibration board, written into the exhibit"},
    {"eval", "score methods against path-traced ground truth: Tables 1-3, sweeps, stability"},
    {"launch", "start a launch file's node graph and supervise it (--check validates only)"},
    {"node", "list, describe, restart, stop and start the nodes of a running launch"},
    {"param", "list, get and set a running node's parameters (set: a hot restart with the override)"},
    {"scene", "exhibits: check, render camera frames, fill the frame cache, ground truth, panorama"},
    {"topic", "list rings, describe one, measure its rate and bandwidth, print its messages' fields"},
    {"zed2", "list connected ZED2 cameras, read a factory calibration file"},
};

const char* summary(const std::string& verb) {
    for (const auto& s : kSummaries)
        if (verb == s.verb) return s.what;
    return "";
}

int help(const std::string& dir, FILE* to, int code) {
    std::fprintf(to, "usage: holo VERB [args...]   (runs %s/holo-VERB; `holo VERB --help` for its usage)\nverbs:\n",
                 dir.c_str());
    for (const auto& v : verbs(dir)) std::fprintf(to, "  %-10s %s\n", v.c_str(), summary(v));
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string dir = self_dir();
    if (argc < 2) return help(dir, stderr, 2);
    const std::string verb = argv[1];
    if (verb == "--help" || verb == "-h" || verb == "help") return help(dir, stdout, 0);
    if (verb == "--complete") {  // the verbs, for bash completion (shared/cli/completion/holo.bash)
        for (const auto& v : verbs(dir)) std::printf("%s\n", v.c_str());
        return 0;
    }
    if (verb.find('/') != std::string::npos || verb[0] == '-') {
        std::fprintf(stderr, "holo: '%s' is not a verb\n", verb.c_str());
        return help(dir, stderr, 2);
    }
    const std::string exe = dir + "/holo-" + verb;
    if (access(exe.c_str(), X_OK) != 0) {
        std::fprintf(stderr, "holo: unknown verb '%s' (no %s)\n", verb.c_str(), exe.c_str());
        return help(dir, stderr, 2);
    }
    std::vector<char*> args;
    std::string a0 = "holo-" + verb;
    args.push_back(a0.data());
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    execv(exe.c_str(), args.data());
    std::fprintf(stderr, "holo: cannot run %s: %s\n", exe.c_str(), std::strerror(errno));
    return 127;
}
