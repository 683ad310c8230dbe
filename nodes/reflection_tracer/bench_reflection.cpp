// bench_reflection: the measurements behind docs/perf/reflection.md.
//   1. Acceleration structure for the per-frame foreground cloud: the voxel grid (build + walk)
//      against Embree 3 disc-point BVHs (low / medium quality build), 77k and 200k discs.
//   2. Incoherent reflection rays per second and thread against each structure.
//   3. One frame of four views (exhibit views, size from argv) per step, ours against ibl, with a
//      memcpy of the four HDR views as the same-run baseline. Each step gives its wall time (best
//      of 5) and the process CPU time of that best run (on a shared machine the CPU time is the
//      steadier of the two), then the foreground trace's own rays against raw Embree (disc BVH
//      over the same discs, traversal only) and against the grid at other cell sizes.
// Usage: bench_reflection [EXHIBIT] [VIEW_SIZE] [EMBREE_THREADS] [frame]   ("frame": part 3 only)

#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "nodes/reflection_tracer/embree_backend.hpp"
#include "nodes/reflection_tracer/scene_setup.hpp"
#include "nodes/reflection_tracer/tracer.hpp"

using namespace holo::rt;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }

// Standing "visitors": discs on vertical cylinders 1.0-1.6 m from the axis, the way four cameras
// on the base see people around the pyramid. spacing_m sets the count.
std::vector<Disc> visitors(float spacing_m, std::vector<PointSource>& src) {
    std::vector<Disc> d;
    src.clear();
    const float cx[4] = {1.2f, 0.0f, -1.5f, 0.0f}, cy[4] = {0.0f, 1.0f, 0.0f, -1.3f};
    for (int k = 0; k < 4; ++k)
        for (float z = -0.9f; z < 0.8f; z += spacing_m)
            for (float a = 0; a < 6.2831f; a += spacing_m / 0.2f) {
                d.push_back({{cx[k] + 0.2f * std::cos(a), cy[k] + 0.2f * std::sin(a), z}, 0.75f * spacing_m});
                src.push_back({uint8_t(k), glm::vec3(0.5f)});
            }
    return d;
}

double cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// CPU time (all threads of the process) of the run best_of last found fastest.
double g_best_cpu = 0.0;

template <typename F>
double best_of(int n, F&& f) {
    double best = 1e30;
    for (int i = 0; i < n; ++i) {
        double c = cpu_ms();
        auto t = Clock::now();
        f();
        double w = ms(t);
        if (w < best) {
            best = w;
            g_best_cpu = cpu_ms() - c;
        }
    }
    return best;
}

/// 1 + 2: the point structures (voxel grid at several densities, Embree's disc BVH) built over
/// visitor-like clouds and walked by random rays from around the object.
void bench_structures() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<glm::vec3> orig, dir;
    for (int i = 0; i < 400000; ++i) {
        glm::vec3 n = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
        glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), 0.6f * u(rng)));
        if (glm::dot(d, n) < 0) d = -d;
        orig.push_back(glm::vec3(0, 0, 0.125f) + 0.08f * n);
        dir.push_back(d);
    }
    std::printf("%-34s %9s %10s %12s %8s\n", "structure", "points", "build ms", "Mrays/s/thr", "hit %");
    for (float spacing : {0.0105f, 0.0066f}) {
        std::vector<PointSource> src;
        std::vector<Disc> discs = visitors(spacing, src);
        auto t = Clock::now();
        for (float per_cell : {2.0f, 8.0f, 32.0f}) {
            PointGrid grid;
            double gb = best_of(5, [&] { grid.build(discs, per_cell); });
            size_t hits = 0;
            t = Clock::now();
            for (size_t i = 0; i < orig.size(); ++i) hits += grid.intersect(orig[i], dir[i], 1e-4f, 1e4f) ? 1 : 0;
            double gr = ms(t);
            std::string name = "voxel grid (" + std::to_string(int(per_cell)) + " pts/cell) + walk";
            std::printf("%-34s %9zu %10.2f %12.2f %8.1f   %dx%dx%d cells\n", name.c_str(), discs.size(), gb,
                        orig.size() / gr * 1e-3, 100.0 * hits / orig.size(), grid.dims().x, grid.dims().y,
                        grid.dims().z);
        }
        for (BuildQuality q : {BuildQuality::kLow, BuildQuality::kMedium}) {
            DiscBvh bvh;
            double bb = best_of(3, [&] { bvh.build(discs, q); });
            size_t eh = 0;
            t = Clock::now();
            for (size_t i = 0; i < orig.size(); ++i) eh += bvh.intersect(orig[i], dir[i], 1e-4f, 1e4f) ? 1 : 0;
            double er = ms(t);
            std::printf("%-34s %9zu %10.2f %12.2f %8.1f\n",
                        q == BuildQuality::kLow ? "embree disc BVH, low quality" : "embree disc BVH, medium quality",
                        discs.size(), bb, orig.size() / er * 1e-3, 100.0 * eh / orig.size());
        }
    }

}

