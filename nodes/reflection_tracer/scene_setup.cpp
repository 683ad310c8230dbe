#include "nodes/reflection_tracer/scene_setup.hpp"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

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

Result<Image3> to_image3(const cv::Mat& m, const std::string& what) {
    if (m.type() != CV_32FC3 || m.cols < 8 || m.rows < 4)
        return make_error("{}: panorama must be an RGB float EXR, found {}x{} type {}", what, m.cols, m.rows, m.type());
    Image3 theta(m.cols, m.rows);
    for (int y = 0; y < m.rows; ++y) {
        const cv::Vec3f* row = m.ptr<cv::Vec3f>(y);
        for (int x = 0; x < m.cols; ++x) theta.at(x, y) = glm::vec3(row[x][0], row[x][1], row[x][2]);
    }
    return theta;
}

}  // namespace

namespace {

uint64_t fnv1a(uint64_t h, const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) { h = (h ^ b[i]) * 1099511628211ull; }
    return h;
}

// The cached theta of an exhibit is named by the exhibit's content hash (load_theta), so the
// prefiltered rho_theta made from it can be named by the same hash and the prefilter options:
// a start-up that finds it reads neither theta (a ZIP-compressed EXR) nor hashes its pixels.
uint64_t exhibit_prefilter_key(const scene::Exhibit& ex, const PrefilterOptions& opt) {
    uint64_t h = fnv1a(1469598103934665603ull, ex.content_hash.data(), ex.content_hash.size());
    const int fields[7] = {int(ex.panorama.width), int(ex.panorama.height), opt.levels, opt.base_width,
                           opt.min_width, opt.samples, 1 /* version of this key */};
    return fnv1a(h, fields, sizeof(fields));
}

// The split-sum DFG table is the same for every exhibit; computing it takes size^2 x samples GGX
// samples (10^6 by default, about a third of the tracer's start-up CPU), so it is kept in the
// cache. A cached table is used only if two of its cells, computed again here, match bit for
// bit: a build whose GGX sampling differs recomputes and replaces it.
constexpr char kLutMagic[8] = {'H', 'O', 'L', 'O', 'D', 'F', 'G', '1'};

bool lut_probe_matches(const DfgLut& lut, int samples) {
    const int n = lut.size;
    for (const auto& [i, j] : {std::pair{n / 2, n / 3}, std::pair{1, n - 1}}) {
        const glm::vec2 v = integrate_dfg((float(i) + 0.5f) / float(n), float(j) / float(n - 1), samples);
        const glm::vec2 c = lut.ab[size_t(j) * size_t(n) + size_t(i)];
        if (std::memcmp(&v, &c, sizeof(v)) != 0) return false;
    }
    return true;
}

std::optional<DfgLut> read_dfg_lut(const std::string& path, int size, int samples) {
    std::ifstream f(path, std::ios::binary);
    char magic[8];
    int32_t hdr[2];
    if (!f.read(magic, 8) || std::memcmp(magic, kLutMagic, 8) != 0 ||
        !f.read(reinterpret_cast<char*>(hdr), sizeof(hdr)) || hdr[0] != size || hdr[1] != samples)
        return std::nullopt;
    DfgLut lut;
    lut.size = size;
    lut.ab.resize(size_t(size) * size_t(size));
    if (!f.read(reinterpret_cast<char*>(lut.ab.data()), std::streamsize(lut.ab.size() * sizeof(glm::vec2))))
        return std::nullopt;
    if (!lut_probe_matches(lut, samples)) return std::nullopt;
    return lut;
}

DfgLut cached_dfg_lut(const std::string& cache_dir, int size, int samples) {
    size = std::max(size, 2);
    if (cache_dir.empty()) return build_dfg_lut(size, samples);
    const std::string path = fmt::format("{}/dfg_lut_{}_{}.bin", cache_dir, size, samples);
    if (auto lut = read_dfg_lut(path, size, samples)) return std::move(*lut);
    DfgLut lut = build_dfg_lut(size, samples);
    std::string bytes(kLutMagic, 8);
    const int32_t hdr[2] = {size, samples};
    bytes.append(reinterpret_cast<const char*>(hdr), sizeof(hdr));
    bytes.append(reinterpret_cast<const char*>(lut.ab.data()), lut.ab.size() * sizeof(glm::vec2));
    // A cache that cannot be written costs the next start-up time, not correctness.
    (void)files::write_file_atomic(path, bytes);
    return lut;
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

    auto t0 = std::chrono::steady_clock::now();
    if (!opt.cache_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(opt.cache_dir, ec);
    }
    // theta rendered from the exhibit (no panorama file given): rho_theta named by the exhibit.
    if (opt.panorama.empty() && !opt.cache_dir.empty()) {
        const uint64_t key = exhibit_prefilter_key(*ex, opt.prefilter);
        const std::string cache = fmt::format("{}/rho_theta_exhibit_{:016x}.bin", opt.cache_dir, key);
        if (auto cached = load_env_pyramid(cache, key)) {
            s.scene.environment = std::move(cached.value());
            s.prefilter_from_cache = true;
        } else {
            auto pano = load_theta(*ex, opt);
            if (!pano) return pano.error();
            auto theta = to_image3(*pano, "the rendered panorama");
            if (!theta) return theta.error();
            s.scene.environment = prefilter_environment(*theta, opt.prefilter);
            // A cache that cannot be written costs the next start-up time, not correctness.
            (void)save_env_pyramid(cache, key, s.scene.environment);
        }
    } else {
        auto pano = load_theta(*ex, opt);
        if (!pano) return pano.error();
        auto theta = to_image3(*pano, opt.panorama.empty() ? "the rendered panorama" : opt.panorama);
        if (!theta) return theta.error();
        // A panorama file may change under its name: its rho_theta is named by its pixels.
        const uint64_t key = prefilter_key(*theta, opt.prefilter);
        std::string cache;
        if (!opt.cache_dir.empty()) {
            cache = fmt::format("{}/rho_theta_{:016x}.bin", opt.cache_dir, key);
            if (auto cached = load_env_pyramid(cache, key)) {
                s.scene.environment = std::move(cached.value());
                s.prefilter_from_cache = true;
            }
        }
        if (!s.prefilter_from_cache) {
            s.scene.environment = prefilter_environment(*theta, opt.prefilter);
            if (!cache.empty()) (void)save_env_pyramid(cache, key, s.scene.environment);
        }
    }
    s.scene.lut = cached_dfg_lut(opt.cache_dir, opt.lut_size, opt.lut_samples);
    s.prefilter_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return s;
}

}  // namespace holo::rt
