// bench_tracer: the reflection tracer's per-frame kernels against the code they replace, in one
// run (Google Benchmark), on the living-room exhibit's panorama, object and four 512x512 views,
// with visitors around the object seen by four 640x360 source cameras:
//   env_map: build_dynamic_environment (S prefiltered once, only the foreground's share per frame,
//     its taps placed with equirect_unit_fast; _libm_atan2: with equirect_unit) against the whole
//     map traced and prefiltered every frame (tests/ibl_reference.hpp); the visitors move 2 cm
//     between frames, so each iteration is a new foreground;
//   shade: shade_ibl from prepare_ibl's per-pixel texels and weights against the direction lookup
//     per pixel (_direct_reference) and against lookups from kept equirect coordinates
//     (_uv_reference, the previous prepared path);
//   pyramids: the source cameras' pyramids at the one layer ibl reads against all six layers;
//   trace_fg, composite (ours, steps 3 and 5): the covered pixels alone against the pass over
//     every pixel of the view (tests/trace_reference.hpp); trace_fg also against the previous
//     trace_foreground (trace_fg_previous: the hit points' box and the centre's direction mask
//     computed again per view and frame) and against itself with the grid's disc tests on SSE2
//     (trace_fg_sse2_discs; AVX2 where the CPU has it otherwise);
//   fg_input: a received frame's conversion into the pyramids' input over the masks' boxes
//     against every pixel;
//   publish: the four views into a views message, the covered rows only (write_view into a slot
//     that holds the generation's output) against every row (the previous publish).
// trace_fg runs on the four visitors (arg 0), on one visitor of 5.4k discs (arg 1, the size of
// the live exhibit's clouds) and on that visitor at 0.6 m from the axis (arg 2).
//
//   build/bin/bench_tracer [EXHIBIT] [--benchmark_repetitions=6 ...]

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "nodes/reflection_tracer/embree_backend.hpp"
#include "nodes/reflection_tracer/parallel.hpp"
#include "nodes/reflection_tracer/scene_setup.hpp"
#include "nodes/reflection_tracer/tests/ibl_reference.hpp"
#include "nodes/reflection_tracer/tests/trace_reference.hpp"
#include "nodes/reflection_tracer/tracer.hpp"

