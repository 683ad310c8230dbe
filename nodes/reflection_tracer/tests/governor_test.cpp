#include "nodes/reflection_tracer/governor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace holo::rt {
namespace {

// Four levels as `holo eval --export-front` writes them (times in ms, MSE).
constexpr const char* kFront = R"(exhibit: living_room
method: ours
source: "holo eval --profile governor_front"
levels:
  - {render_scale: 0.5, supersample: 1, frame_ms: 18.0, cpu_ms: 10.0, error: 0.080}
  - {render_scale: 0.75, supersample: 1, frame_ms: 29.0, cpu_ms: 16.0, error: 0.060}
  - {render_scale: 1.0, supersample: 1, frame_ms: 44.0, cpu_ms: 24.0, error: 0.050}
  - {name: "full ss2", render_scale: 1.0, supersample: 2, frame_ms: 110.0, cpu_ms: 60.0, error: 0.045}
)";

Front front() {
    auto f = parse_front(kFront, "front.yaml");
    EXPECT_TRUE(f.ok()) << (f ? "" : f.error().message);
    return f.value();
}

TEST(GovernorFront, ParsesLevelsCheapestFirst) {
    Front f = front();
    EXPECT_EQ(f.exhibit, "living_room");
    EXPECT_EQ(f.method, "ours");
    ASSERT_EQ(f.levels.size(), 4u);
    EXPECT_FLOAT_EQ(f.levels[1].knobs.render_scale, 0.75f);
    EXPECT_EQ(f.levels[3].knobs.supersample, 2);
    EXPECT_DOUBLE_EQ(f.levels[2].cpu_ms, 24.0);
    EXPECT_DOUBLE_EQ(f.levels[2].frame_ms, 44.0);
    EXPECT_DOUBLE_EQ(f.levels[0].error, 0.08);
    EXPECT_EQ(level_label(f.levels[1]), "scale 0.75 ss 1");
    EXPECT_EQ(level_label(f.levels[3]), "full ss2");
}

// Each bad file's error names the file, the line of the offending level and the key.
TEST(GovernorFront, BadFilesNameFileLineAndKey) {
    struct Case {
        const char* yaml;
        std::vector<std::string> wanted;
    };
    const Case cases[] = {
        {"method: ours\nlevels:\n  - {render_scale: 0.5, cpu_ms: 10, error: 0.1}\n"
         "  - {render_scale: 1.0, cpu_ms: 20, error: 0.05, view_size: 256}\n",
         {"bad.yaml:4", "view_size"}},
        {"levels:\n  - {render_scale: 1.5, cpu_ms: 10, error: 0.1}\n", {"bad.yaml:2", "render_scale", "1"}},
        {"levels:\n  - {render_scale: 0.5, cpu_ms: 10, error: 0.1}\n  - {render_scale: 1, cpu_ms: 8, error: 0.05}\n",
         {"bad.yaml:3", "cpu_ms", "cheapest first"}},
        {"levels:\n  - {render_scale: 0.5, cpu_ms: 10, error: 0.1}\n  - {render_scale: 1, cpu_ms: 20, error: 0.2}\n",
         {"bad.yaml:3", "error", "more accurate"}},
        {"levels:\n  - {render_scale: 0.5, error: 0.1}\n", {"bad.yaml:2", "cpu_ms", "required"}},
        {"method: ours\n", {"bad.yaml", "levels", "required"}},
        {"method: fastest\nlevels:\n  - {cpu_ms: 10, error: 0.1}\n", {"bad.yaml:1", "method", "ours"}},
        {"levels:\n  - {supersample: two, cpu_ms: 10, error: 0.1}\n", {"bad.yaml:2", "supersample", "two"}},
    };
    for (const Case& c : cases) {
        auto f = parse_front(c.yaml, "bad.yaml");
        ASSERT_FALSE(f.ok()) << c.yaml;
        for (const std::string& w : c.wanted)
            EXPECT_NE(f.error().message.find(w), std::string::npos) << "'" << w << "' not in: " << f.error().message;
    }
    auto missing = load_front("/nonexistent/front.yaml");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("/nonexistent/front.yaml"), std::string::npos) << missing.error().message;
}

// A simulated tracer: level i takes its front cpu_ms x load, with +-noise relative jitter.
struct Plant {
    const Front& f;
    double load = 1.0;
    double noise = 0.05;
    std::mt19937 rng{7};
    double frame(int level) {
        std::uniform_real_distribution<double> u(-noise, noise);
        return f.levels[size_t(level)].cpu_ms * load * (1.0 + u(rng));
    }
};

struct Trace {
    int changes = 0, ups = 0, downs = 0;
    double max_ms_after_settle = 0;
};

