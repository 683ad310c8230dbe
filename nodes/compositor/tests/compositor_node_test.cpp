// The real holo_compositor binary, headless, between two rings: every display frame it publishes
// is, byte for byte, compose() of the view set it was made from (the node composes straight into
// the display ring's slots, whose backgrounds it clears at their first use, so frames are checked
// across every slot of the ring, several times each); a view set whose planes disagree in their
// row step is dropped; when views stop arriving the last canvas is published again, framed in red.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "msgs/render.hpp"
#include "nodes/compositor/display_kernels.hpp"
#include "shared/process/process.hpp"
#include "shared/ring/ring.hpp"

namespace fs = std::filesystem;
using namespace holo;

namespace {

constexpr int kView = 48;
constexpr int kDisplaySlots = 4;

// View k of set i: a gradient with a per-view, per-set offset, some values above 1 and below 0.
float view_value(uint64_t i, int k, int x, int y, int c) {
    return float(x + 2 * y + 7 * k + 13 * int(i) + 5 * c) / 97.0f - 0.1f;
}

std::vector<std::vector<glm::vec3>> views_of(uint64_t i) {
    std::vector<std::vector<glm::vec3>> v(4, std::vector<glm::vec3>(size_t(kView) * kView));
    for (int k = 0; k < 4; ++k)
        for (int y = 0; y < kView; ++y)
            for (int x = 0; x < kView; ++x)
                for (int c = 0; c < 3; ++c) v[size_t(k)][size_t(y) * kView + size_t(x)][c] = view_value(i, k, x, y, c);
    return v;
}

std::vector<uint8_t> expected_canvas(uint64_t i, const compositor::Layout& l) {
    const auto v = views_of(i);
    const glm::vec3* ptrs[4] = {v[0].data(), v[1].data(), v[2].data(), v[3].data()};
    std::vector<uint8_t> c(size_t(l.width) * size_t(l.height) * 4, 0);
    compositor::compose(l, ptrs, 0.7f, compositor::ToneOperator::kAces, c.data(), size_t(l.width) * 4, true);
    return c;
}

std::vector<uint8_t> image_of(const ring::TypedSample<msgs::DisplayFrame>& s) {
    const msgs::Plane& p = s->image;
    std::vector<uint8_t> out(size_t(p.width) * p.height * 4);
    for (uint32_t y = 0; y < p.height; ++y)
        std::memcpy(&out[size_t(y) * p.width * 4], msgs::plane_row<uint8_t>(s.base(), p, y), size_t(p.width) * 4);
    return out;
}

}  // namespace

