#include "nodes/compositor/graph_health.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "shared/node/status.hpp"
#include "shared/shm/shm.hpp"

namespace holo::compositor {

const char* condition_name(NodeCondition c) {
    switch (c) {
        case NodeCondition::kRunning: return "running";
        case NodeCondition::kStarting: return "starting";
        case NodeCondition::kGone: return "gone";
        case NodeCondition::kFailed: return "failed";
        case NodeCondition::kStalled: return "stalled";
        case NodeCondition::kStopping: return "stopping";
    }
    return "?";
}

namespace {

std::string bounded(const char* s, size_t n) { return std::string(s, strnlen(s, n)); }

bool process_alive(int32_t pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM); }

NodeHealth health_of(const std::string& name, const node_status::Status& st, int64_t now_ns) {
    NodeHealth h;
    h.name = name;
    const uint32_t ports = std::min<uint32_t>(st.port_count.load(std::memory_order_acquire),
                                              uint32_t(node_status::kMaxPorts));
    for (uint32_t i = 0; i < ports; ++i) {
        const node_status::PortCounters& p = st.ports[i];
        std::string topic = bounded(p.topic, sizeof(p.topic));
        if (topic.empty()) continue;
        (p.direction == 1 ? h.outputs : h.inputs).push_back(std::move(topic));
    }
    const auto state = node_status::State(st.state.load(std::memory_order_acquire));
    if (!process_alive(st.pid.load(std::memory_order_relaxed))) {
        h.condition = NodeCondition::kGone;
    } else if (state == node_status::State::kFailed) {
        h.condition = NodeCondition::kFailed;
    } else if (state == node_status::State::kStarting) {
        h.condition = NodeCondition::kStarting;
    } else if (state == node_status::State::kStopping) {
        h.condition = NodeCondition::kStopping;
    } else {
        const int64_t beat = std::max(st.heartbeat_ns.load(std::memory_order_relaxed),
                                      st.busy_until_ns.load(std::memory_order_relaxed));
        h.silent_s = beat > 0 ? double(now_ns - beat) * 1e-9 : 0.0;
        const double frame_ms = std::max(st.total_mean_ms.load(std::memory_order_relaxed),
                                         st.total_last_ms.load(std::memory_order_relaxed));
        const double allowance = std::isfinite(frame_ms) && frame_ms > 0 ? 3.0 * frame_ms / 1000.0 : 0.0;
        if (h.silent_s > std::max(kStallS, allowance)) h.condition = NodeCondition::kStalled;
    }
    return h;
}

}  // namespace

std::vector<NodeHealth> read_graph_health(std::string_view prefix, int64_t now_ns) {
    std::vector<NodeHealth> out;
    // Segment names are "/holo-node.<prefix>.<node>" (node_status::segment_name).
    const std::string head = node_status::segment_name(prefix, "");
    auto names = shm::list(std::string_view(head).substr(1));
    if (!names) return out;
    for (const std::string& seg : *names) {
        if (seg.size() <= head.size() || seg.compare(0, head.size(), head) != 0) continue;
        const std::string node = seg.substr(head.size());
        if (node.find('.') != std::string::npos) continue;  // another prefix that starts with ours
        auto m = shm::Mapping::open(seg, false);
        if (!m || m->size() < sizeof(node_status::Status)) continue;
        const auto* st = reinterpret_cast<const node_status::Status*>(m->data());
        if (st->magic != node_status::kStatusMagic || st->version != node_status::kStatusVersion) continue;
        out.push_back(health_of(node, *st, now_ns));
    }
    std::sort(out.begin(), out.end(), [](const NodeHealth& a, const NodeHealth& b) { return a.name < b.name; });
    return out;
}

namespace {

bool delivering(NodeCondition c) { return c == NodeCondition::kRunning; }

// The first node upstream of `i` that is not delivering, followed through running writers; -1
// when every writer runs. A writer still in its first start-up is no cause (the graph is coming
// up), as in the launcher.
int starved_by(const std::vector<NodeHealth>& nodes, const std::multimap<std::string, size_t>& writers, size_t i,
               std::vector<int>& seen) {
    if (seen[i]) return -1;  // a cycle of running nodes
    seen[i] = 1;
    for (const std::string& topic : nodes[i].inputs) {
        auto [b, e] = writers.equal_range(topic);
        for (auto it = b; it != e; ++it) {
            const size_t w = it->second;
            if (w == i) continue;
            if (nodes[w].condition == NodeCondition::kStarting) continue;
            if (!delivering(nodes[w].condition)) return int(w);
            if (int up = starved_by(nodes, writers, w, seen); up >= 0) return up;
        }
    }
    return -1;
}

std::string describe(const NodeHealth& n) {
    switch (n.condition) {
        case NodeCondition::kStalled: return fmt::format("{} stalled: no heartbeat for {:.1f} s", n.name, n.silent_s);
        case NodeCondition::kGone: return fmt::format("{} gone (died; respawning or failed)", n.name);
        case NodeCondition::kFailed: return fmt::format("{} failed: start-up failed", n.name);
        case NodeCondition::kStopping: return fmt::format("{} stopping", n.name);
        default: return {};
    }
}

}  // namespace

std::vector<std::string> health_lines(const std::vector<NodeHealth>& nodes) {
    std::multimap<std::string, size_t> writers;
    for (size_t i = 0; i < nodes.size(); ++i)
        for (const std::string& t : nodes[i].outputs) writers.emplace(t, i);
    std::vector<std::string> lines;
    for (size_t i = 0; i < nodes.size(); ++i) {
        const NodeHealth& n = nodes[i];
        if (std::string d = describe(n); !d.empty()) {
            lines.push_back(std::move(d));
            continue;
        }
        if (!delivering(n.condition)) continue;
        std::vector<int> seen(nodes.size(), 0);
        if (int w = starved_by(nodes, writers, i, seen); w >= 0)
            lines.push_back(fmt::format("{} starved ({} {})", n.name, nodes[size_t(w)].name,
                                        condition_name(nodes[size_t(w)].condition)));
    }
    return lines;
}

}  // namespace holo::compositor
