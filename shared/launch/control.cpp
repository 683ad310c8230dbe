#include "shared/launch/control.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

namespace holo::launch {

namespace fs = std::filesystem;

Result<std::string> control_dir() {
    const char* xdg = std::getenv("XDG_RUNTIME_DIR");
    const std::string dir = xdg && *xdg ? std::string(xdg) + "/holo" : fmt::format("/tmp/holo-{}", getuid());
    if (mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
        return make_error("{}: cannot create control directory: {}", dir, std::strerror(errno));
    struct stat st {};
    if (lstat(dir.c_str(), &st) != 0) return make_error("{}: {}", dir, std::strerror(errno));
    if (!S_ISDIR(st.st_mode)) return make_error("{}: exists and is not a directory", dir);
    if (st.st_uid != getuid()) return make_error("{}: owned by uid {}, not by you (uid {})", dir, st.st_uid, getuid());
    if ((st.st_mode & 077) != 0)
        return make_error("{}: has mode {:o}; the control directory must be 0700 (chmod 700 {})", dir,
                          st.st_mode & 0777, dir);
    return dir;
}

Result<std::string> socket_path_for(const std::string& launch_name) {
    auto dir = control_dir();
    if (!dir) return dir.error();
    std::string p = *dir + "/" + launch_name + ".sock";
    if (p.size() >= sizeof(sockaddr_un::sun_path)) return make_error("control socket path too long: {}", p);
    return p;
}

std::vector<std::string> list_sockets() {
    std::vector<std::string> out;
    auto dir = control_dir();
    if (!dir) return out;
    std::error_code ec;
    for (fs::directory_iterator it(*dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".sock") out.push_back(it->path().string());
    std::sort(out.begin(), out.end());
    return out;
}

namespace {

/// Connects without blocking past `timeout_s`: a launcher that is stopped (SIGSTOP) or whose
/// listen backlog is full makes a blocking connect(2) on a Unix socket wait forever; a
/// non-blocking one fails with EAGAIN, and we retry until the deadline.
int connect_to(const std::string& path, double timeout_s = 2.0) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
        int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        if (fd < 0) return -1;
        if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) return fd;
        const int e = errno;
        close(fd);
        if (e != EAGAIN || std::chrono::steady_clock::now() >= deadline) {
            errno = e == EAGAIN ? ETIMEDOUT : e;
            return -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

/// Milliseconds left until `deadline` (0 when passed).
int ms_left(std::chrono::steady_clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    return left.count() > 0 ? static_cast<int>(std::min<int64_t>(left.count(), 1 << 30)) : 0;
}

}  // namespace

std::vector<std::string> remove_stale_sockets() {
    std::vector<std::string> removed;
    for (const auto& s : list_sockets()) {
        const int fd = connect_to(s, 0.5);
        if (fd >= 0) {
            close(fd);
            continue;
        }
        if (errno == ECONNREFUSED && ::unlink(s.c_str()) == 0) removed.push_back(s);
    }
    return removed;
}

Result<std::string> select_socket(const std::string& launch_name, const std::string& socket_path) {
    if (!socket_path.empty()) return socket_path;
    if (!launch_name.empty()) return socket_path_for(launch_name);
    std::vector<std::string> live;
    for (const auto& s : list_sockets()) {
        int fd = connect_to(s, 0.5);
        if (fd >= 0) {
            close(fd);
            live.push_back(s);
        }
    }
    if (live.size() == 1) return live[0];
    if (live.empty()) return make_error("no running launch found (start one with `holo launch FILE.yaml`)");
    std::string names;
    for (const auto& s : live) names += "\n  " + fs::path(s).stem().string() + "  (" + s + ")";
    return make_error("{} launches are running; pick one with --launch NAME or --socket PATH:{}", live.size(), names);
}

Result<int> listen_control(const std::string& path) {
    if (path.size() >= sizeof(sockaddr_un::sun_path)) return make_error("control socket path too long: {}", path);
    struct stat st {};
    if (lstat(path.c_str(), &st) == 0) {
        int fd = connect_to(path, 0.5);
        if (fd >= 0) {
            close(fd);
            return make_error("{}: a launch of this name is already running (its control socket answers); "
                              "pass --name to run another", path);
        }
        ::unlink(path.c_str());  // stale: its launcher died without cleaning up
    }
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) return make_error("control socket: {}", std::strerror(errno));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    // Created 0600 from the start: the umask applies to bind's file.
    const mode_t old = umask(0177);
    const int rc = bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    umask(old);
    if (rc != 0 || listen(fd, 128) != 0) {
        const int e = errno;
        close(fd);
        return make_error("{}: cannot listen: {}", path, std::strerror(e));
    }
    chmod(path.c_str(), 0600);
    return fd;
}

Result<Reply> request(const std::string& socket_path, const std::string& line, double timeout_s) {
    // One deadline for the whole exchange (connect, send, reply): a launcher that is stopped or
    // busy cannot hold the client past its --timeout.
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
    int fd = connect_to(socket_path, timeout_s);
    if (fd < 0) return make_error("{}: cannot connect: {} (is the launch running?)", socket_path, std::strerror(errno));
    std::string msg = line + "\n";
    size_t off = 0;
    while (off < msg.size()) {
        const ssize_t n = write(fd, msg.data() + off, msg.size() - off);
        if (n > 0) {
            off += static_cast<size_t>(n);
            continue;
        }
        if (n < 0 && (errno == EINTR || errno == EAGAIN)) {
            pollfd p{fd, POLLOUT, 0};
            if (ms_left(deadline) > 0 && poll(&p, 1, ms_left(deadline)) >= 0) continue;
        }
        const int e = n < 0 && errno != EAGAIN ? errno : ETIMEDOUT;
        close(fd);
        return make_error("{}: cannot send the request: {}", socket_path, std::strerror(e));
    }
    shutdown(fd, SHUT_WR);
    std::string out;
    char buf[4096];
    while (true) {
        const int left = ms_left(deadline);
        if (left <= 0) {
            close(fd);
            return make_error("{}: no complete reply within {} s", socket_path, timeout_s);
        }
        pollfd p{fd, POLLIN, 0};
        const int rc = poll(&p, 1, left);
        if (rc < 0 && errno != EINTR) break;
        if (rc <= 0) continue;  // timed out or interrupted: the deadline check above decides
        const ssize_t n = read(fd, buf, sizeof(buf));
        if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (n <= 0) break;
        out.append(buf, static_cast<size_t>(n));
    }
    close(fd);
    Reply r;
    const size_t nl = out.find('\n');
    const std::string first = out.substr(0, nl);
    if (first != "OK" && first != "ERR") return make_error("{}: malformed reply '{}'", socket_path, first);
    r.ok = first == "OK";
    r.text = nl == std::string::npos ? "" : out.substr(nl + 1);
    return r;
}

// ---- ControlServer ----

void ControlServer::add_poll_fds(std::vector<pollfd>& fds) const {
    if (listen_fd_ >= 0) fds.push_back({listen_fd_, POLLIN, 0});
    for (const auto& [fd, c] : clients_) {
        if (c.handed_off) continue;  // nothing to do until the caller replies
        fds.push_back({fd, static_cast<short>(c.replying ? POLLOUT : POLLIN), 0});
    }
}

void ControlServer::accept_all(double now_s) {
    while (listen_fd_ >= 0) {
        const int cfd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (cfd < 0) return;
        clients_[cfd] = Client{};
        clients_[cfd].deadline = now_s + kRequestTimeoutS;
        // The 0700 directory already keeps other users out; check the peer anyway.
        ucred cred{};
        socklen_t len = sizeof(cred);
        if (getsockopt(cfd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0 || cred.uid != getuid())
            reply(cfd, false, "permission denied: only the user who started the launch may control it", now_s);
        else if (clients_.size() > kMaxClients)
            reply(cfd, false, fmt::format("too many control clients ({} open); try again", kMaxClients), now_s);
    }
}

void ControlServer::read_from(int fd, Client& c, std::vector<std::pair<int, std::string>>& lines, double now_s) {
    char buf[4096];
    bool eof = false;
    while (true) {
        const ssize_t n = read(fd, buf, sizeof(buf));
        if (n > 0) {
            c.in.append(buf, static_cast<size_t>(n));
            if (c.in.size() > kMaxRequestBytes) break;
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        eof = n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK);
        break;
    }
    const size_t nl = c.in.find('\n');
    if (nl != std::string::npos || eof || c.in.size() > kMaxRequestBytes) {
        if (c.in.size() > kMaxRequestBytes && nl == std::string::npos) {
            c.in.clear();
            c.handed_off = true;
            return reply(fd, false, fmt::format("request longer than {} bytes", kMaxRequestBytes), now_s);
        }
        std::string line = c.in.substr(0, nl);
        c.in.clear();
        c.handed_off = true;
        lines.emplace_back(fd, std::move(line));
    }
}

bool ControlServer::flush(int fd, Client& c) {
    while (c.sent < c.out.size()) {
        const ssize_t n = send(fd, c.out.data() + c.sent, c.out.size() - c.sent, MSG_NOSIGNAL);
        if (n > 0) {
            c.sent += static_cast<size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        return !(n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK));  // error: done with it
    }
    return true;
}

void ControlServer::drop(int fd) {
    close(fd);
    clients_.erase(fd);
}

std::vector<std::pair<int, std::string>> ControlServer::service(const std::vector<pollfd>& fds, double now_s) {
    std::vector<std::pair<int, std::string>> lines;
    for (const pollfd& p : fds) {
        if (!p.revents) continue;
        if (p.fd == listen_fd_) {
            accept_all(now_s);
            continue;
        }
        auto it = clients_.find(p.fd);
        if (it == clients_.end() || it->second.handed_off) continue;
        Client& c = it->second;
        if (c.replying) {
            if (flush(p.fd, c)) drop(p.fd);
        } else {
            read_from(p.fd, c, lines, now_s);
        }
    }
    for (auto it = clients_.begin(); it != clients_.end();) {
        const Client& c = it->second;
        if (!c.handed_off && now_s > c.deadline) {
            close(it->first);  // no request line in time, or a reply nobody takes
            it = clients_.erase(it);
        } else {
            ++it;
        }
    }
    return lines;
}

void ControlServer::reply(int id, bool ok, const std::string& text, double now_s) {
    auto it = clients_.find(id);
    if (it == clients_.end()) return;
    Client& c = it->second;
    c.out = std::string(ok ? "OK\n" : "ERR\n") + text + (text.empty() || text.back() == '\n' ? "" : "\n");
    c.sent = 0;
    c.replying = true;
    c.handed_off = false;
    c.deadline = now_s + kReplyTimeoutS;
    if (flush(id, c)) drop(id);
}

void ControlServer::close_all() {
    for (const auto& [fd, c] : clients_) close(fd);
    clients_.clear();
    if (listen_fd_ >= 0) close(listen_fd_);
    listen_fd_ = -1;
}

}  // namespace holo::launch
