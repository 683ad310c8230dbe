#include "nodes/reflection_tracer/scene_setup.hpp"

#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "shared/core/atomic_file.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/image_io.hpp"
#include "shared/synth/renderer.hpp"

namespace holo::rt {

Mesh object_mesh(const scene::Exhibit& ex, std::vector<ggx::Material>& materials) {
    Mesh m;
    materials.clear();
    for (size_t p = 0; p < ex.object.parts.size(); ++p) {
        const scene::VirtualPart& part = ex.object.parts[p];
        uint32_t base = uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), part.mesh.positions.begin(), part.mesh.positions.end());
        m.normals.insert(m.normals.end(), part.mesh.normals.begin(), part.mesh.normals.end());
        for (const glm::uvec3& t : part.mesh.triangles) {
            m.triangles.push_back(t + glm::uvec3(base));
            m.material_of_triangle.push_back(uint16_t(p));
        }
        materials.push_back(part.material);
    }
    if (m.normals.size() != m.positions.size()) m.normals.clear();
    if (materials.empty()) materials.push_back(ggx::Material{});
    return m;
}

std::string default_cache_dir() { return (files::cache_root() / "tracer").string(); }

namespace {

Result<cv::Mat> render_theta(const scene::Exhibit& ex, int threads) {
    auto bg = synth::background_scene(ex);
    if (!bg) return bg.error();
    return synth::render_panorama(**bg, ex.panorama_position(), int(ex.panorama.width), int(ex.panorama.height), 2,
                                  threads);
}

// theta: the given EXR, or rendered once from the exhibit's static background (the same renderer
// `holo scene panorama` uses) and kept in the cache. Tracers of parallel runs may render the same
// panorama at once: each writes its own temporary file and renames it into place, so whichever
// finishes last replaces an identical file, and a cached file that cannot be read (written by a
// build without atomic writes, or damaged) is rendered again instead of failing the start-up.
Result<cv::Mat> load_theta(const scene::Exhibit& ex, const SetupOptions& opt) {
    if (!opt.panorama.empty()) return synth::read_exr(opt.panorama);
    if (opt.cache_dir.empty()) return render_theta(ex, opt.prefilter.threads);
    const std::string path = fmt::format("{}/theta_{}_{}x{}.exr", opt.cache_dir, ex.content_hash, ex.panorama.width,
                                         ex.panorama.height);
    if (std::filesystem::exists(path))
        if (auto cached = synth::read_exr(path)) return cached;
    auto theta = render_theta(ex, opt.prefilter.threads);
    if (!theta) return theta;
    // A cache that cannot be written costs the next start-up time, not correctness.
    (void)synth::write_exr(path, *theta);
    return theta;
}

}  // namespace

Result<Setup> load_setup(const SetupOptions& opt) {
    auto ex = scene::load_exhibit(opt.exhibit);
    if (!ex) return ex.error();
    if (opt.view_size > 0) ex->views.width = ex->views.height = uint32_t(opt.view_size);
    Setup s;
    s.mesh = object_mesh(*ex, s.scene.materials);
    if (s.mesh.triangles.empty()) return make_error("{}: the virtual object has no triangles", opt.exhibit);
    for (int k = 0; k < 4; ++k) s.views[size_t(k)] = ViewCamera::from_info(ex->view_info(k));
    s.object_centre = ex->object.center();

    auto pano = load_theta(*ex, opt);
    if (!pano) return pano.error();
    const cv::Mat& m = *pano;
    if (m.type() != CV_32FC3 || m.cols < 8 || m.rows < 4)
        return make_error("{}: panorama must be an RGB float EXR, found {}x{} type {}",
                          opt.panorama.empty() ? "the rendered panorama" : opt.panorama, m.cols, m.rows, m.type());
    Image3 theta(m.cols, m.rows);
    for (int y = 0; y < m.rows; ++y) {
        const cv::Vec3f* row = m.ptr<cv::Vec3f>(y);
        for (int x = 0; x < m.cols; ++x) theta.at(x, y) = glm::vec3(row[x][0], row[x][1], row[x][2]);
    }

    auto t0 = std::chrono::steady_clock::now();
    uint64_t key = prefilter_key(theta, opt.prefilter);
    std::string cache;
    if (!opt.cache_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(opt.cache_dir, ec);
        cache = fmt::format("{}/rho_theta_{:016x}.bin", opt.cache_dir, key);
        if (auto cached = load_env_pyramid(cache, key)) {
            s.scene.environment = std::move(cached.value());
            s.prefilter_from_cache = true;
        }
    }
    if (!s.prefilter_from_cache) {
        s.scene.environment = prefilter_environment(theta, opt.prefilter);
        if (!cache.empty()) {
            // A cache that cannot be written costs the next start-up time, not correctness.
            (void)save_env_pyramid(cache, key, s.scene.environment);
        }
    }
    s.scene.lut = build_dfg_lut(opt.lut_size, opt.lut_samples);
    s.prefilter_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return s;
}

}  // namespace holo::rt
