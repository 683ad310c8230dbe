#include "shared/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "msgs/render.hpp"
#include "shared/launch/control.hpp"
#include "shared/launch/introspect.hpp"
#include "shared/log/log.hpp"
#include "shared/node/status.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"

namespace holo::launch {

namespace {

double now_s() { return static_cast<double>(shm::now_ns()) * 1e-9; }

void write_all(int fd, const std::string& s) {
    size_t off = 0;
    while (off < s.size()) {
        const ssize_t n = write(fd, s.data() + off, s.size() - off);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return;
        off += static_cast<size_t>(n);
    }
}

enum class ChildState { kPending, kStarting, kRunning, kBackoff, kStopping, kStopped, kFailed, kExited };

const char* state_name(ChildState s) {
    switch (s) {
        case ChildState::kPending: return "pending";
        case ChildState::kStarting: return "starting";
        case ChildState::kRunning: return "running";
        case ChildState::kBackoff: return "backoff";
        case ChildState::kStopping: return "stopping";
        case ChildState::kStopped: return "stopped";
        case ChildState::kFailed: return "failed";
        case ChildState::kExited: return "exited";
    }
    return "?";
}

std::string describe_status(int status) {
    if (WIFEXITED(status)) {
        const int c = WEXITSTATUS(status);
        if (c == kExitConfig) return fmt::format("exit code {} (bad configuration)", c);
        if (c == kExitResource) return fmt::format("exit code {} (resource failure)", c);
        if (c == kExitDataError) return fmt::format("exit code {} (damaged input data)", c);
        return fmt::format("exit code {}", c);
    }
    if (WIFSIGNALED(status)) return fmt::format("signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
    return fmt::format("status {}", status);
}

struct Child {
    NodeDecl decl;
    std::vector<std::string> overrides;  ///< key:=value from `holo node restart`, kept across restarts
    ChildState state = ChildState::kPending;
    pid_t pid = 0;
    int out_fd = -1, err_fd = -1;
    std::string out_buf, err_buf;
    int params_fd = -1;  ///< memfd snapshot of the params file (the node reads /proc/self/fd/3)
    int restarts = 0;
    int consecutive_crashes = 0;
    std::deque<double> crash_times;
    double next_start_at = 0;
    double started_at = 0;
    double kill_at = 0;  ///< SIGKILL deadline while stopping
    bool user_stop = false;     ///< stopped by request: do not respawn
    bool restart_pending = false;
    bool watchdog_fired = false;  ///< being killed by the watchdog (no heartbeat)
    double watchdog_silent_s = 0; ///< how long the heartbeat had been silent when it fired
    /// The overrides before a `holo node restart NAME key:=value`, restored when the node does not
    /// come up with the new ones (a bad override is not kept for later restarts).
    std::optional<std::vector<std::string>> prev_overrides;
    int last_status = 0;
    std::string reason;         ///< why the node is failed (or why it last died), for `holo node list`
    /// It failed for good while the launch ran (not while it stopped): the launch's exit code is 1.
    bool failed_while_running = false;
    std::string status_name;
    shm::Mapping status_map;
    node_status::Status* status = nullptr;
    uint64_t rate_frames = 0;
    double rate_t = 0;
    double rate_hz = 0;
};

struct Pending {
    int fd;
    size_t child;
    enum Kind { kReady, kStopped } kind;
    double deadline;
};

/// Snapshot of a params file into a memfd, so a restart without --reload-params runs with the
/// file as it was at launch while --reload-params takes the current one.
Result<int> snapshot_params(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return make_error("{}: cannot read params file", path);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    int fd = memfd_create("holo-params", MFD_CLOEXEC);
    if (fd < 0) return make_error("memfd_create: {}", std::strerror(errno));
    write_all(fd, text);
    return fd;
}

/// Magic, version and this launcher's identity (the mark reclaim_stale_launches reads).
void init_status(node_status::Status& s) {
    s.magic = node_status::kStatusMagic;
    s.version = node_status::kStatusVersion;
    const shm::ProcessId self = shm::self();
    s.launcher_pid = self.pid;
    s.launcher_start_ticks = self.start_ticks;
}

class Supervisor {
public:
    Supervisor(LaunchModel model, const SupervisorOptions& o) : model_(std::move(model)), opt_(o) {
        if (opt_.prefix.empty()) opt_.prefix = default_prefix(model_.name);
    }

    int run() {
        if (auto r = setup(); !r) {
            log::error("{}", r.error().message);
            cleanup();
            return 1;
        }
        log::info("launch '{}' running: {} nodes, {} topics, shm prefix '{}', control socket {}", model_.name,
                  children_.size(), model_.topics.size(), opt_.prefix, opt_.socket_path);
        if (opt_.duration_s > 0) stop_at_ = now_s() + opt_.duration_s;
        loop();
        cleanup();
        // A node that failed for good (a start failure, a configuration error, the respawn cap)
        // makes the launch's exit code 1, however the launch ended: a script or a test that runs
        // an exhibit learns that it did not run whole.
        std::string failed;
        for (const auto& c : children_)
            if (c->failed_while_running) failed += fmt::format("{}{} ({})", failed.empty() ? "" : ", ", c->decl.name, c->reason);
        if (!failed.empty()) exit_code_ = 1;
        if (failed.empty())
            log::info("launch '{}' stopped", model_.name);
        else
            log::error("launch '{}' stopped with failed nodes: {}", model_.name, failed);
        return exit_code_;
    }

private:
    Result<void> setup() {
        if (opt_.socket_path.empty()) {
            auto p = socket_path_for(model_.name);
            if (!p) return p.error();
            opt_.socket_path = *p;
        }
        auto lfd = listen_control(opt_.socket_path);
        if (!lfd) return lfd.error();
        control_ = std::make_unique<ControlServer>(*lfd);
        own_socket_ = true;

        // Topics: slot count default from the readers, space check, then create.
        for (auto& t : model_.topics) {
            ring::TopicSpec spec;
            spec.topic = t.name;
            spec.slot_size = t.slot_size;
            spec.slot_count = slot_count(model_, t);
            spec.type = type_of(t);
            specs_.push_back(spec);
        }
        // Status segments and rings of other launches whose launcher was SIGKILLed.
        for (const auto& n : reclaim_stale_launches()) log::info("removed {}, left by a dead launch", n);
        if (auto r = ring::check_shm_space(specs_); !r) return r.error();
        // Segments of this prefix left by a dead launch that this launch does not declare.
        if (auto stale = ring::list_topics(opt_.prefix)) {
            for (const auto& s : *stale)
                if (!shm::alive(s.owner_pid, 0) && !s.writer_alive) {
                    log::info("removing stale segment {} (owner pid {} is gone)", s.segment, s.owner_pid);
                    (void)ring::remove_segment(opt_.prefix, s.topic);
                }
        }
        for (const auto& spec : specs_) {
            if (auto r = ring::create_segment(opt_.prefix, spec, model_.shm_access); !r)
                return make_error("topic {}: {}", spec.topic, r.error().message);
            created_.push_back(spec.topic);
        }
        // No live launch owns this prefix now (create_segment would have refused): status
        // segments of the prefix are ours to replace.
        if (auto old = shm::list(fmt::format("holo-node.{}.", opt_.prefix)))
            for (const auto& n : *old) (void)shm::unlink(n);
        for (auto& n : model_.nodes) {
            auto c = std::make_unique<Child>();
            c->decl = n;
            c->status_name = node_status::segment_name(opt_.prefix, n.name);
            auto m = shm::Mapping::create(c->status_name, node_status::segment_bytes(), nullptr, model_.shm_access);
            if (!m) return make_error("node {}: status segment: {}", n.name, m.error().message);
            c->status_map = std::move(m).value();
            c->status = reinterpret_cast<node_status::Status*>(c->status_map.data());
            init_status(*c->status);
            if (!n.params_file.empty()) {
                auto fd = snapshot_params(n.params_file);
                if (!fd) return make_error("node {}: {}", n.name, fd.error().message);
                c->params_fd = *fd;
            }
            lockstep_run_ = lockstep_run_ || n.lockstep;
            children_.push_back(std::move(c));
        }
        find_upstream();

        sigset_t set;
        sigemptyset(&set);
        for (int s : {SIGINT, SIGTERM, SIGCHLD, SIGHUP}) sigaddset(&set, s);
        sigprocmask(SIG_BLOCK, &set, &old_mask_);
        signal(SIGPIPE, SIG_IGN);
        sig_fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
        if (sig_fd_ < 0) return make_error("signalfd: {}", std::strerror(errno));
        return ok();
    }

    /// upstream_[i]: the nodes that write the topics node i reads (for `starved`).
    void find_upstream() {
        std::map<std::string, size_t> writer;
        for (size_t i = 0; i < children_.size(); ++i)
            for (const auto& b : bindings(children_[i]->decl))
                if (b.port.direction == PortDirection::kOut) writer.emplace(b.topic, i);
        upstream_.assign(children_.size(), {});
        for (size_t i = 0; i < children_.size(); ++i)
            for (const auto& b : bindings(children_[i]->decl)) {
                auto it = b.port.direction == PortDirection::kIn ? writer.find(b.topic) : writer.end();
                if (it != writer.end() && it->second != i &&
                    std::find(upstream_[i].begin(), upstream_[i].end(), it->second) == upstream_[i].end())
                    upstream_[i].push_back(it->second);
            }
    }

    ring::TypeId type_of(const TopicDecl& t) const {
        for (const auto& n : model_.nodes)
            for (const auto& b : bindings(n))
                if (b.topic == t.name && b.known_type && b.port.type_name == t.type)
                    return {b.port.type_name, b.port.version, b.port.type_hash};
        for (const auto& n : model_.nodes)
            if (n.timing_topic == t.name) return ring::type_id<msgs::NodeTiming>();
        if (auto m = message_type(t.type)) return {m->type_name, m->version, m->type_hash};
        return {t.type, 0, 0};
    }

    void cleanup() {
        for (auto& c : children_) {
            if (c->out_fd >= 0) close(c->out_fd);
            if (c->err_fd >= 0) close(c->err_fd);
            if (c->params_fd >= 0) close(c->params_fd);
            c->status_map = shm::Mapping();
            (void)shm::unlink(c->status_name);
        }
        for (const auto& t : created_) (void)ring::remove_segment(opt_.prefix, t);
        created_.clear();
        pending_.clear();
        if (control_) control_->close_all();
        if (own_socket_) ::unlink(opt_.socket_path.c_str());
        own_socket_ = false;
        if (sig_fd_ >= 0) close(sig_fd_);
        sig_fd_ = -1;
    }

    // ---- children ----

    void spawn(size_t i) {
        Child& c = *children_[i];
        const NodeDecl& n = c.decl;
        std::vector<std::string> args =
            node_command(n, opt_.prefix, c.status_name, c.params_fd >= 0 ? "/proc/self/fd/3" : "", c.overrides);

        // A fresh status record: the node fills it in.
        node_status::clear_for_start(*c.status);
        init_status(*c.status);

        int out[2] = {-1, -1}, err[2] = {-1, -1};
        if (pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0) {
            log::error("node {}: pipe: {}", n.name, std::strerror(errno));
            for (int fd : {out[0], out[1], err[0], err[1]})
                if (fd >= 0) close(fd);
            schedule_respawn_or_fail(i, "could not create pipes");
            return;
        }
        process::SpawnOptions so;
        so.argv = std::move(args);
        so.stdin_null = true;
        so.stdout_to = process::Output::descriptor(out[1]);
        so.stderr_to = process::Output::descriptor(err[1]);
        if (c.params_fd >= 0) so.fds = {{c.params_fd, 3}};
        so.new_process_group = true;  // terminal Ctrl-C goes to the launcher, which stops nodes in order
        so.parent_death_signal = SIGTERM;
        // SIGTERM/SIGINT stay blocked across exec: run_node unblocks them once its handlers
        // are in place, so a stop during start-up is a clean stop, not death by default action.
        sigset_t child_mask = old_mask_;
        sigaddset(&child_mask, SIGTERM);
        sigaddset(&child_mask, SIGINT);
        so.signal_mask = child_mask;
        so.default_signals = {SIGPIPE};
        auto child = process::spawn(so);
        if (!child) {
            log::error("node {}: {}", n.name, child.error().message);
            close(out[0]); close(out[1]); close(err[0]); close(err[1]);
            schedule_respawn_or_fail(i, "could not be started");
            if (c.state == ChildState::kBackoff) ++c.restarts;
            return;
        }
        // Reaped by reap() (waitpid(-1) on SIGCHLD) with every other node, not by the Child.
        const pid_t pid = child->detach();
        close(out[1]);
        close(err[1]);
        fcntl(out[0], F_SETFL, O_NONBLOCK);
        fcntl(err[0], F_SETFL, O_NONBLOCK);
        c.out_fd = out[0];
        c.err_fd = err[0];
        c.pid = pid;
        c.state = ChildState::kStarting;
        c.started_at = now_s();
        c.rate_frames = 0;
        c.rate_t = c.started_at;
        c.rate_hz = 0;
        log::info("started {} (pid {})", n.name, pid);
    }

    /// A node reached a final state (exited, failed or gave up): `on_exit: shutdown` ends the
    /// launch, and so does any node failing for good in a lockstep run (a node of the launch reads
    /// in lockstep): there every node is on the frames' path, and the run could only wait out its
    /// caller's timeout.
    void finished(size_t i) {
        Child& c = *children_[i];
        if (shutting_down_) return;
        const bool failed = c.state == ChildState::kFailed;
        if (c.decl.shutdown_on_exit) {
            if (failed) exit_code_ = 1;
            begin_shutdown(fmt::format("{} {} and has on_exit: shutdown", c.decl.name, failed ? "failed" : "exited"));
        } else if (failed && lockstep_run_) {
            exit_code_ = 1;
            begin_shutdown(fmt::format("{} failed in a lockstep run ({})", c.decl.name, c.reason));
        }
    }

    /// Final state kFailed with `reason` (shown by `holo node list`, logged).
    void fail(size_t i, const std::string& reason, const std::string& answer_text) {
        Child& c = *children_[i];
        c.state = ChildState::kFailed;
        c.reason = reason;
        c.failed_while_running = c.failed_while_running || !shutting_down_;
        answer_pending(i, false, answer_text);
        finished(i);
    }

    void schedule_respawn_or_fail(size_t i, const std::string& why) {
        Child& c = *children_[i];
        const RespawnPolicy& p = c.decl.respawn;
        if (shutting_down_) {
            log::info("{} {} while the launch stops", c.decl.name, why);
            return fail(i, why, fmt::format("{} {}", c.decl.name, why));
        }
        if (!p.enabled) {
            log::error("{} {}; not respawned (respawn: false)", c.decl.name, why);
            return fail(i, why, fmt::format("{} {}", c.decl.name, why));
        }
        const double t = now_s();
        c.crash_times.push_back(t);
        while (!c.crash_times.empty() && c.crash_times.front() < t - p.window_s) c.crash_times.pop_front();
        if (static_cast<int>(c.crash_times.size()) > p.max_restarts) {
            log::error("{} {}: {} crashes within {} s, more than respawn_max {}; giving up", c.decl.name, why,
                       c.crash_times.size(), p.window_s, p.max_restarts);
            return fail(i, fmt::format("{}; gave up after {} restarts", why, c.restarts),
                        fmt::format("{} gave up after {} restarts ({})", c.decl.name, c.restarts, why));
        }
        ++c.consecutive_crashes;
        const double delay = std::min(p.max_delay_s, p.delay_s * std::pow(2.0, c.consecutive_crashes - 1));
        c.next_start_at = t + delay;
        c.state = ChildState::kBackoff;
        log::warn("{} {}; respawning in {:.2f} s (restart {} of at most {} per {} s)", c.decl.name, why, delay,
                  c.crash_times.size(), p.max_restarts, p.window_s);
    }

    void on_exit(size_t i, int status) {
        Child& c = *children_[i];
        drain(c, true);
        if (c.out_fd >= 0) close(c.out_fd);
        if (c.err_fd >= 0) close(c.err_fd);
        c.out_fd = c.err_fd = -1;
        c.pid = 0;
        c.last_status = status;
        std::string how = describe_status(status);
        if (c.watchdog_fired)
            how = fmt::format("killed by the watchdog: no heartbeat for {:.1f} s, watchdog_s {}; {}", c.watchdog_silent_s,
                              c.decl.watchdog_s, how);
        if (WIFEXITED(status) && WEXITSTATUS(status) == kExitStartFailed) how = start_failure(c, how);
        const bool was_killed_by_watchdog = c.watchdog_fired;
        const bool was_ready = c.state == ChildState::kRunning || was_killed_by_watchdog;
        c.watchdog_fired = false;
        // The overrides of a `holo node restart NAME key:=value` stay only once a process started
        // with them was ready. The exit of the process being replaced keeps them pending; a process
        // started with them that ends before ready puts back the ones it ran with before, so a bad
        // override does not stick to every later start.
        if (c.prev_overrides && c.state == ChildState::kStarting) {
            log::warn("{}: the overrides of its last restart are dropped (it {} before ready)", c.decl.name, how);
            c.overrides = *c.prev_overrides;
            c.prev_overrides.reset();
        } else if (!c.restart_pending) {
            c.prev_overrides.reset();
        }
        if (c.restart_pending && !shutting_down_) {
            log::info("{} exited ({}) for a restart", c.decl.name, how);
            c.restart_pending = false;
            ++c.restarts;
            spawn(i);
            return;
        }
        if (c.user_stop || shutting_down_) {
            log::info("{} stopped ({})", c.decl.name, how);
            c.state = ChildState::kStopped;
            answer_pending(i, true, fmt::format("{} stopped ({})", c.decl.name, how));
            return;
        }
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !was_killed_by_watchdog) {
            log::info("{} exited ({})", c.decl.name, how);
            c.state = ChildState::kExited;
            answer_pending(i, false, fmt::format("{} exited ({})", c.decl.name, how));
            finished(i);
            return;
        }
        if (WIFEXITED(status) && WEXITSTATUS(status) == kExitDataError) {
            log::error("{} exited: its input data is damaged ({}); not respawning (it would meet the same damage)",
                       c.decl.name, how);
            return fail(i, "damaged input data (see the launch log)",
                        fmt::format("{} failed: damaged input data (see the launch log)", c.decl.name));
        }
        if (WIFEXITED(status) && WEXITSTATUS(status) == kExitConfig) {
            log::error("{} exited with a configuration error ({}); not respawning (fix the params and `holo node start {}`)",
                       c.decl.name, how, c.decl.name);
            return fail(i, "configuration error (see the launch log)",
                        fmt::format("{} failed: configuration error (see the launch log)", c.decl.name));
        }
        // A node that ran a while before crashing starts its backoff over.
        if (was_ready && now_s() - c.started_at > c.decl.respawn.max_delay_s + 1.0) c.consecutive_crashes = 0;
        c.reason = WIFEXITED(status) && WEXITSTATUS(status) == kExitStartFailed ? how : fmt::format("died ({})", how);
        schedule_respawn_or_fail(i, c.reason);
        if (c.state == ChildState::kBackoff) ++c.restarts;
    }

    /// A node that declared its start-up failed (NodeContext::fail_start): its reason, from the
    /// status segment, before the next spawn clears it.
    std::string start_failure(const Child& c, const std::string& how) const {
        const auto* st = c.status;
        std::string reason(st->fail_reason, strnlen(st->fail_reason, sizeof(st->fail_reason)));
        if (st->state.load(std::memory_order_acquire) != static_cast<uint32_t>(node_status::State::kFailed) ||
            reason.empty())
            reason = "no reason recorded";
        return fmt::format("start failed: {} ({})", reason, how);
    }

    void drain(Child& c, bool final) {
        pump(c.out_fd, c.out_buf, c.decl.name, final);
        pump(c.err_fd, c.err_buf, c.decl.name, final);
    }

    /// Reads what a node wrote and forwards it line by line, each line "[node] text" in one write.
    void pump(int fd, std::string& buf, const std::string& name, bool final) {
        if (fd < 0) return;
        char tmp[8192];
        while (true) {
            const ssize_t n = read(fd, tmp, sizeof(tmp));
            if (n > 0) {
                buf.append(tmp, static_cast<size_t>(n));
                continue;
            }
            if (n < 0 && errno == EINTR) continue;
            break;
        }
        size_t start = 0;
        std::string outb;
        while (true) {
            const size_t nl = buf.find('\n', start);
            if (nl == std::string::npos) break;
            outb += fmt::format("[{}] {}\n", name, std::string_view(buf).substr(start, nl - start));
            start = nl + 1;
        }
        buf.erase(0, start);
        if ((final || buf.size() > 16384) && !buf.empty()) {
            outb += fmt::format("[{}] {}\n", name, buf);
            buf.clear();
        }
        // Lines go out one write each so they never interleave with the launcher's own.
        size_t s = 0;
        while (s < outb.size()) {
            const size_t e = outb.find('\n', s);
            write_all(1, outb.substr(s, e - s + 1));
            s = e + 1;
        }
    }

    void reap() {
        while (true) {
            int status = 0;
            const pid_t pid = waitpid(-1, &status, WNOHANG);
            if (pid <= 0) return;
            for (size_t i = 0; i < children_.size(); ++i)
                if (children_[i]->pid == pid) on_exit(i, status);
        }
    }

    bool node_ready(const Child& c) const {
        return c.status->state.load(std::memory_order_acquire) == static_cast<uint32_t>(node_status::State::kReady);
    }

    /// SIGTERM grace of a watchdog kill: a hung node rarely handles SIGTERM (a stopped one never),
    /// so it gets less than a normal stop.
    double watchdog_grace_s() const { return std::min(opt_.stop_timeout_s, 2.0); }

    /// Heartbeat age of a node, seconds (its status segment; ticks in every loop iteration and in
    /// ring waits, shared/node).
    double silent_s(const Child& c, int64_t now_ns) const {
        const int64_t alive_ns = std::max(c.status->heartbeat_ns.load(std::memory_order_relaxed),
                                          c.status->busy_until_ns.load(std::memory_order_relaxed));
        return std::max(0.0, static_cast<double>(now_ns - alive_ns) * 1e-9);
    }

    /// The watchdog (as systemd's WatchdogSec): a ready node whose heartbeat is older than its
    /// `watchdog_s` is stopped (SIGTERM, SIGKILL after watchdog_grace_s) and then respawned by
    /// the respawn policy, as a crash.
    void watchdog(size_t i, double t) {
        Child& c = *children_[i];
        if (c.decl.watchdog_s <= 0 || c.state != ChildState::kRunning || c.pid <= 0) return;
        const double silent = silent_s(c, shm::now_ns());
        const double limit = std::max(c.decl.watchdog_s, frame_allowance_s(c));
        if (silent <= limit) return;
        log::error("{} (pid {}) is stalled: no heartbeat for {:.1f} s, more than {:.1f} s (watchdog_s {}; 3 frames "
                   "of {:.0f} ms); stopping it (SIGTERM, SIGKILL after {:.1f} s)", c.decl.name, c.pid, silent, limit,
                   c.decl.watchdog_s, frame_allowance_s(c) * 1000.0 / 3.0, watchdog_grace_s());
        c.watchdog_fired = true;
        c.watchdog_silent_s = silent;
        kill(c.pid, SIGTERM);
        kill(c.pid, SIGCONT);  // a stopped node then sees the SIGTERM and can stop cleanly
        c.state = ChildState::kStopping;
        c.kill_at = t + watchdog_grace_s();
    }

    void stop_child(size_t i) {
        Child& c = *children_[i];
        if (c.pid > 0) {
            kill(c.pid, SIGTERM);
            c.kill_at = now_s() + opt_.stop_timeout_s;
            c.state = ChildState::kStopping;
        }
    }

    // ---- control ----

    /// Queues the reply to control client `fd`; never blocks (ControlServer).
    void answer(int fd, bool okv, const std::string& text) { control_->reply(fd, okv, text, now_s()); }

    void answer_pending(size_t child, bool okv, const std::string& text) {
        for (auto it = pending_.begin(); it != pending_.end();) {
            if (it->child == child) {
                answer(it->fd, okv, text);
                it = pending_.erase(it);
            } else {
                ++it;
            }
        }
    }

    int find_child(const std::string& name) const {
        for (size_t i = 0; i < children_.size(); ++i)
            if (children_[i]->decl.name == name) return static_cast<int>(i);
        return -1;
    }

    /// The state `holo node list` shows: the supervisor's, or `stalled` (heartbeat older than
    /// kStallS or the node's watchdog_s), or `starved` when an input's writer is not delivering.
    std::string shown_state(size_t i, int64_t now_ns) const {
        const Child& c = *children_[i];
        if (c.state != ChildState::kRunning) return state_name(c.state);
        if (silent_s(c, now_ns) > stall_after_s(c)) return "stalled";
        if (!starved_by(i, now_ns).empty()) return "starved";
        return "running";
    }

    /// Three of the node's own frames (its last or mean spin time, whichever is longer): a node
    /// that beats once per frame is silent that long without being stuck. A frame that is slow on a
    /// loaded machine (a lockstep render at 4x supersampling beside other runs) therefore does not
    /// count as a hang; a node that stops beating altogether still does.
    static double frame_allowance_s(const Child& c) {
        const double ms = std::max(c.status->total_mean_ms.load(std::memory_order_relaxed),
                                   c.status->total_last_ms.load(std::memory_order_relaxed));
        return std::isfinite(ms) && ms > 0 ? 3.0 * ms / 1000.0 : 0.0;
    }

    static double stall_after_s(const Child& c) {
        constexpr double kStallS = 5.0;
        return std::max(c.decl.watchdog_s > 0 ? std::min(kStallS, c.decl.watchdog_s) : kStallS, frame_allowance_s(c));
    }

    /// "camera_driver2 failed" when an input of node i comes from a node that is not delivering
    /// (failed, stalled, backing off, stopped, exited), following starved writers upstream to the
    /// first one that is not; empty when every input's writer runs.
    std::string starved_by(size_t i, int64_t now_ns, int depth = 0) const {
        if (depth > static_cast<int>(children_.size())) return {};  // a cycle of running nodes
        for (const size_t w : upstream_[i]) {
            const Child& c = *children_[w];
            if (c.state == ChildState::kStarting && c.restarts == 0) continue;  // not up yet: no starvation
            if (c.state != ChildState::kRunning) return fmt::format("{} {}", c.decl.name, state_name(c.state));
            if (silent_s(c, now_ns) > stall_after_s(c)) return fmt::format("{} stalled", c.decl.name);
            if (auto up = starved_by(w, now_ns, depth + 1); !up.empty()) return up;
        }
        return {};
    }

    /// The last column of `holo node list`: why a node is failed, starved or backing off.
    std::string detail(size_t i, const std::string& shown, int64_t now_ns) const {
        const Child& c = *children_[i];
        if (shown == "failed") return fmt::format("failed: {}", c.reason);
        if (shown == "starved") return fmt::format("starved ({})", starved_by(i, now_ns));
        if (shown == "stalled") return fmt::format("stalled: no heartbeat for {:.1f} s", silent_s(c, now_ns));
        if (shown == "backoff") return fmt::format("backoff: {}", c.reason);
        if (shown == "running") return node_status::read_note(*c.status);
        return {};
    }


    std::string node_list(bool verbose) const {
        std::string out = fmt::format("{:<20} {:<9} {:>8} {:>8} {:>9} {:>10} {:>8} {:>9}  {:<24} {}\n", "NAME", "STATE",
                                      "PID", "RESTARTS", "RATE_HZ", "FRAMES", "DROPPED", "STEP_MS", "EXECUTABLE", "DETAIL");
        const int64_t now = shm::now_ns();
        for (size_t i = 0; i < children_.size(); ++i) {
            const auto& c = children_[i];
            const auto* s = c->status;
            const std::string state = shown_state(i, now);
            out += fmt::format("{:<20} {:<9} {:>8} {:>8} {:>9.1f} {:>10} {:>8} {:>9.3f}  {:<24} {}\n", c->decl.name, state,
                               c->pid, c->restarts, c->rate_hz, s->frames.load(), s->dropped.load() + s->exceptions.load(),
                               s->total_mean_ms.load(), c->decl.executable, detail(i, state, now));
            if (verbose) out += node_details(*c);
        }
        return out;
    }

    std::string node_details(const Child& c) const {
        std::string out;
        const auto* s = c.status;
        const uint32_t steps = std::min<uint32_t>(s->step_count.load(std::memory_order_acquire), node_status::kMaxSteps);
        for (uint32_t k = 0; k < steps; ++k)
            out += fmt::format("    step {:<24} last {:9.3f} ms  mean {:9.3f} ms\n", s->step_name[k],
                               s->step_last_ms[k].load(), s->step_mean_ms[k].load());
        const uint32_t ports = std::min<uint32_t>(s->port_count.load(std::memory_order_acquire), node_status::kMaxPorts);
        for (uint32_t k = 0; k < ports; ++k) {
            const auto& p = s->ports[k];
            out += fmt::format("    port {:<12} {:<3} {:<28} count {:>10}  {} {:>8}  rejected {}\n", p.name,
                               p.direction ? "out" : "in", p.topic, p.count.load(), p.direction ? "no_slot" : "skipped",
                               p.missed.load(), p.rejected.load());
        }
        if (c.state == ChildState::kFailed || c.state == ChildState::kExited)
            out += fmt::format("    last exit: {}\n", describe_status(c.last_status));
        return out;
    }

    std::string topic_list() {
        // FAULTS: corrupt records the readers refused (shared/ring: a frame is never delivered torn).
        std::string out = fmt::format("{:<28} {:<20} {:>10} {:>5} {:>8} {:>10} {:>8} {:>7} {:>8} {:>6}\n", "TOPIC", "TYPE",
                                      "SLOT", "SLOTS", "WRITER", "PUBLISHED", "RATE_HZ", "READERS", "MISSED", "FAULTS");
        for (const auto& t : model_.topics) {
            auto s = ring::topic_stats(opt_.prefix, t.name);
            if (!s) {
                out += fmt::format("{:<28} {}\n", t.name, s.error().message);
                continue;
            }
            out += fmt::format("{:<28} {:<20} {:>10} {:>5} {:>8} {:>10} {:>8.1f} {:>7} {:>8} {:>6}\n", t.name, s->type.name,
                               s->slot_size, s->slot_count, s->writer_alive ? std::to_string(s->writer_pid) : "-",
                               s->published, topic_rate_[t.name], s->readers_attached, s->missed, s->reader_faults);
        }
        return out;
    }

    /// One request line of control client `fd` (ControlServer read it without blocking).
    void handle_request(int fd, const std::string& line) {
        std::istringstream words(line);
        std::vector<std::string> w;
        for (std::string x; words >> x;) w.push_back(x);
        if (w.empty()) return answer(fd, false, "empty request");
        const std::string& verb = w[0];
        if (verb == "info") {
            return answer(fd, true, fmt::format("name {}\nprefix {}\nfile {}\npid {}\n", model_.name, opt_.prefix,
                                                model_.file, getpid()));
        }
        if (verb == "list") return answer(fd, true, node_list(w.size() > 1 && w[1] == "-v"));
        if (verb == "topics") return answer(fd, true, topic_list());
        if (verb == "topic") {
            if (w.size() != 2) return answer(fd, false, "topic needs a topic name");
            return answer_result(fd, topic_info(w[1]));
        }
        if (verb == "node" || verb == "params") {
            if (w.size() < 2 || w.size() > 3 || (verb == "node" && w.size() != 2))
                return answer(fd, false, fmt::format("{} needs a node name{}", verb, verb == "params" ? " (and a key)" : ""));
            const int ci = find_child(w[1]);
            if (ci < 0) return answer(fd, false, no_such_node(w[1]));
            if (verb == "node") return answer_result(fd, node_info(static_cast<size_t>(ci)));
            return answer_result(fd, node_params_text(static_cast<size_t>(ci), w.size() == 3 ? w[2] : ""));
        }
        if (verb == "shutdown") {
            answer(fd, true, "stopping");
            begin_shutdown("shutdown requested");
            return;
        }
        if (verb != "restart" && verb != "stop" && verb != "start")
            return answer(fd, false, fmt::format("unknown request '{}'; expected info, list, topics, topic, node, params, "
                                                 "restart, stop, start, shutdown", verb));
        if (w.size() < 2) return answer(fd, false, fmt::format("{} needs a node name", verb));
        const int ci = find_child(w[1]);
        if (ci < 0) return answer(fd, false, no_such_node(w[1]));
        if (shutting_down_) return answer(fd, false, "the launch is shutting down");
        Child& c = *children_[static_cast<size_t>(ci)];
        if (verb == "stop") {
            if (c.pid <= 0) {
                c.user_stop = true;
                if (c.state == ChildState::kBackoff || c.state == ChildState::kPending) c.state = ChildState::kStopped;
                return answer(fd, true, fmt::format("{} is not running ({})", c.decl.name, state_name(c.state)));
            }
            c.user_stop = true;
            stop_child(static_cast<size_t>(ci));
            pending_.push_back({fd, static_cast<size_t>(ci), Pending::kStopped, now_s() + opt_.stop_timeout_s + 5});
            return;
        }
        // restart / start: apply overrides and --reload-params, then (re)start and answer when ready.
        bool reload = false;
        std::vector<std::string> overrides;
        for (size_t k = 2; k < w.size(); ++k) {
            if (w[k] == "--reload-params") reload = true;
            else if (w[k].find(":=") != std::string::npos && w[k].find(":=") > 0) overrides.push_back(w[k]);
            else return answer(fd, false, fmt::format("expected key:=value or --reload-params, found '{}'", w[k]));
        }
        if (reload) {
            if (auto r = reload_params(c); !r) return answer(fd, false, r.error().message);
        }
        if (!overrides.empty()) c.prev_overrides = c.overrides;
        for (const auto& o : overrides) {
            const std::string key = o.substr(0, o.find(":="));
            std::erase_if(c.overrides, [&](const std::string& x) { return x.substr(0, x.find(":=")) == key; });
            c.overrides.push_back(o);
        }
        c.user_stop = false;
        c.consecutive_crashes = 0;
        c.crash_times.clear();
        pending_.push_back({fd, static_cast<size_t>(ci), Pending::kReady, now_s() + c.decl.ready_timeout_s + opt_.stop_timeout_s + 5});
        if (c.pid > 0) {
            if (verb == "start") {
                pending_.pop_back();
                return answer(fd, true, fmt::format("{} is already running (pid {})", c.decl.name, c.pid));
            }
            c.restart_pending = true;
            stop_child(static_cast<size_t>(ci));
        } else {
            if (verb == "restart") ++c.restarts;
            spawn(static_cast<size_t>(ci));
        }
    }

    std::string no_such_node(const std::string& name) const {
        std::string names;
        for (const auto& c : children_) names += (names.empty() ? "" : ", ") + c->decl.name;
        return fmt::format("no node '{}' in launch '{}' (nodes: {})", name, model_.name, names);
    }

    void answer_result(int fd, const Result<std::string>& r) {
        answer(fd, r.ok(), r ? r.value() : r.error().message);
    }

    /// The params file as the node reads it: the snapshot taken at launch or --reload-params.
    std::string params_snapshot(const Child& c) const {
        std::string text;
        if (c.params_fd < 0) return text;
        char buf[4096];
        for (off_t at = 0;;) {
            const ssize_t n = pread(c.params_fd, buf, sizeof(buf), at);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            text.append(buf, static_cast<size_t>(n));
            at += n;
        }
        return text;
    }

    /// `holo param get NODE [KEY]`: the values the node runs with that the launch sets (params
    /// file, launch file, overrides), each with its origin. A key nothing sets is an error naming
    /// where the default is documented: the node alone knows its defaults.
    Result<std::string> node_params_text(size_t i, const std::string& key) const {
        const Child& c = *children_[i];
        auto p = node_params(c.decl, params_snapshot(c), c.overrides);
        if (!p) return p.error();
        const auto lines = select_params(param_lines(*p), key);
        if (lines.empty() && !key.empty())
            return make_error("{}: parameter '{}' is not set by {}{} or an override; the node uses its default "
                              "(nodes/{}/README.md lists them)",
                              c.decl.name, key, model_.file,
                              c.decl.params_file.empty() ? "" : fmt::format(", {}", c.decl.params_file_shown),
                              c.decl.executable);
        return format_params(lines);
    }

    /// `holo node info NAME`: what the node is, its state, its topics and its parameters.
    Result<std::string> node_info(size_t i) const {
        const Child& c = *children_[i];
        const int64_t now = shm::now_ns();
        const std::string state = shown_state(i, now);
        std::string out = fmt::format("name: {}\nexecutable: {} ({})\nstate: {}\npid: {}\nrestarts: {}\n", c.decl.name,
                                      c.decl.executable, c.decl.exe_path, state, c.pid, c.restarts);
        if (const std::string d = detail(i, state, now); !d.empty()) out += fmt::format("detail: {}\n", d);
        out += fmt::format("respawn: {}\nwatchdog_s: {}\nlockstep: {}\ndeclared_at: {}\n",
                           c.decl.respawn.enabled ? "true" : "false", c.decl.watchdog_s, c.decl.lockstep ? "true" : "false",
                           c.decl.loc.str());
        const auto* s = c.status;
        out += fmt::format("rate_hz: {:.1f}\nframes: {}\ndropped: {}\n", c.rate_hz, s->frames.load(),
                           s->dropped.load() + s->exceptions.load());
        for (const bool publishers : {true, false}) {
            out += publishers ? "publishers:\n" : "subscribers:\n";
            for (const auto& b : bindings(c.decl))
                if ((b.port.direction == PortDirection::kOut) == publishers)
                    out += fmt::format("  {}: {} ({})\n", b.topic, b.port.type_name, b.who);
        }
        if (!c.decl.timing_topic.empty()) out += fmt::format("  {}: holo/NodeTiming (timing)\n", c.decl.timing_topic);
        out += "parameters:\n";
        auto p = node_params(c.decl, params_snapshot(c), c.overrides);
        if (!p) return p.error();
        for (const auto& l : param_lines(*p)) out += fmt::format("  {}: {}  # {}\n", l.key, l.value, l.origin);
        return out;
    }

    /// `holo topic info NAME`: its type and ring, who writes and who reads it.
    Result<std::string> topic_info(const std::string& name) {
        auto st = ring::topic_stats(opt_.prefix, name);
        if (!st) return st.error();
        std::string out = fmt::format("topic: {}\ntype: {} (version {}, hash {:016x})\nslot_size: {}\nslots: {}\n"
                                      "published: {}\nrate_hz: {:.1f}\nwriter_pid: {}\nreaders_attached: {}\n"
                                      "missed: {}\nfaults: {}\n",
                                      name, st->type.name, st->type.version, st->type.hash, st->slot_size, st->slot_count,
                                      st->published, topic_rate_[name], st->writer_alive ? std::to_string(st->writer_pid) : "-",
                                      st->readers_attached, st->missed, st->reader_faults);
        for (const bool publishers : {true, false}) {
            size_t n = 0;
            std::string who;
            for (const auto& c : children_) {
                for (const auto& b : bindings(c->decl))
                    if (b.topic == name && (b.port.direction == PortDirection::kOut) == publishers) {
                        who += fmt::format("  {} ({})\n", c->decl.name, b.who);
                        ++n;
                    }
                if (publishers && c->decl.timing_topic == name) {
                    who += fmt::format("  {} (timing)\n", c->decl.name);
                    ++n;
                }
            }
            out += fmt::format("{}: {}\n{}", publishers ? "publisher_count" : "subscription_count", n, who);
        }
        return out;
    }

    Result<void> reload_params(Child& c) {
        LoadOptions lo;
        lo.arg_overrides = opt_.arg_overrides;
        lo.bin_dir = opt_.bin_dir;
        auto m = load(model_.file, lo);
        if (!m) return make_error("--reload-params: {}", m.error().message);
        for (const auto& n : m->nodes) {
            if (n.name != c.decl.name) continue;
            int fd = -1;
            if (!n.params_file.empty()) {
                auto f = snapshot_params(n.params_file);
                if (!f) return make_error("--reload-params: {}", f.error().message);
                fd = *f;
            }
            if (c.params_fd >= 0) close(c.params_fd);
            c.params_fd = fd;
            c.decl.params_file = n.params_file;
            c.decl.params_file_shown = n.params_file_shown;
            c.decl.param_args = n.param_args;
            c.overrides.clear();
            log::info("{}: params reloaded from {} and {}", c.decl.name, model_.file,
                      n.params_file.empty() ? "no params file" : n.params_file);
            return ok();
        }
        return make_error("--reload-params: node '{}' is no longer in {}", c.decl.name, model_.file);
    }

    // ---- loop ----

    void begin_shutdown(const std::string& why) {
        if (shutting_down_) return;
        shutting_down_ = true;
        log::info("stopping all nodes ({})", why);
        for (size_t i = children_.size(); i-- > 0;) {
            Child& c = *children_[i];
            if (c.pid > 0) stop_child(i);
            else if (c.state == ChildState::kBackoff || c.state == ChildState::kPending) c.state = ChildState::kStopped;
        }
        for (size_t i = 0; i < children_.size(); ++i) answer_pending(i, false, "the launch is shutting down");
    }

    bool any_alive() const {
        for (const auto& c : children_)
            if (c->pid > 0) return true;
        return false;
    }

    void tick() {
        const double t = now_s();
        if (!shutting_down_ && stop_at_ > 0 && t >= stop_at_) begin_shutdown(fmt::format("--duration {} s elapsed", opt_.duration_s));
        // Sequential start: the next node starts when the previous one is ready (or needs no wait).
        if (!shutting_down_) {
            if (waiting_ >= 0) {
                Child& w = *children_[static_cast<size_t>(waiting_)];
                if (w.state != ChildState::kStarting) waiting_ = -1;
                else if (t - w.started_at > w.decl.ready_timeout_s) {
                    log::warn("{} not ready after {} s (ready_timeout_s); starting the next nodes anyway", w.decl.name,
                              w.decl.ready_timeout_s);
                    waiting_ = -1;
                }
            }
            while (waiting_ < 0 && next_start_ < children_.size()) {
                const size_t i = next_start_++;
                if (children_[i]->state != ChildState::kPending) continue;
                spawn(i);
                if (children_[i]->decl.wait_ready && children_[i]->state == ChildState::kStarting)
                    waiting_ = static_cast<int>(i);
            }
            for (size_t i = 0; i < children_.size(); ++i)
                if (children_[i]->state == ChildState::kBackoff && t >= children_[i]->next_start_at) spawn(i);
        }
        for (size_t i = 0; i < children_.size(); ++i) {
            Child& c = *children_[i];
            if (c.state == ChildState::kStarting && c.pid > 0 && node_ready(c)) {
                c.state = ChildState::kRunning;
                c.prev_overrides.reset();  // the restart's overrides worked: they stay
                c.failed_while_running = false;  // up again (`holo node start`): no longer failed
                log::info("{} ready after {:.2f} s", c.decl.name, t - c.started_at);
                answer_pending(i, true, fmt::format("{} running (pid {})", c.decl.name, c.pid));
            }
            if (c.state == ChildState::kStopping && c.pid > 0 && t >= c.kill_at) {
                log::warn("{} did not stop within {:.1f} s of SIGTERM; sending SIGKILL", c.decl.name,
                          c.watchdog_fired ? watchdog_grace_s() : opt_.stop_timeout_s);
                kill(c.pid, SIGKILL);
                c.kill_at = t + 3600;
            }
            if (!shutting_down_) watchdog(i, t);
        }
        for (auto it = pending_.begin(); it != pending_.end();) {
            if (t > it->deadline) {
                answer(it->fd, false, fmt::format("{}: timed out", children_[it->child]->decl.name));
                it = pending_.erase(it);
            } else {
                ++it;
            }
        }
        if (t - last_rate_t_ >= 1.0) {
            const double dt = t - last_rate_t_;
            for (auto& c : children_) {
                const uint64_t f = c->status->frames.load();
                c->rate_hz = c->pid > 0 && f >= c->rate_frames ? static_cast<double>(f - c->rate_frames) / dt : 0.0;
                c->rate_frames = f;
            }
            for (const auto& tp : model_.topics) {
                auto s = ring::topic_stats(opt_.prefix, tp.name);
                if (!s) continue;
                uint64_t& last = topic_published_[tp.name];
                topic_rate_[tp.name] = last_rate_t_ > 0 && s->published >= last ? static_cast<double>(s->published - last) / dt : 0.0;
                last = s->published;
            }
            last_rate_t_ = t;
        }
    }

    /// poll() timeout: 2 ms while a node is starting (readiness is a status field in shared
    /// memory, not a descriptor; a node marks it and then logs "ready", and that line usually wakes
    /// us, but when it was not what woke us a restart's round trip took up to 50 ms more), else 50.
    int poll_timeout_ms() const {
        for (const auto& c : children_)
            if (c->state == ChildState::kStarting && c->pid > 0) return 2;
        return 50;
    }

    void handle_signals() {
        signalfd_siginfo si;
        while (read(sig_fd_, &si, sizeof(si)) == sizeof(si)) {
            if (si.ssi_signo != SIGCHLD)
                begin_shutdown(fmt::format("signal {}", strsignal(static_cast<int>(si.ssi_signo))));
        }
        reap();
    }

    // The loop never waits on anything but this poll(): signals (signalfd), node output (pipes)
    // and control clients (ControlServer, each with its own deadline) are all descriptors in it,
    // so neither a slow client nor a chatty node delays a respawn, the watchdog or a stop.
    void loop() {
        while (true) {
            tick();
            if (shutting_down_ && !any_alive()) break;
            std::vector<pollfd> fds;
            fds.push_back({sig_fd_, POLLIN, 0});
            std::vector<Child*> owners;
            for (auto& c : children_) {
                for (int fd : {c->out_fd, c->err_fd}) {
                    if (fd < 0) continue;
                    fds.push_back({fd, POLLIN, 0});
                    owners.push_back(c.get());
                }
            }
            const size_t control_at = fds.size();
            control_->add_poll_fds(fds);
            const int rc = poll(fds.data(), fds.size(), poll_timeout_ms());
            if (rc < 0 && errno != EINTR) {
                log::error("poll: {}", std::strerror(errno));
                begin_shutdown("poll failed");
            }
            // Signals first: a SIGINT or a death is handled before any client is served.
            if (rc > 0 && (fds[0].revents & POLLIN)) handle_signals();
            for (size_t k = 1; rc > 0 && k < control_at; ++k) {
                if (!(fds[k].revents & (POLLIN | POLLHUP))) continue;
                Child* c = owners[k - 1];
                if (fds[k].fd == c->out_fd) pump(c->out_fd, c->out_buf, c->decl.name, false);
                else if (fds[k].fd == c->err_fd) pump(c->err_fd, c->err_buf, c->decl.name, false);
            }
            // Always: it also closes clients whose deadline passed.
            std::vector<pollfd> control_fds(fds.begin() + static_cast<std::ptrdiff_t>(control_at), fds.end());
            if (rc <= 0)
                for (auto& p : control_fds) p.revents = 0;
            for (const auto& [fd, line] : control_->service(control_fds, now_s())) handle_request(fd, line);
        }
    }

    LaunchModel model_;
    SupervisorOptions opt_;
    std::vector<ring::TopicSpec> specs_;
    std::vector<std::string> created_;
    std::vector<std::unique_ptr<Child>> children_;
    std::vector<std::vector<size_t>> upstream_;
    std::vector<Pending> pending_;
    std::map<std::string, uint64_t> topic_published_;
    std::map<std::string, double> topic_rate_;
    sigset_t old_mask_{};
    int sig_fd_ = -1;
    std::unique_ptr<ControlServer> control_;
    bool own_socket_ = false;
    bool shutting_down_ = false;
    bool lockstep_run_ = false;  ///< a node reads in lockstep: any node failing for good ends the launch
    double stop_at_ = 0;
    double last_rate_t_ = 0;
    size_t next_start_ = 0;
    int waiting_ = -1;
    int exit_code_ = 0;
};

}  // namespace

std::vector<std::string> node_command(const NodeDecl& n, const std::string& prefix, const std::string& status_name,
                                      const std::string& params_path, const std::vector<std::string>& overrides) {
    std::vector<std::string> args = {n.exe_path, "--name", n.name, "--prefix", prefix};
    if (!status_name.empty()) args.insert(args.end(), {"--status", status_name});
    args.insert(args.end(), {"--log-level", n.log_level});
    if (!n.params_file.empty())
        args.insert(args.end(), {"--params-file", params_path.empty() ? n.params_file : params_path, "--params-name",
                                 n.params_file});
    args.insert(args.end(), n.param_args.begin(), n.param_args.end());
    for (const auto& r : n.remaps) args.insert(args.end(), {"--remap", r.port + ":=" + r.topic});
    if (n.lockstep) args.push_back("--lockstep");
    if (!n.timing_topic.empty()) args.insert(args.end(), {"--timing-topic", n.timing_topic});
    args.insert(args.end(), n.extra_args.begin(), n.extra_args.end());
    args.insert(args.end(), overrides.begin(), overrides.end());
    return args;
}

std::vector<std::string> reclaim_stale_launches() {
    std::vector<std::string> removed;
    auto names = shm::list("holo-node.");
    if (!names) return removed;
    std::set<std::string> prefixes;
    constexpr std::string_view kHead = "/holo-node.";
    for (const auto& name : *names) {
        {
            auto m = shm::Mapping::open(name, false);
            if (!m || m->size() < sizeof(node_status::Status)) continue;
            const auto* st = reinterpret_cast<const node_status::Status*>(m->data());
            // Another layout (an older build) or a segment still being set up: not ours to judge.
            if (st->magic != node_status::kStatusMagic || st->version != node_status::kStatusVersion ||
                st->launcher_pid <= 0)
                continue;
            if (shm::alive(st->launcher_pid, st->launcher_start_ticks)) continue;
            const int32_t node_pid = st->pid.load(std::memory_order_relaxed);
            if (node_pid > 0 && shm::alive(node_pid, 0)) continue;  // still stopping (it follows its launcher)
        }
        if (!shm::unlink(name)) continue;
        removed.push_back(name);
        if (name.size() <= kHead.size() || name.compare(0, kHead.size(), kHead) != 0) continue;
        const std::string rest = name.substr(kHead.size());
        const size_t dot = rest.rfind('.');
        if (dot != std::string::npos && dot > 0) prefixes.insert(rest.substr(0, dot));
    }
    // The rings of those launches: created by the dead launcher, no writer left.
    for (const auto& prefix : prefixes)
        if (auto topics = ring::list_topics(prefix))
            for (const auto& t : *topics)
                if (!shm::alive(t.owner_pid, 0) && !t.writer_alive && ring::remove_segment(prefix, t.topic))
                    removed.push_back(t.segment);
    return removed;
}

std::string default_prefix(const std::string& launch_name) {
    std::string p;
    for (char c : launch_name) p += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
    return p.empty() ? "launch" : p;
}

int supervise(LaunchModel model, const SupervisorOptions& options) {
    Supervisor s(std::move(model), options);
    return s.run();
}

}  // namespace holo::launch
