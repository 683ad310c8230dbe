#include "shared/testing/shm_prefix.hpp"

#include <unistd.h>

#include <filesystem>
#include <thread>

namespace holo::testing {

std::string unique_name(std::string_view test) {
    std::string s = "t";
    s += std::to_string(::getpid());
    s += '_';
    s += test;
    return s;
}

Result<NodeStatus> NodeStatus::create(std::string_view prefix, std::string_view node) {
    const std::string name = node_status::segment_name(prefix, node);
    auto m = shm::Mapping::create(name, node_status::segment_bytes());
    if (!m) return make_error("status segment {}: {}", name, m.error().message);
    auto* s = reinterpret_cast<node_status::Status*>(m->data());
    s->magic = node_status::kStatusMagic;
    s->version = node_status::kStatusVersion;
    const shm::ProcessId self = shm::self();
    s->launcher_pid = self.pid;
    s->launcher_start_ticks = self.start_ticks;
    NodeStatus out;
    out.map_ = std::move(*m);
    return out;
}

NodeStatus& NodeStatus::operator=(NodeStatus&& o) noexcept {
    if (this != &o) {
        if (map_.valid()) (void)shm::unlink(map_.name());
        map_ = std::move(o.map_);
    }
    return *this;
}

NodeStatus::~NodeStatus() {
    if (map_.valid()) (void)shm::unlink(map_.name());
}

bool NodeStatus::wait_for(node_status::State want, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (state() != want) {
        if (std::chrono::steady_clock::now() >= deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}

Result<void> wait_ready(NodeProcess& node, const NodeStatus& status, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (status.state() != node_status::State::kReady) {
        if (!node.running())
            return make_error("{} ended ({}) before it was ready; log:\n{}", node.program(), node.status().describe(),
                              tail(node.log()));
        if (std::chrono::steady_clock::now() >= deadline)
            return make_error("{} not ready after {} ms (state {}); log:\n{}", node.program(), timeout.count(),
                              uint32_t(status.state()), tail(node.log()));
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return ok();
}

Result<RunningNode> RunningNode::start(const ShmPrefix& prefix, std::string_view exe, std::string_view node,
                                       std::vector<std::string> args, SpawnOptions options,
                                       std::chrono::milliseconds ready_timeout) {
    RunningNode n;
    auto status = prefix.create_status(node);
    if (!status) return status.error();
    n.status_ = std::move(*status);
    if (options.log.empty() && !options.quiet) {
        n.log_dir_ = std::make_unique<TempDir>(std::string(node) + "_log");
        options.log = n.log_dir_->file(std::string(node) + ".log");
    }
    std::vector<std::string> argv = {exe.starts_with('/') ? std::string(exe) : bin(exe),     "--name", std::string(node), "--prefix", prefix.str(),
                                     "--status", n.status_.name()};
    argv.insert(argv.end(), std::make_move_iterator(args.begin()), std::make_move_iterator(args.end()));
    auto p = NodeProcess::spawn(std::move(argv), std::move(options));
    if (!p) return p.error();
    n.process_ = std::move(*p);
    if (auto r = wait_ready(n.process_, n.status_, ready_timeout); !r) return r.error();
    return n;
}

std::vector<std::string> shm_entries(std::string_view prefix) {
    // "<kind>.<prefix>.<rest>" with a kind that holds no dot: "holo" (rings), "holo-node" (status).
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(shm::kShmDir, ec)) {
        const std::string n = e.path().filename().string();
        const size_t dot = n.find('.');
        if (dot == std::string::npos || n.size() <= dot + 1 + prefix.size() + 1) continue;
        if (n.compare(dot + 1, prefix.size(), prefix) == 0 && n[dot + 1 + prefix.size()] == '.') out.push_back("/" + n);
    }
    return out;
}

ShmPrefix::ShmPrefix(std::string_view test) : prefix_(unique_name(test)) { remove_all(); }

Result<void> ShmPrefix::create_ring(const ring::TopicSpec& spec) const {
    if (auto r = ring::create_segment(prefix_, spec); !r)
        return make_error("ring {} under prefix {}: {}", spec.topic, prefix_, r.error().message);
    return ok();
}

Result<NodeStatus> ShmPrefix::create_status(std::string_view node) const { return NodeStatus::create(prefix_, node); }

std::vector<std::string> ShmPrefix::entries() const { return shm_entries(prefix_); }

size_t ShmPrefix::remove_all() const {
    const auto names = entries();
    for (const auto& n : names) (void)shm::unlink(n);
    return names.size();
}

}  // namespace holo::testing
