#pragma once
// The launcher's control socket: a Unix stream socket per running launch, for `holo node ...` and
// `holo topic ...`. It lives in a directory only the user can enter (0700:
// $XDG_RUNTIME_DIR/holo, else /tmp/holo-$UID) and is itself 0600, so only the user who started
// the launch can restart or stop its nodes.
//
// Protocol: the client connects, writes one request line ("list", "restart relay rate_hz:=5",
// ...), and reads the reply until the server closes: a first line "OK" or "ERR", then text.
// A request that changes a node (restart, stop, start) is answered once the change is done (the
// node is ready again, or stopped) or has failed. The requests (shared/launch/supervisor.cpp):
//   info                      the launch: name, prefix, file, pid
//   list [-v]                 the node table of `holo node list`
//   node NAME                 one node: executable, state, topics, parameters (`holo node info`)
//   params NAME [KEY]         the parameters the launch sets for it, with origins (`holo param`)
//   topics | topic NAME       every topic, or one with its writers and readers (`holo topic`)
//   restart NAME [key:=value ...] [--reload-params] | stop NAME | start NAME | shutdown

#include <poll.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/result.hpp"

namespace holo::launch {

/// $XDG_RUNTIME_DIR/holo or /tmp/holo-$UID, created 0700 if missing. Fails when it exists with
/// another owner or with group/other permissions.
Result<std::string> control_dir();

/// <control_dir>/<launch name>.sock
Result<std::string> socket_path_for(const std::string& launch_name);

/// Sockets of launches in control_dir() (paths), sorted.
std::vector<std::string> list_sockets();

/// Removes the sockets in control_dir() that nobody listens on (their launcher was SIGKILLed;
/// a connect is refused). A stopped but live launcher still accepts, so its socket stays.
/// Returns the paths removed.
std::vector<std::string> remove_stale_sockets();

/// Picks the socket: `socket_path` if given, else the launch named `launch_name`, else the only
/// running launch (an error listing them when there are several or none).
Result<std::string> select_socket(const std::string& launch_name, const std::string& socket_path);

/// Binds and listens (non-blocking fd). A stale socket file (nobody accepts) is replaced; a live
/// one is an error ("launch 'demo' is already running; pass --name").
Result<int> listen_control(const std::string& path);

struct Reply {
    bool ok = false;
    std::string text;
};
/// Sends one request and waits up to `timeout_s` for the whole reply.
Result<Reply> request(const std::string& socket_path, const std::string& line, double timeout_s = 30.0);

/// The launcher's end of the control socket. Nothing here blocks: the listening socket and every
/// client are non-blocking and multiplexed by the caller's poll(); each client has its own
/// deadline (kRequestTimeoutS to send its request line, kReplyTimeoutS to take its reply), after
/// which it is closed, so an idle or stuck client costs one descriptor and never delays the
/// caller's loop. At most kMaxClients are open at once; one more is refused with an error reply.
/// A client is named by an id (its descriptor) from request to reply; a reply to a client that
/// went away is dropped.
/// Thread-safety: one thread (the supervisor's loop).
class ControlServer {
public:
    static constexpr double kRequestTimeoutS = 1.0;
    static constexpr double kReplyTimeoutS = 5.0;
    static constexpr size_t kMaxClients = 256;
    static constexpr size_t kMaxRequestBytes = 65536;

    ControlServer() = default;
    explicit ControlServer(int listen_fd) : listen_fd_(listen_fd) {}
    ControlServer(const ControlServer&) = delete;
    ControlServer& operator=(const ControlServer&) = delete;
    ~ControlServer() { close_all(); }

    /// Appends what to wait for: the listening socket, then every client (read or write side).
    void add_poll_fds(std::vector<pollfd>& fds) const;
    /// After poll(): accepts new clients (peer uid checked), reads and writes what is ready, closes
    /// clients past their deadline. Returns the complete request lines as (client id, line); the
    /// caller answers each with reply(), now or later.
    std::vector<std::pair<int, std::string>> service(const std::vector<pollfd>& fds, double now_s);
    /// Queues the reply ("OK"/"ERR" line, then text) and closes the client once it is written.
    void reply(int id, bool ok, const std::string& text, double now_s);
    /// Clients open now (waiting for their request, their answer, or taking their reply).
    size_t clients() const { return clients_.size(); }
    /// Closes every client and the listening socket.
    void close_all();

private:
    struct Client {
        std::string in;
        std::string out;
        size_t sent = 0;
        bool replying = false;  ///< reply queued
        bool handed_off = false;  ///< request returned by service(), reply not queued yet
        double deadline = 0;
    };
    void accept_all(double now_s);
    void read_from(int fd, Client& c, std::vector<std::pair<int, std::string>>& lines, double now_s);
    /// Writes what the socket takes; true when the client is done (reply written or error).
    bool flush(int fd, Client& c);
    void drop(int fd);

    int listen_fd_ = -1;
    std::map<int, Client> clients_;
};

}  // namespace holo::launch
