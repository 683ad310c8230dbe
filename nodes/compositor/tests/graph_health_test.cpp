// The overlay's view of the graph (graph_health): conditions read from real status segments, and
// starvation followed upstream as `holo node list` shows it.

#include "nodes/compositor/graph_health.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstring>

#include "shared/node/status.hpp"
#include "shared/shm/shm.hpp"

namespace holo::compositor {
namespace {

int64_t mono_ns() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

NodeHealth node(std::string name, NodeCondition c, std::vector<std::string> in, std::vector<std::string> out) {
    NodeHealth h;
    h.name = std::move(name);
    h.condition = c;
    h.silent_s = c == NodeCondition::kStalled ? 6.25 : 0.0;
    h.inputs = std::move(in);
    h.outputs = std::move(out);
    return h;
}

// camera -> subtractor -> merger -> tracer -> compositor, a second camera beside the first.
std::vector<NodeHealth> chain(NodeCondition merger) {
    return {node("camera_driver0", NodeCondition::kRunning, {}, {"cam0/rgbd"}),
            node("camera_driver1", NodeCondition::kRunning, {}, {"cam1/rgbd"}),
            node("background_subtractor0", NodeCondition::kRunning, {"cam0/rgbd"}, {"cam0/mask"}),
            node("point_cloud_merger", merger, {"cam0/mask", "cam1/rgbd"}, {"merger/cloud"}),
            node("reflection_tracer", NodeCondition::kRunning, {"merger/cloud", "cam0/mask"}, {"tracer/views"}),
            node("compositor", NodeCondition::kRunning, {"tracer/views", "timing/x"}, {"compositor/display"})};
}

TEST(GraphHealth, EveryNodeRunningGivesNoLine) { EXPECT_TRUE(health_lines(chain(NodeCondition::kRunning)).empty()); }

TEST(GraphHealth, AStalledNodeStarvesEveryNodeDownstreamAndNoneUpstream) {
    const auto lines = health_lines(chain(NodeCondition::kStalled));
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0], "point_cloud_merger stalled: no heartbeat for 6.2 s");
    EXPECT_EQ(lines[1], "reflection_tracer starved (point_cloud_merger stalled)");
    EXPECT_EQ(lines[2], "compositor starved (point_cloud_merger stalled)");
}

TEST(GraphHealth, AGoneOrFailedWriterIsNamedAsTheCause) {
    auto nodes = chain(NodeCondition::kRunning);
    nodes[2].condition = NodeCondition::kGone;  // background_subtractor0
    auto lines = health_lines(nodes);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0], "background_subtractor0 gone (died; respawning or failed)");
    EXPECT_EQ(lines[1], "point_cloud_merger starved (background_subtractor0 gone)");
    EXPECT_EQ(lines[3], "compositor starved (background_subtractor0 gone)");
    nodes[2].condition = NodeCondition::kFailed;
    lines = health_lines(nodes);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[2], "reflection_tracer starved (background_subtractor0 failed)");
}

TEST(GraphHealth, AWriterInItsFirstStartIsNoCauseAndACycleEnds) {
    auto nodes = chain(NodeCondition::kStarting);
    EXPECT_TRUE(health_lines(nodes).empty());
    // a -> b -> a, both running, plus a stalled writer behind neither: no line but its own.
    std::vector<NodeHealth> cycle = {node("a", NodeCondition::kRunning, {"b/out"}, {"a/out"}),
                                     node("b", NodeCondition::kRunning, {"a/out"}, {"b/out"}),
                                     node("c", NodeCondition::kStalled, {}, {"c/out"})};
    const auto lines = health_lines(cycle);
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0], "c stalled: no heartbeat for 6.2 s");
}