namespace {

using namespace holo::rt;

std::string g_exhibit = std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/living_room.yaml";

struct World {
    Setup setup;
    std::array<HitBuffer, 4> hits;
    std::array<Foreground, 2> fg;  // the visitors, and the visitors 2 cm further round
    Foreground fg_one;             // one visitor, discs 2 cm apart (the live exhibit's cloud size)
    Foreground fg_near;            // the same visitor at 0.6 m from the axis
    std::vector<Image3> colors;
    std::vector<ImageF> masks;
    bool ok = false;
};

// Standing visitors as bench_reflection has them: discs on vertical cylinders 1.0-1.6 m from the
// axis, shifted by `shift_m` along their tangent.
// `visitors` of them (1..4) and disc spacing `spacing` (one at 2 cm: 5.4k discs, about the live
// exhibit's clouds of 2-9k points after the voxel thinning and the d_bor expansion).
// `near` puts them at half the distance from the axis (the first at 0.6 m: an actor holding an
// object out towards the pyramid, as the exhibits' actors do at 0.55-0.65 m).
void visitors(Foreground& fg, float shift_m, int count = 4, float spacing = 0.0105f, bool near = false) {
    const float f = near ? 0.5f : 1.0f;
    const float cx[4] = {1.2f * f, 0.0f, -1.5f * f, 0.0f}, cy[4] = {0.0f, 1.0f * f, 0.0f, -1.3f * f};
    for (int k = 0; k < count; ++k)
        for (float z = -0.9f; z < 0.8f; z += spacing)
            for (float a = 0; a < 6.2831f; a += spacing / 0.2f) {
                glm::vec3 p(cx[k] + 0.2f * std::cos(a), cy[k] + 0.2f * std::sin(a), z);
                p += shift_m * glm::normalize(glm::vec3(-cy[k], cx[k], 0.0f));
                fg.discs.push_back({p, 0.75f * spacing});
                fg.sources.push_back({uint8_t(k), glm::vec3(0.5f)});
            }
    fg.grid.build(fg.discs);
}

void cameras(World& w) {
    w.colors.assign(4, Image3(640, 360, glm::vec3(0.3f, 0.2f, 0.1f)));
    w.masks.assign(4, ImageF(640, 360, 0.0f));
    for (int c = 0; c < 4; ++c)
        for (int y = 40; y < 330; ++y)
            for (int x = 200; x < 440; ++x) w.masks[size_t(c)].at(x, y) = 1.0f;
    for (Foreground* fgp : {&w.fg[0], &w.fg[1], &w.fg_one, &w.fg_near})
        for (int c = 0; c < 4; ++c) {
            Foreground& fg = *fgp;
            FgCamera& cam = fg.cameras[size_t(c)];
            cam.present = true;
            cam.fx = cam.fy = 224.0f;
            cam.cx = 320.0f;
            cam.cy = 180.0f;
            cam.width = 640;
            cam.height = 360;
            float a = float(c) * 1.5707963f;
            glm::vec3 f(std::cos(a), std::sin(a), 0.0f), r = glm::cross(f, glm::vec3(0, 0, 1)),
                dn = glm::cross(f, r);
            glm::mat4 wfc(glm::vec4(r, 0), glm::vec4(dn, 0), glm::vec4(f, 0), glm::vec4(0.31f * f, 1));
            cam.camera_from_world = glm::inverse(wfc);
            build_foreground_pyramid(w.colors[size_t(c)], w.masks[size_t(c)], 1, cam.pyramid);
        }
}

World& world() {
    static World w = [] {
        World w;
        SetupOptions so;
        so.exhibit = g_exhibit;
        so.view_size = 512;
        auto s = load_setup(so);
        if (!s) {
            std::fprintf(stderr, "bench_tracer: %s\n", s.error().message.c_str());
            return w;
        }
        w.setup = std::move(s).value();
        MeshBvh mesh;
        mesh.build(w.setup.mesh);
        for (int k = 0; k < 4; ++k) mesh.hit_points(w.setup.views[size_t(k)], w.hits[size_t(k)], 2);
        visitors(w.fg[0], 0.0f);
        visitors(w.fg[1], 0.02f);
        visitors(w.fg_one, 0.0f, 1, 0.02f);
        visitors(w.fg_near, 0.0f, 1, 0.02f, true);
        cameras(w);
        w.ok = true;
        return w;
    }();
    return w;
}

TraceOptions options(const World& w) {
    TraceOptions o;
    o.method = Method::kIbl;
    o.threads = 2;
    o.object_centre = w.setup.object_centre;
    return o;
}

void env_map(benchmark::State& state, bool fast_longitude) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    const TraceOptions opt = options(w);
    BaselineCache cache;
    cache.ibl.set_fast_longitude(fast_longitude);
    build_dynamic_environment(w.setup.scene, w.fg[1], opt, cache);  // S's prefilter, once
    size_t i = 0;
    double share = 0.0;
    for (auto _ : state) {
        build_dynamic_environment(w.setup.scene, w.fg[i++ & 1u], opt, cache);
        share += cache.ibl.recomputed_share();
    }
    state.counters["recomputed_share"] = share / double(std::max<size_t>(i, 1));
    // over the levels the exhibit's materials read (the others are not brought up to date)
    state.counters["max_rel_diff"] = testing::max_relative_difference(
        cache.dynamic_env(), testing::dynamic_environment_reference(w.setup.scene, w.fg[(i - 1) & 1u], opt),
        ibl_levels_read(w.setup.scene, int(cache.dynamic_env().levels.size())));
    state.counters["levels_read"] = double(ibl_levels_read(w.setup.scene, int(cache.dynamic_env().levels.size())));
}

void env_map_incremental(benchmark::State& s) { env_map(s, true); }
void env_map_incremental_libm_atan2(benchmark::State& s) { env_map(s, false); }

void env_map_whole_reference(benchmark::State& state) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    const TraceOptions opt = options(w);
    size_t i = 0;
    for (auto _ : state) {
        EnvPyramid e = testing::dynamic_environment_reference(w.setup.scene, w.fg[i++ & 1u], opt);
        benchmark::DoNotOptimize(e.levels.data());
    }
}