Trace run(Governor& g, Plant& p, int frames, int settle_frames = 0) {
    Trace t;
    for (int i = 0; i < frames; ++i) {
        const double ms = p.frame(g.level());
        if (i >= settle_frames) t.max_ms_after_settle = std::max(t.max_ms_after_settle, ms);
        auto d = g.update(ms);
        if (d.change != Governor::Change::kNone) {
            ++t.changes;
            (d.change == Governor::Change::kUp ? t.ups : t.downs)++;
            EXPECT_FALSE(d.why.empty());
        }
        EXPECT_EQ(d.level, g.level());
    }
    return t;
}

TEST(Governor, HoldsTheBestLevelThatFitsAndNeverMoves) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 33.0;
    Plant p{f};
    Governor g(f, o, int(f.levels.size()) - 1);  // starts at the best level (60 ms): too slow
    Trace t = run(g, p, 2000);
    EXPECT_EQ(g.level(), 2);  // 24 ms fits 33 ms; 60 ms does not
    EXPECT_EQ(t.downs, 1) << "one step straight to the level that fits";
    EXPECT_EQ(t.ups, 0) << "level 3 is predicted at 60 ms: never tried";
}

TEST(Governor, StepsDownFastUnderLoadAndBackUpWhenItEnds) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 33.0;
    Plant p{f};
    Governor g(f, o, 2);
    run(g, p, 300);
    ASSERT_EQ(g.level(), 2);
    // A CPU hog: every level takes 1.6 x as long (level 2: 38 ms).
    p.load = 1.6;
    int frames_to_step = 0;
    while (g.level() == 2 && frames_to_step < 100) {
        g.update(p.frame(g.level()));
        ++frames_to_step;
    }
    EXPECT_LE(frames_to_step, o.settle + o.down_after + 1) << "steps down within a few frames";
    EXPECT_EQ(g.level(), 1);  // 16 x 1.6 = 25.6 ms <= 0.85 x 33
    Trace loaded = run(g, p, 1000);
    EXPECT_EQ(loaded.changes, 0) << "holds level 1 under the same load";
    EXPECT_LE(loaded.max_ms_after_settle, o.budget_ms * 1.0) << "every frame within the budget";
    p.load = 1.0;
    Trace after = run(g, p, 400);
    EXPECT_EQ(g.level(), 2) << "back up once the load is gone";
    EXPECT_EQ(after.ups, 1);
    EXPECT_EQ(after.downs, 0);
}

// The front's times are off for this machine: level 2 is really 1.6 x what the front predicts,
// so an up-step from level 1 lands over budget. The governor tries, falls back, learns the ratio
// it measured and does not oscillate (the backoff bars the level meanwhile).
TEST(Governor, AFailedUpStepIsRetriedRarely) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 33.0;
    struct WrongPlant {
        const Front& f;
        double frame(int level) const { return f.levels[size_t(level)].cpu_ms * (level == 2 ? 1.6 * 1.05 : 1.05); }
    } wp{f};
    Governor g(f, o, 1);
    int ups = 0, over = 0;
    const int frames = 20000;
    for (int i = 0; i < frames; ++i) {
        const double ms = wp.frame(g.level());
        over += ms > o.budget_ms;
        if (g.update(ms).change == Governor::Change::kUp) ++ups;
    }
    EXPECT_EQ(g.level(), 1);
    EXPECT_GE(ups, 1) << "it probes the level the front says fits";
    EXPECT_LE(ups, 2) << "and learns that it does not (" << ups << " up-steps in " << frames << " frames)";
    EXPECT_LT(double(over) / frames, 0.02) << over << " frames over budget";
}

// A down-step comes with a change of load, and the load may change again at once (another
// process starts and stops): the governor must not take the two levels' times then for their
// ratio. Here level 3 is slowed 3x for a few frames, the governor steps down to level 2, the load
// is gone at that moment; it must step back up to level 3.
TEST(Governor, ALoadSpikeAtAStepDownDoesNotTeachAWrongRatio) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 33.0;
    Governor g(f, o, 2);
    for (int i = 0; i < 200; ++i) g.update(24.0);
    ASSERT_EQ(g.level(), 2);
    o.budget_ms = 80.0;  // level 3 (60 ms) fits 80 ms only just: 60 <= 0.8 x 80 is false
    Governor h(f, o, 3);
    for (int i = 0; i < 20; ++i) h.update(180.0);  // 3 x 60: down to level 2
    ASSERT_LT(h.level(), 3);
    for (int i = 0; i < 600; ++i) h.update(f.levels[size_t(h.level())].cpu_ms * 0.95);
    EXPECT_EQ(h.level(), 3) << "back at level 3 once the spike is over (57 ms of 80)";
}

