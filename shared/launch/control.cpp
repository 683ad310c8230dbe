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

int connect_to(const std::string& path) {
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
        const int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    return fd;
}

}  // namespace

Result<std::string> select_socket(const std::string& launch_name, const std::string& socket_path) {
    if (!socket_path.empty()) return socket_path;
    if (!launch_name.empty()) return socket_path_for(launch_name);
    std::vector<std::string> live;
    for (const auto& s : list_sockets()) {
        int fd = connect_to(s);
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
        int fd = connect_to(path);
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
    if (rc != 0 || listen(fd, 16) != 0) {
        const int e = errno;
        close(fd);
        return make_error("{}: cannot listen: {}", path, std::strerror(e));
    }
    chmod(path.c_str(), 0600);
    return fd;
}

Result<Reply> request(const std::string& socket_path, const std::string& line, double timeout_s) {
    int fd = connect_to(socket_path);
    if (fd < 0) return make_error("{}: cannot connect: {} (is the launch running?)", socket_path, std::strerror(errno));
    std::string msg = line + "\n";
    size_t off = 0;
    while (off < msg.size()) {
        const ssize_t n = write(fd, msg.data() + off, msg.size() - off);
        if (n <= 0) {
            close(fd);
            return make_error("{}: write failed: {}", socket_path, std::strerror(errno));
        }
        off += static_cast<size_t>(n);
    }
    shutdown(fd, SHUT_WR);
    std::string out;
    char buf[4096];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            close(fd);
            return make_error("{}: no complete reply within {} s", socket_path, timeout_s);
        }
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, static_cast<int>(left.count())) < 0 && errno != EINTR) break;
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

}  // namespace holo::launch