void shade(benchmark::State& state, bool prepared) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    const TraceOptions opt = options(w);
    BaselineCache cache;
    build_dynamic_environment(w.setup.scene, w.fg[0], opt, cache);
    std::array<ViewBuffers, 4> buf;
    if (prepared)
        for (int k = 0; k < 4; ++k) prepare_ibl(w.hits[size_t(k)], w.setup.scene, cache, opt, buf[size_t(k)]);
    for (auto _ : state)
        for (int k = 0; k < 4; ++k) shade_ibl(w.hits[size_t(k)], w.setup.scene, cache, opt, buf[size_t(k)]);
}
// The prepared shading before the taps were kept: each covered pixel's equirect_unit
// coordinates and roughness, looked up with lookup_unit every frame.
void shade_uv_reference(benchmark::State& state) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    const TraceOptions opt = options(w);
    BaselineCache cache;
    build_dynamic_environment(w.setup.scene, w.fg[0], opt, cache);
    struct Px {
        glm::vec2 uv;
        float roughness;
        uint32_t index;
        glm::vec3 reflectance;
    };
    std::array<std::vector<Px>, 4> px;
    std::array<Image3, 4> out;
    for (int k = 0; k < 4; ++k) {
        const HitBuffer& h = w.hits[size_t(k)];
        out[size_t(k)] = Image3(h.width, h.height);
        for (size_t i = 0; i < h.valid.size(); ++i) {
            if (!h.valid[i]) continue;
            const holo::ggx::Material& m = w.setup.scene.materials[std::min<size_t>(h.material[i], w.setup.scene.materials.size() - 1)];
            px[size_t(k)].push_back({equirect_unit(h.reflected[i]), m.roughness, uint32_t(i),
                                     w.setup.scene.lut.reflectance(m.f0, h.n_dot_v[i], m.roughness)});
        }
    }
    const EnvPyramid& env = cache.dynamic_env();
    for (auto _ : state)
        for (int k = 0; k < 4; ++k) {
            const std::vector<Px>& v = px[size_t(k)];
            const int blocks = int((v.size() + 2047) / 2048);
            parallel_for(blocks, opt.threads, [&](int b) {
                for (size_t j = size_t(b) * 2048; j < std::min(v.size(), size_t(b + 1) * 2048); ++j)
                    out[size_t(k)].px[v[j].index] = env.lookup_unit(v[j].uv, v[j].roughness) * v[j].reflectance;
            }, 1);
        }
}

void shade_prepared(benchmark::State& s) { shade(s, true); }
void shade_direct_reference(benchmark::State& s) { shade(s, false); }

void pyramids(benchmark::State& state) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    const int levels = int(state.range(0));
    std::array<ForegroundPyramid, 4> p;
    for (auto _ : state)
        for (int c = 0; c < 4; ++c) build_foreground_pyramid(w.colors[size_t(c)], w.masks[size_t(c)], levels, p[size_t(c)]);
}

