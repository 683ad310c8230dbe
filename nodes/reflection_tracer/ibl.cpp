#include "nodes/reflection_tracer/ibl.hpp"

#include <cstdio>
#include <cstring>
#include <memory>

#include "nodes/reflection_tracer/parallel.hpp"
#include "shared/core/atomic_file.hpp"
#include "shared/material/ggx.hpp"

namespace holo::rt {

glm::vec3 equirect_direction(float u, float v, int width, int height) {
    float phi = (0.5f - u / float(width)) * 2.0f * ggx::kPi;
    float theta = v / float(height) * ggx::kPi;
    float st = std::sin(theta);
    return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
}

glm::vec2 equirect_pixel(const glm::vec3& d, int width, int height) {
    float phi = std::atan2(d.y, d.x);
    float theta = std::acos(std::clamp(d.z, -1.0f, 1.0f));
    return {(0.5f - phi / (2.0f * ggx::kPi)) * float(width), theta / ggx::kPi * float(height)};
}

namespace {
glm::vec3 lookup_level(const Image3& img, const glm::vec3& d) {
    glm::vec2 p = equirect_pixel(d, img.width, img.height);
    return sample_bilinear_wrap_x(img, p.x, p.y);
}

glm::vec3 lookup_lod(const std::vector<Image3>& chain, const glm::vec3& d, float lod) {
    lod = std::clamp(lod, 0.0f, float(chain.size() - 1));
    int l0 = int(lod);
    int l1 = std::min(l0 + 1, int(chain.size()) - 1);
    float f = lod - float(l0);
    glm::vec3 a = lookup_level(chain[size_t(l0)], d);
    if (f <= 0.0f || l1 == l0) return a;
    return a * (1.0f - f) + lookup_level(chain[size_t(l1)], d) * f;
}
}  // namespace

glm::vec3 EnvPyramid::lookup(const glm::vec3& d, float roughness) const {
    if (levels.empty()) return glm::vec3(0.0f);
    float f = std::clamp(roughness, 0.0f, 1.0f) * float(levels.size() - 1);
    int l0 = std::min(int(f), int(levels.size()) - 1);
    int l1 = std::min(l0 + 1, int(levels.size()) - 1);
    float t = f - float(l0);
    glm::vec3 a = lookup_level(levels[size_t(l0)], d);
    if (t <= 1e-6f || l1 == l0) return a;
    return a * (1.0f - t) + lookup_level(levels[size_t(l1)], d) * t;
}

std::vector<Image3> box_mip_chain(const Image3& img, int min_width) {
    std::vector<Image3> chain{img};
    while (chain.back().width / 2 >= std::max(min_width, 2) && chain.back().height / 2 >= 1) {
        const Image3& s = chain.back();
        Image3 d(s.width / 2, s.height / 2);
        for (int y = 0; y < d.height; ++y)
            for (int x = 0; x < d.width; ++x)
                d.at(x, y) = (s.at(2 * x, 2 * y) + s.at(2 * x + 1, 2 * y) + s.at(2 * x, 2 * y + 1) +
                              s.at(2 * x + 1, 2 * y + 1)) * 0.25f;
        chain.push_back(std::move(d));
    }
    return chain;
}

EnvPyramid prefilter_environment(const Image3& panorama, const PrefilterOptions& opt) {
    EnvPyramid out;
    const int levels = std::max(opt.levels, 1);
    out.levels.push_back(panorama);
    if (levels == 1) return out;
    std::vector<Image3> chain = box_mip_chain(panorama, 8);
    // Filtered importance sampling (Krivanek & Colbert 2008): each sample reads the source mip
    // whose texel covers the sample's share of solid angle, so few samples give no fireflies.
    const float texel_solid_angle = 4.0f * ggx::kPi / float(panorama.width * panorama.height);
    const uint32_t n = uint32_t(std::max(opt.samples, 1));
    const glm::vec3 wo(0.0f, 0.0f, 1.0f);
    for (int m = 1; m < levels; ++m) {
        float roughness = float(m) / float(levels - 1);
        float alpha = ggx::alpha_from_roughness(roughness);
        ggx::Material mat{glm::vec3(1.0f), roughness};
        int w = std::max(opt.min_width, opt.base_width >> (m - 1));
        w = std::min(w, panorama.width);
        Image3 level(w, std::max(w / 2, 1));
        parallel_for(level.height, opt.threads, [&](int y) {
            for (int x = 0; x < level.width; ++x) {
                glm::vec3 r = equirect_direction(float(x) + 0.5f, float(y) + 0.5f, level.width,
                                                 level.height);
                glm::vec3 t, b;
                ggx::basis(r, t, b);
                glm::vec3 sum(0.0f);
                float wsum = 0.0f;
                for (uint32_t i = 0; i < n; ++i) {
                    glm::vec2 xi = hammersley(i, n);
                    ggx::Sample s = ggx::sample(mat, wo, xi.x, xi.y);
                    if (s.wi.z <= 0.0f) continue;
                    float pdf = ggx::pdf_visible(wo, s.wi, alpha);
                    float lod = pdf > 0.0f
                        ? 0.5f * std::log2(1.0f / (float(n) * pdf * texel_solid_angle)) + 1.0f
                        : float(chain.size() - 1);
                    glm::vec3 d = t * s.wi.x + b * s.wi.y + r * s.wi.z;
                    sum += lookup_lod(chain, d, lod) * s.weight.x;
                    wsum += s.weight.x;
                }
                level.at(x, y) = wsum > 0.0f ? sum / wsum : glm::vec3(0.0f);
            }
        }, 2);
        out.levels.push_back(std::move(level));
    }
    return out;
}

glm::vec2 integrate_dfg(float n_dot_v, float roughness, int samples) {
    n_dot_v = std::clamp(n_dot_v, 1e-4f, 1.0f);
    glm::vec3 wo(std::sqrt(1.0f - n_dot_v * n_dot_v), 0.0f, n_dot_v);
    // F0 = 1 in x gives G2/G1 (= A + B); F0 = 0 in y gives the Schlick term alone (= B).
    ggx::Material probe{glm::vec3(1.0f, 0.0f, 0.0f), roughness};
    double ab = 0.0, b = 0.0;
    uint32_t n = uint32_t(std::max(samples, 1));
    for (uint32_t i = 0; i < n; ++i) {
        glm::vec2 xi = hammersley(i, n);
        ggx::Sample s = ggx::sample(probe, wo, xi.x, xi.y);
        ab += s.weight.x;
        b += s.weight.y;
    }
    return {float((ab - b) / n), float(b / n)};
}

DfgLut build_dfg_lut(int size, int samples) {
    DfgLut lut;
    lut.size = std::max(size, 2);
    lut.ab.resize(size_t(lut.size) * size_t(lut.size));
    for (int j = 0; j < lut.size; ++j)
        for (int i = 0; i < lut.size; ++i)
            lut.ab[size_t(j) * size_t(lut.size) + size_t(i)] =
                integrate_dfg((float(i) + 0.5f) / float(lut.size), float(j) / float(lut.size - 1),
                              samples);
    return lut;
}

glm::vec2 DfgLut::lookup(float n_dot_v, float roughness) const {
    if (size == 0) return {1.0f, 0.0f};
    float fx = std::clamp(n_dot_v * float(size) - 0.5f, 0.0f, float(size - 1));
    float fy = std::clamp(roughness, 0.0f, 1.0f) * float(size - 1);
    int x0 = std::min(int(fx), size - 1), y0 = std::min(int(fy), size - 1);
    int x1 = std::min(x0 + 1, size - 1), y1 = std::min(y0 + 1, size - 1);
    float ax = fx - float(x0), ay = fy - float(y0);
    auto at = [&](int x, int y) { return ab[size_t(y) * size_t(size) + size_t(x)]; };
    return (at(x0, y0) * (1.0f - ax) + at(x1, y0) * ax) * (1.0f - ay) +
           (at(x0, y1) * (1.0f - ax) + at(x1, y1) * ax) * ay;
}

uint64_t prefilter_key(const Image3& panorama, const PrefilterOptions& opt) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&](const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) { h ^= b[i]; h *= 1099511628211ull; }
    };
    int hdr[6] = {panorama.width, panorama.height, opt.levels, opt.base_width, opt.min_width,
                  opt.samples};
    mix(hdr, sizeof(hdr));
    mix(panorama.px.data(), panorama.px.size() * sizeof(glm::vec3));
    return h;
}