// An up-step measures the step's ratio on this machine: level 3 takes 1.6 x what the front says,
// so after one try the governor predicts it correctly and stays below.
TEST(Governor, AnUpStepMeasuresTheRatio) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 80.0;  // front: level 3 = 60 ms <= 0.8 x 80 from level 2's 24 ms; truly 96 ms
    Governor g(f, o, 2);
    int ups = 0;
    for (int i = 0; i < 5000; ++i) {
        const double ms = g.level() == 3 ? 96.0 : f.levels[size_t(g.level())].cpu_ms;
        if (g.update(ms).change == Governor::Change::kUp) ++ups;
    }
    EXPECT_EQ(g.level(), 2);
    EXPECT_EQ(ups, 1) << "tried once, measured, not again";
}

TEST(Governor, ASingleSlowFrameDoesNotStepDown) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 33.0;
    Governor g(f, o, 2);
    for (int i = 0; i < 200; ++i) {
        const double ms = (i % 50 == 49) ? 90.0 : 24.0;  // one spike every 50 frames
        EXPECT_EQ(g.update(ms).change, Governor::Change::kNone) << "frame " << i;
    }
    EXPECT_EQ(g.level(), 2);
}

TEST(Governor, AtTheCheapestLevelItStaysAndReports) {
    Front f = front();
    GovernorOptions o;
    o.budget_ms = 5.0;  // below every level
    Governor g(f, o, 3);
    for (int i = 0; i < 100; ++i) g.update(f.levels[size_t(g.level())].cpu_ms);
    EXPECT_EQ(g.level(), 0);
    EXPECT_NE(g.status().find("quality 0/3"), std::string::npos) << g.status();
    EXPECT_NE(g.status().find("10.0 ms of 5.0 (last 10.0)"), std::string::npos) << g.status();
}

TEST(RenderScale, ResizedViewCastsTheSameRays) {
    ViewCamera v = ViewCamera::look_at({2.0f, 0.5f, 0.3f}, {0.0f, 0.0f, 0.1f}, 30.0f, 512, 512);
    ViewCamera r = resized_view(v, 384, 384);
    EXPECT_EQ(r.width, 384);
    // Continuous point (x, y) of the small view is (x, y) x 512/384 of the full one.
    for (float x : {0.0f, 100.5f, 383.9f})
        for (float y : {0.0f, 200.25f, 384.0f}) {
            glm::vec3 a = r.ray_dir(x, y), b = v.ray_dir(x * 512.0f / 384.0f, y * 512.0f / 384.0f);
            EXPECT_NEAR(glm::length(a - b), 0.0f, 1e-5f);
        }
    EXPECT_EQ(render_size(512, 1.0f), 512);
    EXPECT_EQ(render_size(512, 0.75f), 384);
    EXPECT_EQ(render_size(512, 0.001f), 8);
}

TEST(RenderScale, ResamplingKeepsFlatRegionsAndCoverage) {
    Image3 src(64, 64, glm::vec3(0.0f));
    std::vector<uint8_t> cov(64 * 64, 0);
    for (int y = 16; y < 48; ++y)
        for (int x = 16; x < 48; ++x) {
            src.at(x, y) = glm::vec3(0.25f, 0.5f, 1.0f);
            cov[size_t(y) * 64 + size_t(x)] = 255;
        }
    Image3 out;
    std::vector<uint8_t> out_cov;
    resample_view(src, cov, 128, 128, out, out_cov);
    ASSERT_EQ(out.width, 128);
    ASSERT_EQ(out_cov.size(), 128u * 128u);
    // Inside the square: the flat colour and full coverage; far outside: black and uncovered.
    EXPECT_NEAR(out.at(64, 64).y, 0.5f, 1e-6f);
    EXPECT_EQ(out_cov[64 * 128 + 64], 255);
    EXPECT_EQ(out_cov[5 * 128 + 5], 0);
    EXPECT_NEAR(out.at(5, 5).z, 0.0f, 1e-6f);
    // At the silhouette radiance / coverage stays the flat colour (premultiplied consistently).
    for (int x = 28; x < 36; ++x) {
        const float c = float(out_cov[64 * 128 + size_t(x)]) / 255.0f;
        if (c > 0.05f) {
            EXPECT_NEAR(out.at(x, 64).z / c, 1.0f, 0.02f) << x;
        }
    }
    // Same size: a copy.
    resample_view(src, cov, 64, 64, out, out_cov);
    EXPECT_EQ(out_cov, cov);
    EXPECT_EQ(out.at(20, 20), src.at(20, 20));
}

}  // namespace
}  // namespace holo::rt