// ours: the frame's trace and composite of the four views (reflectance from shade_static).
// range(0) (trace_fg): 0 = the four visitors, 1 = one visitor (fg_one), 2 = it at 0.6 m (fg_near). Each iteration is a new
// frame's grid over the same discs (built with the timer paused), so what the grid keeps per
// frame (the centre's direction mask) is computed once per iteration, as in the node.
enum class Ours { kNow, kNowSse2Discs, kEveryPixel, kPrevious };
void ours_step(benchmark::State& state, bool composite, Ours which) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    TraceOptions opt = options(w);
    opt.method = Method::kOurs;
    Foreground& fg = composite ? w.fg[0] : state.range(0) == 1 ? w.fg_one : state.range(0) == 2 ? w.fg_near : w.fg[0];
    std::array<ForegroundPyramid, 4> pyr;
    for (int c = 0; c < 4; ++c) {
        build_foreground_pyramid(w.colors[size_t(c)], w.masks[size_t(c)], 6, pyr[size_t(c)]);
        std::swap(fg.cameras[size_t(c)].pyramid, pyr[size_t(c)]);
    }
    std::array<ViewBuffers, 4> buf;
    for (int k = 0; k < 4; ++k) {
        trace_foreground(w.hits[size_t(k)], w.setup.scene, fg, opt, buf[size_t(k)]);
        shade_static(w.hits[size_t(k)], w.setup.scene, opt, buf[size_t(k)]);
    }
    PointGrid::allow_avx2(which != Ours::kNowSse2Discs);
    for (auto _ : state) {
        if (!composite) {
            state.PauseTiming();
            fg.grid.build(fg.discs);
            state.ResumeTiming();
        }
        for (int k = 0; k < 4; ++k) {
            const HitBuffer& h = w.hits[size_t(k)];
            if (composite) {
                if (which == Ours::kNow) composite_view(h, w.setup.scene, opt, buf[size_t(k)]);
                else testing::composite_view_reference(h, w.setup.scene, opt, buf[size_t(k)]);
            } else if (which == Ours::kNow || which == Ours::kNowSse2Discs) {
                trace_foreground(h, w.setup.scene, fg, opt, buf[size_t(k)]);
            } else if (which == Ours::kPrevious) {
                testing::trace_foreground_previous(h, w.setup.scene, fg, opt, buf[size_t(k)]);
            } else {
                testing::trace_foreground_reference(h, w.setup.scene, fg, opt, buf[size_t(k)]);
            }
        }
    }
    PointGrid::allow_avx2(true);
    for (int c = 0; c < 4; ++c) std::swap(fg.cameras[size_t(c)].pyramid, pyr[size_t(c)]);
}
void trace_fg_covered(benchmark::State& s) { ours_step(s, false, Ours::kNow); }
void trace_fg_previous(benchmark::State& s) { ours_step(s, false, Ours::kPrevious); }
void trace_fg_sse2_discs(benchmark::State& s) { ours_step(s, false, Ours::kNowSse2Discs); }
void trace_fg_every_pixel_reference(benchmark::State& s) { ours_step(s, false, Ours::kEveryPixel); }
void composite_covered(benchmark::State& s) { ours_step(s, true, Ours::kNow); }
void composite_every_pixel_reference(benchmark::State& s) { ours_step(s, true, Ours::kEveryPixel); }

// publish: the four views of ours (after composite_view) into the planes of a views message,
// every row of psi_f and coverage (the previous publish) against the covered rows only into a
// message that holds this generation's output already (a slot an earlier frame was written to).
void publish_views(benchmark::State& state, bool covered_only) {
    World& w = world();
    if (!w.ok) return state.SkipWithError("no exhibit");
    TraceOptions opt = options(w);
    opt.method = Method::kOurs;
    std::array<ViewBuffers, 4> buf;
    std::array<CoveredRows, 4> rows;
    for (int k = 0; k < 4; ++k) {
        trace_foreground(w.hits[size_t(k)], w.setup.scene, w.fg[0], opt, buf[size_t(k)]);
        shade_static(w.hits[size_t(k)], w.setup.scene, opt, buf[size_t(k)]);
        composite_view(w.hits[size_t(k)], w.setup.scene, opt, buf[size_t(k)]);
    }
    const int vw = buf[0].psi_f.width, vh = buf[0].psi_f.height;
    const size_t rad = size_t(vw) * vh * 12, cov = size_t(vw) * vh;
    std::vector<uint8_t> slot(4 * (rad + cov)), check(slot.size());
    auto write = [&](std::vector<uint8_t>& m, bool rows_only) {
        for (int k = 0; k < 4; ++k)
            write_view(buf[size_t(k)], &m[size_t(k) * rad], size_t(vw) * 12, &m[4 * rad + size_t(k) * cov], size_t(vw),
                       rows_only ? &covered_rows(buf[size_t(k)], rows[size_t(k)]) : nullptr);
    };
    write(slot, false);  // the slot's first frame: everything
    write(check, false);
    for (auto _ : state) {
        write(slot, covered_only);
        benchmark::DoNotOptimize(slot.data());
        benchmark::ClobberMemory();
    }
    if (slot != check) state.SkipWithError("the covered rows left a different message");
    state.counters["covered_share"] = [&] {
        if (!covered_only) return 1.0;
        size_t n = 0;
        for (int k = 0; k < 4; ++k)
            for (int y = 0; y < vh; ++y) n += size_t(std::max(0, rows[size_t(k)].x1[size_t(y)] - rows[size_t(k)].x0[size_t(y)] + 1));
        return double(n) / double(4 * size_t(vw) * vh);
    }();
}
void publish_covered_rows(benchmark::State& s) { publish_views(s, true); }
void publish_every_row_reference(benchmark::State& s) { publish_views(s, false); }

