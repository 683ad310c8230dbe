#pragma once
// The launcher's control socket: a Unix stream socket per running launch, for `holo node ...` and
// `holo topic ...`. It lives in a directory only the user can enter (0700:
// $XDG_RUNTIME_DIR/holo, else /tmp/holo-$UID) and is itself 0600, so only the user who started
// the launch can restart or stop its nodes.
//
// Protocol: the client connects, writes one request line ("list", "restart relay rate_hz:=5",
// ...), and reads the reply until the server closes: a first line "OK" or "ERR", then text.
// A request that changes a node (restart, stop, start) is answered once the change is done (the
// node is ready again, or stopped) or has failed.

#include <string>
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

}  // namespace holo::launch