// Real status segments, as the launcher creates them and the nodes fill them.
class HealthSegments : public ::testing::Test {
protected:
    void SetUp() override { prefix_ = "ghtest" + std::to_string(::getpid()); }
    void TearDown() override {
        for (const std::string& n : made_) (void)shm::unlink(n);
    }
    node_status::Status* make(const std::string& name, int32_t pid, node_status::State state, int64_t beat_ns,
                              std::vector<std::pair<std::string, uint32_t>> ports) {
        const std::string seg = node_status::segment_name(prefix_, name);
        auto m = shm::Mapping::create(seg, node_status::segment_bytes());
        EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
        made_.push_back(seg);
        auto* st = reinterpret_cast<node_status::Status*>(m->data());
        st->magic = node_status::kStatusMagic;
        st->version = node_status::kStatusVersion;
        st->pid.store(pid);
        st->state.store(uint32_t(state));
        st->heartbeat_ns.store(beat_ns);
        for (size_t i = 0; i < ports.size(); ++i) {
            std::strncpy(st->ports[i].topic, ports[i].first.c_str(), sizeof(st->ports[i].topic) - 1);
            st->ports[i].direction = ports[i].second;
        }
        st->port_count.store(uint32_t(ports.size()));
        maps_.push_back(std::move(m).value());
        return st;
    }
    std::string prefix_;
    std::vector<std::string> made_;
    std::vector<shm::Mapping> maps_;
};

TEST_F(HealthSegments, ConditionsComeFromPidStateAndHeartbeat) {
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    ASSERT_GT(dead, 0);
    ASSERT_EQ(::waitpid(dead, nullptr, 0), dead);
    const int64_t now = mono_ns();
    const int32_t self = int32_t(::getpid());
    make("writer", self, node_status::State::kReady, now - 7'000'000'000LL, {{"w/out", 1}});
    make("reader", self, node_status::State::kReady, now, {{"w/out", 0}, {"r/out", 1}});
    make("dead", int32_t(dead), node_status::State::kReady, now, {{"d/out", 1}});
    make("failed", self, node_status::State::kFailed, now, {});
    // Another launch whose prefix starts with this one's: not part of this graph.
    const std::string other = node_status::segment_name(prefix_ + ".x", "n");
    auto o = shm::Mapping::create(other, node_status::segment_bytes());
    ASSERT_TRUE(o.ok());
    made_.push_back(other);

    const auto nodes = read_graph_health(prefix_, mono_ns());
    ASSERT_EQ(nodes.size(), 4u);
    EXPECT_EQ(nodes[0].name, "dead");
    EXPECT_EQ(nodes[0].condition, NodeCondition::kGone);
    EXPECT_EQ(nodes[1].condition, NodeCondition::kFailed);
    EXPECT_EQ(nodes[2].name, "reader");
    EXPECT_EQ(nodes[2].condition, NodeCondition::kRunning);
    EXPECT_EQ(nodes[2].inputs, std::vector<std::string>{"w/out"});
    EXPECT_EQ(nodes[2].outputs, std::vector<std::string>{"r/out"});
    EXPECT_EQ(nodes[3].name, "writer");
    EXPECT_EQ(nodes[3].condition, NodeCondition::kStalled);
    EXPECT_GT(nodes[3].silent_s, 6.9);
    const auto lines = health_lines(nodes);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[2], "reader starved (writer stalled)");
}

TEST_F(HealthSegments, ALongFrameIsNoStallAndAStaleVersionIsSkipped) {
    const int64_t now = mono_ns();
    auto* st = make("slow", int32_t(::getpid()), node_status::State::kReady, now - 7'000'000'000LL, {});
    st->total_mean_ms.store(3000.0);  // 3 frames of 3 s: silent 7 s is no stall yet
    auto* old = make("old", int32_t(::getpid()), node_status::State::kReady, now, {});
    old->version = node_status::kStatusVersion + 1;
    const auto nodes = read_graph_health(prefix_, mono_ns());
    ASSERT_EQ(nodes.size(), 1u);
    EXPECT_EQ(nodes[0].name, "slow");
    EXPECT_EQ(nodes[0].condition, NodeCondition::kRunning);
}

}  // namespace
}  // namespace holo::compositor
