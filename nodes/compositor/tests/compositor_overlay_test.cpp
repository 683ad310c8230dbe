// The overlay's health lines through the real holo_compositor binary: with `overlay:=true` the
// compositor reads its launch's status segments; a writer of its views that stops beating is
// named in red on the published canvas, with the node it starves, and the canvas is redrawn for
// it although no new views arrive.

#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "msgs/render.hpp"
#include "shared/ring/ring.hpp"
#include "shared/testing/node_process.hpp"
#include "shared/testing/ring_wait.hpp"
#include "shared/testing/shm_prefix.hpp"

namespace holo {
namespace {

using namespace std::chrono_literals;

constexpr uint32_t kView = 64;

int64_t mono_ns() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void add_port(node_status::Status& st, const char* topic, uint32_t direction) {
    const uint32_t i = st.port_count.load();
    std::strncpy(st.ports[i].topic, topic, sizeof(st.ports[i].topic) - 1);
    st.ports[i].direction = direction;
    st.port_count.store(i + 1);
}

// Pixels of the overlay's health colour (255, 64, 64) where the text covers them (antialiased
// over the black background: R high, G and B equal and about a quarter of R).
int health_pixels(ring::Reader& display) {
    auto s = display.latest();
    if (!s) return -1;
    const auto* m = reinterpret_cast<const msgs::DisplayFrame*>(s->data().data());
    int n = 0;
    for (uint32_t y = 0; y < m->image.height; ++y) {
        const uint8_t* row = msgs::plane_row<uint8_t>(m, m->image, y);
        for (uint32_t x = 0; x < m->image.width; ++x) {
            const uint8_t* p = row + 4 * x;
            if (p[0] >= 200 && p[1] >= 40 && p[1] <= 80 && std::abs(int(p[1]) - int(p[2])) <= 3) ++n;
        }
    }
    return n;
}

TEST(CompositorOverlay, AStalledWriterAndTheNodeItStarvesAreDrawnInRed) {
    testing::ShmPrefix prefix("compovl");
    const size_t views_bytes = msgs::hdr_views_size(kView, kView);
    ASSERT_TRUE(prefix.create_ring({"t/views", ring::type_id<msgs::HdrViews>(), views_bytes, 4}).ok());
    ASSERT_TRUE(prefix.create_ring({"t/display", ring::type_id<msgs::DisplayFrame>(), 1u << 20, 4}).ok());
    for (int i = 0; i < 4; ++i)
        ASSERT_TRUE(prefix.create_ring({"t/timing" + std::to_string(i), ring::type_id<msgs::NodeTiming>(), 4096, 4}).ok());
    // Two nodes as the launcher and the nodes would leave their status segments: a tracer that
    // writes t/views (this process stands in for it) and a node that reads them.
    auto tracer = prefix.create_status("fake_tracer");
    auto reader = prefix.create_status("fake_reader");
    ASSERT_TRUE(tracer.ok() && reader.ok());
    for (auto* st : {&**tracer, &**reader}) {
        st->pid.store(int32_t(::getpid()));
        st->state.store(uint32_t(node_status::State::kReady));
        st->heartbeat_ns.store(mono_ns());
    }
    add_port(**tracer, "t/views", 1);
    add_port(**reader, "t/views", 0);

    auto comp = testing::RunningNode::start(
        prefix, "holo_compositor", "compositor",
        {"--remap", "views:=t/views", "--remap", "display:=t/display", "--remap", "timing0:=t/timing0", "--remap",
         "timing1:=t/timing1", "--remap", "timing2:=t/timing2", "--remap", "timing3:=t/timing3", "overlay:=true",
         "tone_map:=clamp", "exposure:=0.000001"});
    ASSERT_TRUE(comp.ok()) << comp.error().message;
    auto writer = ring::TypedWriter<msgs::HdrViews>::open(prefix.str(), "t/views");
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    auto display = ring::Reader::open(prefix.str(), "t/display", ring::type_id<msgs::DisplayFrame>());
    ASSERT_TRUE(display.ok()) << display.error().message;
    auto publish = [&](uint64_t seq) {
        msgs::HdrViews* m = writer->acquire();
        ASSERT_NE(m, nullptr);
        msgs::hdr_views_size(kView, kView, m);
        m->header.seq = seq;
        for (int k = 0; k < 4; ++k)
            for (uint32_t y = 0; y < kView; ++y) std::memset(msgs::plane_row<float>(m, m->views[k], y), 0, kView * 12);
        writer->commit(views_bytes);
    };
    // Every node beats: the overlay has its white lines only.
    for (uint64_t i = 0; i < 10; ++i) {
        publish(i);
        (**tracer).heartbeat_ns.store(mono_ns());
        (**reader).heartbeat_ns.store(mono_ns());
        std::this_thread::sleep_for(100ms);
    }
    ASSERT_TRUE(testing::wait_until([&] { return health_pixels(*display) >= 0; }, 5s)) << "no display frame";
    EXPECT_EQ(health_pixels(*display), 0) << comp->log();

    // The tracer stops beating (and publishing): 5 s without a heartbeat is a stall.
    (**tracer).heartbeat_ns.store(mono_ns() - 6'000'000'000LL);
    ASSERT_TRUE(comp->process().wait_for_log("overlay: fake_tracer stalled: no heartbeat for", 5s).ok()) << comp->log();
    ASSERT_TRUE(comp->process().wait_for_log("overlay: fake_reader starved (fake_tracer stalled)", 1s).ok())
        << comp->log();
    EXPECT_TRUE(testing::wait_until([&] { return health_pixels(*display) > 20; }, 3s))
        << "the red lines on the canvas, redrawn without new views: " << health_pixels(*display) << " pixels";
}

}  // namespace
}  // namespace holo
