#pragma once
// Shared memory a test owns: a shm prefix unique to the test process and test, the rings and node
// status segments the test creates under it (as a launcher would), and the removal of every
// segment under the prefix when the test ends, however it ends (an ASSERT that returns early, a
// node that created rings of its own). Prefixes unique per process keep `ctest -j` safe.
//
// Thread-safety: a ShmPrefix is owned by one thread; a NodeStatus is read by any thread (its
// fields are the atomics of shared/node/status.hpp).

#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/result.hpp"
#include "shared/node/status.hpp"
#include "shared/ring/ring.hpp"
#include "shared/shm/shm.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/temp_dir.hpp"

namespace holo::testing {

/// "t<pid>_<test>": unique to this process and `test` (A-Z a-z 0-9 _ - only in `test`), usable
/// as a shm prefix, a launch name and in a socket or file name.
std::string unique_name(std::string_view test);

/// A node's status segment created by the test, marked as a launcher marks it (magic, version,
/// and this process as the launcher, so a later launch reclaims it if this test is killed).
/// Unlinked when the NodeStatus goes, as a launcher removes it when it stops.
class NodeStatus {
public:
    static Result<NodeStatus> create(std::string_view prefix, std::string_view node);

    NodeStatus() = default;
    NodeStatus(NodeStatus&&) noexcept = default;
    NodeStatus& operator=(NodeStatus&& o) noexcept;
    ~NodeStatus();

    const std::string& name() const { return map_.name(); }
    node_status::Status& operator*() const { return *status(); }
    node_status::Status* operator->() const { return status(); }
    node_status::State state() const { return node_status::State(status()->state.load()); }
    /// Polls until the node reports `state`; false after `timeout`.
    bool wait_for(node_status::State state, std::chrono::milliseconds timeout) const;

private:
    node_status::Status* status() const { return reinterpret_cast<node_status::Status*>(map_.data()); }
    shm::Mapping map_;
};

class ShmPrefix {
public:
    /// unique_name(test) as the prefix; segments left under it by an earlier run are removed.
    explicit ShmPrefix(std::string_view test);
    ~ShmPrefix() { remove_all(); }
    ShmPrefix(const ShmPrefix&) = delete;
    ShmPrefix& operator=(const ShmPrefix&) = delete;

    const std::string& str() const { return prefix_; }

    /// ring::create_segment under this prefix.
    Result<void> create_ring(const ring::TopicSpec& spec) const;
    /// A status segment for `node` under this prefix (what the node's --status names).
    Result<NodeStatus> create_status(std::string_view node) const;
    std::string status_name(std::string_view node) const { return node_status::segment_name(prefix_, node); }

    /// Names (with the leading '/') of every shm object under this prefix: ring segments
    /// ("/holo.<prefix>.<topic>") and node status segments ("/holo-node.<prefix>.<node>").
    std::vector<std::string> entries() const;
    /// Unlinks them all; how many there were.
    size_t remove_all() const;

private:
    std::string prefix_;
};

/// Waits until `node` reports ready in `status`; fails early, with the node's log tail, if it exits.
Result<void> wait_ready(NodeProcess& node, const NodeStatus& status,
                        std::chrono::milliseconds timeout = std::chrono::seconds(10));

/// A node binary run by hand under a ShmPrefix, as a launcher runs it: its status segment created
/// first, then `bin(exe) --name <node> --prefix <prefix> --status <segment> <args...>` (`exe` as
/// given when it is an absolute path); start()
/// returns once the node reports ready (or an error with the node's log tail). Without a log in
/// `options` (and not quiet) the node's output goes to a log file in a TempDir of its own.
class RunningNode {
public:
    static Result<RunningNode> start(const ShmPrefix& prefix, std::string_view exe, std::string_view node,
                                     std::vector<std::string> args, SpawnOptions options = {},
                                     std::chrono::milliseconds ready_timeout = std::chrono::seconds(10));

    NodeProcess& process() { return process_; }
    const NodeStatus& status() const { return status_; }
    /// The node's output so far (process().log()).
    std::string log() const { return process_.log(); }

private:
    // Destroyed in reverse: the process is stopped first, then its status segment and log go.
    std::unique_ptr<TempDir> log_dir_;
    NodeStatus status_;
    NodeProcess process_;
};

/// The entries() of any prefix (for prefixes a launcher under test owns).
std::vector<std::string> shm_entries(std::string_view prefix);

}  // namespace holo::testing