/// Four 640x360 source cameras around the object with a foreground block (for the pyramids and
/// the lookups) and a visitors' disc cloud.
Foreground synthetic_foreground(std::vector<Image3>& colors, std::vector<ImageF>& masks) {
    Foreground fg;
    fg.discs = visitors(0.0105f, fg.sources);
    colors.assign(4, Image3(640, 360, glm::vec3(0.3f, 0.2f, 0.1f)));
    masks.assign(4, ImageF(640, 360, 0.0f));
    for (int c = 0; c < 4; ++c)
        for (int y = 40; y < 330; ++y)
            for (int x = 200; x < 440; ++x) masks[size_t(c)].at(x, y) = 1.0f;
    for (int c = 0; c < 4; ++c) {
        FgCamera& cam = fg.cameras[size_t(c)];
        cam.present = true;
        cam.fx = cam.fy = 224.0f;
        cam.cx = 320.0f;
        cam.cy = 180.0f;
        cam.width = 640;
        cam.height = 360;
        float a = c * 1.5707963f;
        glm::vec3 f(std::cos(a), std::sin(a), 0.0f), r = glm::cross(f, glm::vec3(0, 0, 1)), dn = glm::cross(f, r);
        glm::mat4 wfc(glm::vec4(r, 0), glm::vec4(dn, 0), glm::vec4(f, 0), glm::vec4(0.31f * f, 1));
        cam.camera_from_world = glm::inverse(wfc);
    }
    return fg;
}

