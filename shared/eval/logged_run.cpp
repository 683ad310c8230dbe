#include "shared/eval/logged_run.hpp"

#include <csignal>
#include <deque>
#include <fstream>

#include "shared/process/process.hpp"

namespace holo::eval {
namespace fs = std::filesystem;
namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }
}  // namespace

void install_stop_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop != 0; }

std::string tail_of(const fs::path& file, int lines) {
    std::ifstream f(file);
    std::deque<std::string> last;
    std::string line;
    while (std::getline(f, line)) {
        last.push_back(line);
        if (int(last.size()) > lines) last.pop_front();
    }
    std::string out;
    for (const auto& l : last) out += "    " + l + "\n";
    return out;
}

Result<void> run(const std::vector<std::string>& argv, const fs::path& log,
                 std::chrono::milliseconds timeout, const std::vector<std::string>& extra_env) {
    process::SpawnOptions o;
    o.argv = argv;
    o.env = extra_env;
    o.log_to(log, /*append=*/true);
    auto c = process::spawn(o);
    if (!c) return c.error();
    const pid_t pid = c->pid();
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    process::ExitStatus s;
    while ((s = c->wait_for(std::chrono::milliseconds(100))).running()) {
        // A long stage gives way to a stop request (Ctrl-C on holo eval) instead of running on.
        if (std::chrono::steady_clock::now() >= deadline || (stop_requested() && timeout > std::chrono::seconds(30))) {
            c->terminate(std::chrono::seconds(2));
            return make_error("{} (pid {}) still running after {} ms; log {}:\n{}", argv[0], pid, timeout.count(),
                              log.string(), tail_of(log));
        }
    }
    if (s.shell_code() != 0)
        return make_error("{} exited with {}; log {}:\n{}", argv[0], s.shell_code(), log.string(), tail_of(log));
    return ok();
}

}  // namespace holo::eval