TEST(CompositorNode, PublishesComposeOfEachViewSetFromEverySlotAndFramesStaleViews) {
    const fs::path work = fs::temp_directory_path() / ("holo_compositor_node_" + std::to_string(getpid()));
    fs::create_directories(work);
    const std::string prefix = "hcn" + std::to_string(getpid());
    const size_t views_bytes = msgs::hdr_views_size(kView, kView);
    ASSERT_TRUE(ring::create_segment(prefix, {"t/views", ring::type_id<msgs::HdrViews>(), views_bytes, 6}).ok());
    ASSERT_TRUE(
        ring::create_segment(prefix, {"t/display", ring::type_id<msgs::DisplayFrame>(), 1u << 20, kDisplaySlots}).ok());
    for (int i = 0; i < 4; ++i)
        ASSERT_TRUE(ring::create_segment(prefix, {"t/timing" + std::to_string(i), ring::type_id<msgs::NodeTiming>(),
                                                  4096, 4})
                        .ok());
    auto writer = ring::TypedWriter<msgs::HdrViews>::open(prefix, "t/views");
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    auto reader = ring::TypedReader<msgs::DisplayFrame>::open(prefix, "t/display");
    ASSERT_TRUE(reader.ok()) << reader.error().message;

    const fs::path exe = fs::path(HOLO_BINARY_DIR) / "bin/holo_compositor";
    ASSERT_TRUE(fs::exists(exe));
    process::SpawnOptions o;
    o.argv = {exe.string(), "--name", "compositor", "--prefix", prefix, "--remap", "views:=t/views", "--remap",
              "display:=t/display", "--remap", "timing0:=t/timing0", "--remap", "timing1:=t/timing1", "--remap",
              "timing2:=t/timing2", "--remap", "timing3:=t/timing3", "layout:=cross", "tone_map:=aces",
              "exposure:=0.7", "stale_timeout_ms:=400"};
    o.log_to(work / "compositor.log");
    auto comp = process::spawn(o);
    ASSERT_TRUE(comp.ok()) << comp.error().message;

    auto publish = [&](uint64_t seq, bool bad_step) {
        msgs::HdrViews* m = writer->acquire();
        ASSERT_NE(m, nullptr);
        msgs::hdr_views_size(kView, kView, m);
        m->header.seq = seq;
        const auto v = views_of(seq);
        for (int k = 0; k < 4; ++k)
            for (int y = 0; y < kView; ++y) {
                std::memcpy(msgs::plane_row<float>(m, m->views[k], uint32_t(y)), &v[size_t(k)][size_t(y) * kView], kView * 12);
                std::memset(msgs::plane_row<uint8_t>(m, m->coverage[k], uint32_t(y)), 255, kView);
            }
        if (bad_step) m->views[2].step += 4;  // still inside the message, but not view 0's step
        writer->commit(views_bytes);
    };
    // The display frame made from view set `seq`, within `timeout`.
    auto display_of = [&](uint64_t seq, std::chrono::milliseconds timeout) -> std::optional<std::vector<uint8_t>> {
        const auto until = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < until) {
            auto s = reader->wait(std::chrono::milliseconds(50));
            if (s && s->msg().header.seq == seq && s->msg().stale_mask == 0) return image_of(*s);
        }
        return std::nullopt;
    };

    const compositor::Layout l = compositor::cross_layout(kView, kView);
    std::vector<uint8_t> last;
    // The first set may arrive before the node is up: publish it until a display frame answers.
    std::optional<std::vector<uint8_t>> got;
    for (int attempt = 0; attempt < 100 && !got; ++attempt) {
        publish(0, false);
        got = display_of(0, std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(got) << "no display frame; see " << (work / "compositor.log");
    EXPECT_EQ(*got, expected_canvas(0, l));
    // 3 x the display ring's slots: every slot written several times, each time in full.
    for (uint64_t i = 1; i <= 3 * kDisplaySlots; ++i) {
        publish(i, false);
        got = display_of(i, std::chrono::seconds(5));
        ASSERT_TRUE(got) << "no display frame for view set " << i;
        last = expected_canvas(i, l);
        ASSERT_EQ(*got, last) << "view set " << i;
    }
    // A set whose views disagree in their row step is dropped: no display frame carries it.
    publish(1000, true);
    EXPECT_FALSE(display_of(1000, std::chrono::milliseconds(300)));

    // No new views: after stale_timeout_ms the last canvas comes again with stale_mask 0xF,
    // each view framed in red (3 pixels wide) and unchanged inside.
    std::optional<std::vector<uint8_t>> stale;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!stale && std::chrono::steady_clock::now() < until) {
        auto s = reader->wait(std::chrono::milliseconds(50));
        if (s && s->msg().stale_mask == 0xFu) {
            EXPECT_EQ(s->msg().header.seq, 3u * kDisplaySlots);
            stale = image_of(*s);
        }
    }
    ASSERT_TRUE(stale) << "no stale frame";
    int red = 0, same = 0;
    for (int k = 0; k < 4; ++k)
        for (int y = 0; y < kView; ++y)
            for (int x = 0; x < kView; ++x) {
                const glm::ivec2 c = compositor::canvas_pixel(l, k, x, y);
                const size_t at = (size_t(c.y) * l.width + size_t(c.x)) * 4;
                const bool border = x <= 2 || y <= 2 || x >= kView - 3 || y >= kView - 3;
                if (border) {
                    red += (*stale)[at] == 255 && (*stale)[at + 1] == 0 && (*stale)[at + 2] == 0;
                } else {
                    same += std::memcmp(&(*stale)[at], &last[at], 4) == 0;
                }
            }
    const int border_px = kView * kView - (kView - 6) * (kView - 6);
    EXPECT_EQ(red, 4 * border_px);
    EXPECT_EQ(same, 4 * (kView - 6) * (kView - 6));

    comp->terminate(std::chrono::seconds(5));
    for (const char* t : {"t/views", "t/display", "t/timing0", "t/timing1", "t/timing2", "t/timing3"})
        (void)ring::remove_segment(prefix, t);
    if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