/// 3: one frame of four views, step by step, for ours and IBL, with the variants each step is
/// compared against in the same run and a memcpy baseline.
void bench_frame(const Setup& setup, int view_size, double t_hits, std::array<HitBuffer, 4>& hits,
                 std::vector<Image3>& colors, std::vector<ImageF>& masks, Foreground& fg) {
    std::array<ViewBuffers, 4> buf;
    TraceOptions opt;
    opt.threads = 2;
    opt.object_centre = setup.object_centre;
    const StaticScene& sc = setup.scene;
    const int reps = 5;
    struct Step {
        double wall = 0, cpu = 0;
    };
    auto timed = [&](auto&& f) {
        Step st;
        st.wall = best_of(reps, f);
        st.cpu = g_best_cpu;
        return st;
    };
    Step t_pyr = timed([&] {
        for (int c = 0; c < 4; ++c) build_foreground_pyramid(colors[size_t(c)], masks[size_t(c)], 6, fg.cameras[size_t(c)].pyramid);
    });
    Step t_grid = timed([&] { fg.grid.build(fg.discs); });
    Step t_trace = timed([&] { for (int k = 0; k < 4; ++k) trace_foreground(hits[k], sc, fg, opt, buf[k]); });
    std::vector<std::vector<glm::vec3>> psi_d_now;
    std::vector<std::vector<float>> phi_w_now;
    for (int k = 0; k < 4; ++k) psi_d_now.push_back(buf[k].psi_d.px), phi_w_now.push_back(buf[k].phi_w.px);
    TraceOptions one_mask = opt;  // the previous step 3c: one direction mask per view
    one_mask.centre_mask = false;
    Step t_trace_one_mask = timed([&] { for (int k = 0; k < 4; ++k) trace_foreground(hits[k], sc, fg, one_mask, buf[k]); });
    bool trace_equal = true;
    for (int k = 0; k < 4; ++k)
        trace_equal = trace_equal && buf[k].psi_d.px == psi_d_now[size_t(k)] && buf[k].phi_w.px == phi_w_now[size_t(k)];
    TraceOptions paper = opt;  // the paper's step 3 exactly: rays that find no disc stay empty
    paper.miss_fallback = false;
    Step t_trace_paper = timed([&] { for (int k = 0; k < 4; ++k) trace_foreground(hits[k], sc, fg, paper, buf[k]); });
    Step t_static = timed([&] { for (int k = 0; k < 4; ++k) shade_static(hits[k], sc, opt, buf[k]); });
    Step t_comp = timed([&] { for (int k = 0; k < 4; ++k) composite_view(hits[k], sc, opt, buf[k]); });
    std::vector<std::vector<glm::vec3>> psi_f_now;
    for (int k = 0; k < 4; ++k) psi_f_now.push_back(buf[k].psi_f.px);
    // The previous step 5: the split-sum reflectance looked up per pixel in every frame.
    Step t_comp_lookup = timed([&] {
        for (int k = 0; k < 4; ++k) {
            buf[k].reflectance_ready = false;
            composite_view(hits[k], sc, opt, buf[k]);
        }
    });
    bool comp_equal = true;
    for (int k = 0; k < 4; ++k) {
        comp_equal = comp_equal && buf[k].psi_f.px == psi_f_now[size_t(k)];
        buf[k].reflectance_ready = true;
    }
    BaselineCache cache;
    Step t_env = timed([&] { build_dynamic_environment(sc, fg, opt, cache); });
    Step t_ibl = timed([&] { for (int k = 0; k < 4; ++k) shade_ibl(hits[k], sc, cache, opt, buf[k]); });
    std::vector<glm::vec3> dst(size_t(view_size) * view_size * 4);
    Step t_copy = timed([&] {
        for (int k = 0; k < 4; ++k)
            std::memcpy(&dst[size_t(k) * view_size * view_size], buf[k].psi_f.px.data(), buf[k].psi_f.px.size() * 12);
    });
    size_t covered = 0;
    for (auto& h : hits) for (uint8_t v : h.valid) covered += v;
    // What the trace produced, so two builds can be compared for identical output.
    double sum_d = 0.0, sum_w = 0.0;
    size_t weighted = 0;
    // The ibl pass overwrote psi_d and phi_w: trace once more.
    for (int k = 0; k < 4; ++k) trace_foreground(hits[k], sc, fg, opt, buf[k]);
    for (int k = 0; k < 4; ++k)
        for (size_t i = 0; i < buf[k].phi_w.px.size(); ++i) {
            sum_d += double(buf[k].psi_d.px[i].x + buf[k].psi_d.px[i].y + buf[k].psi_d.px[i].z);
            sum_w += double(buf[k].phi_w.px[i]);
            weighted += buf[k].phi_w.px[i] > 0.0f ? 1 : 0;
        }
    std::printf("\nfour %dx%d views, %zu covered pixels, %zu foreground discs, 2 threads (best of %d; wall ms, "
                "then the process CPU ms of that run)\n", view_size, view_size, covered, fg.discs.size(), reps);
    auto line = [](const char* name, Step st, const char* note) {
        std::printf("  %-42s %8.2f ms %8.2f cpu-ms%s\n", name, st.wall, st.cpu, note);
    };
    std::printf("  %-42s %8.2f ms\n", "psi_r hit points (only when an eye moves)", t_hits);
    line("ours  step 3a pyramids rho_gamma + rho_g", t_pyr, "  (4 cameras 640x360, 6 layers)");
    line("ours  step 3b voxel grid build", t_grid, "");
    line("ours  step 3c foreground trace", t_trace, "  (miss_fallback on, the default)");
    line("ours  step 3c, one direction mask per view", t_trace_one_mask,
         trace_equal ? "  (previous step 3c; psi_d, w equal)" : "  (previous step 3c; psi_d or w DIFFER)");
    line("ours  step 3c foreground trace, paper's", t_trace_paper, "  (miss_fallback off)");
    line("ours  step 4  static IBL (rho_theta)", t_static, "  (with psi_r: when an eye moves)");
    line("ours  step 5  composite + split-sum", t_comp, "  (reflectance from step 4)");
    line("ours  step 5, reflectance looked up per frame", t_comp_lookup,
         comp_equal ? "  (previous step 5; psi_f equal)" : "  (previous step 5; psi_f DIFFERS)");
    line("ours  total per frame, eyes still",
         {t_pyr.wall + t_grid.wall + t_trace.wall + t_comp.wall, t_pyr.cpu + t_grid.cpu + t_trace.cpu + t_comp.cpu}, "");
    line("ibl   env map at object centre + prefilter", t_env, "");
    line("ibl   lookups for all reflections", t_ibl, "");
    line("ibl   total", {t_env.wall + t_ibl.wall, t_env.cpu + t_ibl.cpu}, "");
    line("baseline: memcpy of the four HDR views", t_copy, "");
    std::printf("  trace output: %zu pixels with w > 0, sum psi_d %.6e, sum w %.6e\n", weighted, sum_d, sum_w);

}