namespace {
constexpr char kMagic[8] = {'H', 'O', 'L', 'O', 'E', 'N', 'V', '1'};
struct FileCloser { void operator()(std::FILE* f) const { if (f) std::fclose(f); } };
using File = std::unique_ptr<std::FILE, FileCloser>;
}  // namespace

Result<EnvPyramid> load_env_pyramid(const std::string& path, uint64_t key) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return make_error("{}: cannot open prefilter cache", path);
    char magic[8];
    uint64_t k = 0;
    uint32_t count = 0;
    if (std::fread(magic, 8, 1, f.get()) != 1 || std::memcmp(magic, kMagic, 8) != 0 ||
        std::fread(&k, 8, 1, f.get()) != 1 || std::fread(&count, 4, 1, f.get()) != 1)
        return make_error("{}: not a prefilter cache", path);
    if (k != key) return make_error("{}: cache is for another panorama or options", path);
    EnvPyramid p;
    for (uint32_t i = 0; i < count; ++i) {
        int32_t wh[2];
        if (std::fread(wh, 4, 2, f.get()) != 2 || wh[0] <= 0 || wh[1] <= 0 || wh[0] > 65536 ||
            wh[1] > 65536)
            return make_error("{}: truncated prefilter cache", path);
        Image3 img(wh[0], wh[1]);
        if (std::fread(img.px.data(), sizeof(glm::vec3), img.px.size(), f.get()) != img.px.size())
            return make_error("{}: truncated prefilter cache", path);
        p.levels.push_back(std::move(img));
    }
    return p;
}

Result<void> save_env_pyramid(const std::string& path, uint64_t key, const EnvPyramid& p) {
    // A name of this process's own: tracers of parallel runs save the same pyramid at once.
    const std::string tmp = files::temp_path_for(path).string();
    {
        File f(std::fopen(tmp.c_str(), "wb"));
        if (!f) return make_error("{}: cannot write prefilter cache", tmp);
        uint32_t count = uint32_t(p.levels.size());
        bool ok = std::fwrite(kMagic, 8, 1, f.get()) == 1 && std::fwrite(&key, 8, 1, f.get()) == 1 &&
                  std::fwrite(&count, 4, 1, f.get()) == 1;
        for (const Image3& img : p.levels) {
            int32_t wh[2] = {img.width, img.height};
            ok = ok && std::fwrite(wh, 4, 2, f.get()) == 2 &&
                 std::fwrite(img.px.data(), sizeof(glm::vec3), img.px.size(), f.get()) ==
                     img.px.size();
        }
        if (!ok) {
            std::remove(tmp.c_str());
            return make_error("{}: short write of prefilter cache", tmp);
        }
    }
    return files::commit_temp(tmp, path);
}

}  // namespace holo::rt