// The kernels' parallel loop: a frame's worth of calls (twelve, as ours makes per frame) of 52
// chunks of light work each, on two threads: rt::parallel_for (oneTBB's arena, whose threads
// stay alive) against holo::parallel_rows (threads started and joined on every call, which
// rt::parallel_for was before).
void parallel_loop(benchmark::State& state, bool arena) {
    std::vector<float> v(52 * 1024, 1.0f);
    for (auto _ : state)
        for (int call = 0; call < 12; ++call) {
            auto body = [&](int b) {
                for (size_t i = size_t(b) * 1024; i < size_t(b + 1) * 1024; ++i) v[i] = v[i] * 0.999f + 0.001f;
            };
            if (arena)
                parallel_for(52, 2, body, 1);
            else
                holo::parallel_rows(52, 2, body, 1);
            benchmark::DoNotOptimize(v.data());
        }
}
void parallel_loop_arena(benchmark::State& s) { parallel_loop(s, true); }
void parallel_loop_threads_per_call(benchmark::State& s) { parallel_loop(s, false); }

// The pyramids' input of four received 640x360 frames (a 240x290 foreground block moving 4 px a
// frame), converted over the masks' boxes against every pixel (the previous conversion).
template <bool kBoxes>
void fg_input(benchmark::State& state) {
    const int w = 640, h = 360;
    std::vector<uint8_t> rgb(size_t(w) * h * 3, 90);
    std::array<std::vector<uint8_t>, 2> masks;
    for (int f = 0; f < 2; ++f) {
        masks[size_t(f)].assign(size_t(w) * h, 0);
        for (int y = 40; y < 330; ++y)
            for (int x = 200 + 4 * f; x < 440 + 4 * f; ++x) masks[size_t(f)][size_t(y) * w + size_t(x)] = 255;
    }
    std::array<Image3, 4> color;
    std::array<ImageF, 4> mask;
    std::array<MaskBox, 4> box;
    size_t i = 0;
    for (auto _ : state) {
        const uint8_t* m = masks[i++ & 1u].data();
        for (int c = 0; c < 4; ++c) {
            if (kBoxes) {
                foreground_input(rgb.data(), size_t(w) * 3, m, size_t(w), w, h, color[size_t(c)], mask[size_t(c)], box[size_t(c)]);
                continue;
            }
            Image3& col = color[size_t(c)];
            ImageF& msk = mask[size_t(c)];
            if (col.width != w) col = Image3(w, h), msk = ImageF(w, h);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const size_t k = size_t(y) * w + size_t(x);
                    msk.px[k] = m[k] ? 1.0f : 0.0f;
                    if (m[k])
                        col.px[k] = glm::vec3(srgb_to_linear(rgb[3 * k]), srgb_to_linear(rgb[3 * k + 1]),
                                              srgb_to_linear(rgb[3 * k + 2]));
                }
        }
        benchmark::DoNotOptimize(mask[0].px.data());
    }
}
void fg_input_boxes(benchmark::State& s) { fg_input<true>(s); }
void fg_input_every_pixel_reference(benchmark::State& s) { fg_input<false>(s); }

BENCHMARK(fg_input_boxes)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(fg_input_every_pixel_reference)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(trace_fg_covered)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(trace_fg_previous)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(trace_fg_sse2_discs)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(trace_fg_every_pixel_reference)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(parallel_loop_arena)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(parallel_loop_threads_per_call)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(publish_covered_rows)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(publish_every_row_reference)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(composite_covered)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(composite_every_pixel_reference)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(env_map_incremental)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(env_map_incremental_libm_atan2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(env_map_whole_reference)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(shade_prepared)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(shade_uv_reference)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(shade_direct_reference)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(pyramids)->Arg(1)->Arg(6)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (argc > 1) g_exhibit = argv[1];
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
