// bench_scene: timings of the synthetic renderer, the sensor model and the ground-truth path
// tracer per thread count, with a raw Embree rtcIntersect1 throughput on the same scene as the
// baseline (docs/perf/scene.md). Usage: bench_scene [EXHIBIT] [--quick]

#include <chrono>
#include <ctime>
#include <cstdio>
#include <string>

#include "shared/pathtracer/pathtracer.hpp"
#include "shared/scene/ray_scene.hpp"
#include "shared/synth/renderer.hpp"
#include "shared/synth/sensor_model.hpp"

using namespace holo;

namespace {
double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
/// Process CPU time (all threads): on a machine shared with other jobs, work per CPU-second is
/// the number that does not depend on how much of the machine this process got.
double cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }


void row(const char* what, int threads, double ms, double mrays_s, double mrays_cpu_s) {
    std::printf("%-44s %8d %12.2f %14.2f %14.2f\n", what, threads, ms, mrays_s, mrays_cpu_s);
}

/// The baseline: Embree's own single-ray throughput on the camera scene.
void bench_raw_embree(const scene::RayScene& cams, const glm::vec3& from, bool quick) {
    for (int t : {1, 2}) {
        const int rays = quick ? 200000 : 1000000;
        const double c0 = cpu_s();
        const double rps = scene::measure_raw_embree_rays_per_s(cams, from, rays, t);
        const double c = cpu_s() - c0;
        row("raw Embree rtcIntersect1, random directions", t, 1e3 * rays / rps, rps / 1e6, rays / c / 1e6);
    }
}

void bench_render_camera(const scene::RayScene& cams, const msgs::CameraInfo& info, int reps) {
    const double camera_rays = double(info.width) * info.height;
    for (int t : {1, 2}) {
        synth::RgbdImage img;
        synth::render_camera(cams, info, img, 1, t);  // warm-up
        const double t0 = now_s(), c0 = cpu_s();
        for (int r = 0; r < reps; ++r) synth::render_camera(cams, info, img, 1, t);
        const double s = (now_s() - t0) / reps, c = (cpu_s() - c0) / reps;
        row("render_camera (1 ray/px, 16-ray packets)", t, 1e3 * s, camera_rays / s / 1e6, camera_rays / c / 1e6);
    }
    // 2 x 2 samples per pixel take the single-ray path (rtcIntersect1): the packet gain.
    synth::RgbdImage img;
    const double t0 = now_s(), c0 = cpu_s();
    synth::render_camera(cams, info, img, 2, 1);
    const double s = now_s() - t0, c = cpu_s() - c0;
    row("render_camera (2x2 ss, single rays)", 1, 1e3 * s, 4 * camera_rays / s / 1e6, 4 * camera_rays / c / 1e6);
}

/// The sensor model with every effect, with each effect alone, and off.
void bench_sensor_model(const scene::RayScene& cams, const scene::Exhibit& ex, const msgs::CameraInfo& info, int reps) {
    synth::RgbdImage img;
    synth::render_camera(cams, info, img, 1, 2);
    cv::Mat rgb, depth;
    auto time_model = [&](const scene::SensorModel& m, const std::string& label) {
        const double t0 = now_s();
        for (int r = 0; r < reps; ++r)
            synth::apply_sensor_model(m, info, 0, static_cast<uint64_t>(r), img.radiance, img.depth, rgb, depth);
        std::printf("%-44s %8d %12.2f %14s\n", label.c_str(), 1, 1e3 * (now_s() - t0) / reps, "-");
    };
    time_model(ex.sensor, "apply_sensor_model (all effects on)");
    const char* names[] = {"depth_noise", "edge_holes", "textureless_holes", "flying_pixels", "flicker", "color_noise"};
    for (int e = 0; e < 6; ++e) {
        scene::SensorModel one = ex.sensor;
        bool* flags[] = {&one.depth_noise, &one.edge_holes, &one.textureless_holes, &one.flying_pixels,
                         &one.flicker, &one.color_noise};
        for (bool* f : flags) *f = false;
        *flags[e] = true;
        time_model(one, std::string("apply_sensor_model (only ") + names[e] + ")");
    }
    scene::SensorModel off = ex.sensor;
    off.enabled = false;
    time_model(off, "apply_sensor_model (off: sRGB + range only)");
}

void bench_panorama(const scene::Exhibit& ex) {
    auto bg = synth::background_scene(ex);
    if (!bg) return;
    const double t0 = now_s();
    cv::Mat pano = synth::render_panorama(**bg, ex.panorama.position, 1024, 512, 2, 2);
    const double s = now_s() - t0;
    std::printf("%-44s %8d %12.2f %14.2f\n", "render_panorama 1024x512, 2x2 ss", 2, 1e3 * s, 1024 * 512 * 4 / s / 1e6);
}

/// The ground-truth path tracer on view 0 at a small size.
void bench_pathtracer(const scene::RayScene& full, const scene::Exhibit& ex, bool quick) {
    std::printf("\n%-44s %8s %12s %14s %14s\n", "path tracer (view 0, 5 bounces)", "threads", "s", "Mrays/s",
                "Mrays/cpu-s");
    scene::Exhibit small = ex;
    small.views.width = small.views.height = quick ? 96 : 192;
    for (int t : {1, 2}) {
        pathtracer::Options o;
        o.spp = quick ? 8 : 32;
        o.threads = t;
        const double c0 = cpu_s();
        pathtracer::ViewImage img = pathtracer::render_view(full, small.view_info(0), o);
        const double c = cpu_s() - c0;
        char label[64];
        std::snprintf(label, sizeof label, "%ux%u, %d spp", small.views.width, small.views.height, o.spp);
        row(label, t, img.seconds, img.rays / img.seconds / 1e6, img.rays / c / 1e6);
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::string path = std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/living_room.yaml";
    bool quick = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") quick = true;
        else path = a;
    }
    auto ex = scene::load_exhibit(path);
    if (!ex) {
        std::fprintf(stderr, "%s\n", ex.error().message.c_str());
        return 2;
    }
    auto cams = synth::camera_scene(*ex);
    auto full = scene::RayScene::build(*ex);
    if (!cams || !full) return 1;
    (*cams)->set_time(4.0);
    (*full)->set_time(4.0);
    const int reps = quick ? 3 : 10;
    std::printf("exhibit %s, camera %ux%u, view %ux%u\n\n", ex->name.c_str(), ex->camera_model.width,
                ex->camera_model.height, ex->views.width, ex->views.height);
    std::printf("%-44s %8s %12s %14s %14s\n", "measurement", "threads", "ms", "Mrays/s", "Mrays/cpu-s");
    bench_raw_embree(**cams, ex->cameras[0].position, quick);
    const msgs::CameraInfo info = ex->camera_info(0);
    bench_render_camera(**cams, info, reps);
    bench_sensor_model(**cams, *ex, info, reps);
    bench_panorama(*ex);
    bench_pathtracer(**full, *ex, quick);
    return 0;
}
