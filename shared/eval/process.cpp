#include "shared/eval/process.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <deque>
#include <fstream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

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

Child& Child::operator=(Child&& o) noexcept {
    if (this != &o) {
        if (pid_ > 0) stop(SIGTERM, std::chrono::seconds(5));
        pid_ = o.pid_;
        code_ = o.code_;
        argv0_ = std::move(o.argv0_);
        o.pid_ = -1;
    }
    return *this;
}

Child::~Child() {
    if (pid_ > 0) stop(SIGTERM, std::chrono::seconds(5));
}

Result<Child> Child::spawn(const std::vector<std::string>& argv, const fs::path& log,
                           const std::vector<std::string>& extra_env) {
    if (argv.empty()) return make_error("spawn: empty command");
    std::error_code ec;
    if (log.has_parent_path()) fs::create_directories(log.parent_path(), ec);
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) return make_error("{}: cannot open log: {}", log.string(), std::strerror(errno));
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fd);
        return make_error("fork for {}: {}", argv[0], std::strerror(errno));
    }
    if (pid == 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
        for (const auto& e : extra_env) ::putenv(const_cast<char*>(e.c_str()));
        ::execv(args[0], args.data());
        std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
        ::_exit(127);
    }
    ::close(fd);
    Child c;
    c.pid_ = pid;
    c.argv0_ = argv[0];
    return c;
}

bool Child::exited() {
    if (pid_ <= 0) return true;
    int status = 0;
    pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == 0) return false;
    code_ = r == pid_ ? (WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)) : -1;
    pid_ = -1;
    return true;
}

Result<int> Child::wait(std::chrono::milliseconds timeout) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!exited()) {
        if (std::chrono::steady_clock::now() >= deadline || (stop_requested() && timeout > std::chrono::seconds(30)))
            return make_error("{} (pid {}) still running after {} ms", argv0_, pid_, timeout.count());
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return code_;
}

void Child::signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
}

int Child::stop(int first_signal, std::chrono::milliseconds grace) {
    if (pid_ <= 0) return code_;
    signal(first_signal);
    if (auto r = wait(grace); r) return *r;
    signal(SIGKILL);
    (void)wait(std::chrono::seconds(5));
    return code_;
}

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
    auto c = Child::spawn(argv, log, extra_env);
    if (!c) return c.error();
    auto code = c->wait(timeout);
    if (!code) {
        c->stop(SIGTERM, std::chrono::seconds(2));
        return make_error("{}; log {}:\n{}", code.error().message, log.string(), tail_of(log));
    }
    if (*code != 0)
        return make_error("{} exited with {}; log {}:\n{}", argv[0], *code, log.string(), tail_of(log));
    return ok();
}

}  // namespace holo::eval