/// The trace's own reflected rays, one thread, intersection only: grid densities against Embree.
void bench_trace_rays(const std::array<HitBuffer, 4>& hits, const Foreground& fg) {
    std::vector<glm::vec3> ro, rd;
    for (auto& h : hits)
        for (size_t i = 0; i < h.valid.size(); ++i)
            if (h.valid[i]) {
                ro.push_back(h.position[i]);
                rd.push_back(h.reflected[i]);
            }
    std::printf("\nthe trace's %zu reflected rays, 1 thread, intersection only (best of 3)\n", ro.size());
    std::printf("  %-40s %10s %12s %8s\n", "structure", "build ms", "Mrays/s", "hit %");
    size_t ref_hits = 0;
    for (float per_cell : {4.0f, 8.0f, 16.0f}) {
        PointGrid grid;
        double gb = best_of(3, [&] { grid.build(fg.discs, per_cell); });
        size_t nh = 0;
        double gr = best_of(3, [&] {
            nh = 0;
            for (size_t i = 0; i < ro.size(); ++i) nh += grid.intersect(ro[i], rd[i], 1e-4f, 1e4f) ? 1 : 0;
        });
        if (per_cell == 8.0f) ref_hits = nh;
        std::string name = "voxel grid (" + std::to_string(int(per_cell)) + " pts/cell) + walk";
        std::printf("  %-40s %10.2f %12.2f %8.2f   %dx%dx%d cells\n", name.c_str(), gb, ro.size() / gr * 1e-3,
                    100.0 * nh / ro.size(), grid.dims().x, grid.dims().y, grid.dims().z);
    }
    {
        DiscBvh bvh;
        double bb = best_of(1, [&] { bvh.build(fg.discs, BuildQuality::kMedium); });
        size_t nh = 0;
        double er = best_of(3, [&] {
            nh = 0;
            for (size_t i = 0; i < ro.size(); ++i) nh += bvh.intersect(ro[i], rd[i], 1e-4f, 1e4f) ? 1 : 0;
        });
        std::printf("  %-40s %10.2f %12.2f %8.2f   (baseline; grid 8 pts/cell found %zu hits)\n",
                    "embree disc BVH, medium quality", bb, ro.size() / er * 1e-3, 100.0 * nh / ro.size(), ref_hits);
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::string exhibit = argc > 1 ? argv[1] : std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/living_room.yaml";
    int view_size = argc > 2 ? std::atoi(argv[2]) : 512;
    int embree_threads = argc > 3 ? std::atoi(argv[3]) : 1;
    const bool frame_only = argc > 4 && std::string(argv[4]) == "frame";
    set_embree_threads(embree_threads);
    std::printf("bench_reflection: exhibit %s, views %dx%d, Embree device threads %d\n\n", exhibit.c_str(),
                view_size, view_size, embree_threads);
    if (!frame_only) bench_structures();

    SetupOptions so;
    so.exhibit = exhibit;
    so.view_size = view_size;
    auto setup = load_setup(so);
    if (!setup) {
        std::fprintf(stderr, "%s\n", setup.error().message.c_str());
        return 1;
    }
    MeshBvh mesh;
    mesh.build(setup->mesh);
    std::array<HitBuffer, 4> hits;
    const double t_hits = best_of(1, [&] { for (int k = 0; k < 4; ++k) mesh.hit_points(setup->views[k], hits[k], 2); });
    std::vector<Image3> colors;
    std::vector<ImageF> masks;
    Foreground fg = synthetic_foreground(colors, masks);
    bench_frame(*setup, view_size, t_hits, hits, colors, masks, fg);
    bench_trace_rays(hits, fg);
    return 0;
}
