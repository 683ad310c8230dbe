#include "shared/pathtracer/pathtracer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "shared/core/hash.hpp"
#include "shared/core/parallel.hpp"
#include "shared/material/ggx.hpp"
#include "shared/scene/projection.hpp"

namespace holo::pathtracer {
namespace {

/// PCG32 (O'Neill): small state, good enough statistics for Monte Carlo.
struct Pcg32 {
    uint64_t state, inc;
    Pcg32(uint64_t seed, uint64_t stream) : state(0), inc((stream << 1u) | 1u) {
        next();
        state += seed;
        next();
    }
    uint32_t next() {
        uint64_t old = state;
        state = old * 6364136223846793005ull + inc;
        auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        auto rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
    }
    float uniform() { return static_cast<float>(next() >> 8) * 0x1p-24f; }
};

constexpr float kEps = 1e-4f;

/// The eye sees the object through the pyramid glass and nothing else (the views show the object on
/// black), so a primary ray passes through every other surface: a visitor standing between the
/// eye position and the pyramid must not hide it.
bool primary_object_hit(const scene::RayScene& rs, const glm::vec3& eye, const glm::vec3& dir, scene::Hit& hit,
                        uint64_t& rays) {
    float t0 = 0.0f;
    for (int skip = 0; skip < 32; ++skip) {
        ++rays;
        if (!rs.intersect(eye, dir, t0, std::numeric_limits<float>::infinity(), hit)) return false;
        if (hit.kind == scene::HitKind::kObject) return true;
        t0 = hit.t + kEps;
    }
    return false;
}

/// One path from the eye through image point (x, y); returns radiance and counts rays. `end`, when
/// given, receives the kind of surface the path ended on (kNone: it left the scene, was absorbed
/// or missed the object) and its throughput there, for the split of split.hpp.
glm::vec3 trace_path(const scene::RayScene& rs, const glm::vec3& eye, glm::vec3 dir, const Options& opt, Pcg32& rng,
                     uint64_t& rays, bool* primary_object, PathEnd* end = nullptr) {
    glm::vec3 throughput(1.0f), org = eye;
    const float inf = std::numeric_limits<float>::infinity();
    scene::Hit hit;
    for (int bounce = 0;; ++bounce) {
        if (bounce == 0) {
            bool on = primary_object_hit(rs, org, dir, hit, rays);
            if (primary_object) *primary_object = on;
            if (!on) return glm::vec3(0.0f);
        } else {
            ++rays;
            if (!rs.intersect(org, dir, kEps, inf, hit)) return throughput * opt.environment;
        }
        if (hit.kind != scene::HitKind::kObject) {
            if (end) *end = {hit.kind, throughput};
            return throughput * rs.emitted(hit);
        }
        if (bounce >= opt.max_bounces) return glm::vec3(0.0f);
        glm::vec3 wo_world = -dir;
        // Two-sided: a mesh seen from behind (an open vessel's inside) reflects like its front.
        glm::vec3 ng = hit.geometric_normal, ns = hit.shading_normal;
        if (glm::dot(ng, wo_world) < 0.0f) ng = -ng;
        if (glm::dot(ns, ng) < 0.0f) ns = -ns;
        if (glm::dot(ns, wo_world) <= 1e-4f) {
            // Interpolated normal facing away from the eye at a silhouette: fall back to the face's.
            ns = ng;
        }
        glm::vec3 t, b;
        ggx::basis(ns, t, b);
        glm::vec3 wo(glm::dot(wo_world, t), glm::dot(wo_world, b), glm::dot(wo_world, ns));
        float u1 = rng.uniform(), u2 = rng.uniform();
        ggx::Sample s = ggx::sample(rs.material(hit), wo, u1, u2);
        if (s.weight == glm::vec3(0.0f)) return glm::vec3(0.0f);
        glm::vec3 wi = s.wi.x * t + s.wi.y * b + s.wi.z * ns;
        if (glm::dot(wi, ng) <= 0.0f) return glm::vec3(0.0f);  // would leave through the surface
        throughput *= s.weight;
        org = hit.position + ng * kEps;
        dir = glm::normalize(wi);
    }
}

void draw_progress(const char* label, int done, int total, double elapsed_s) {
    const int width = 30;
    int filled = total > 0 ? done * width / total : width;
    double eta = done > 0 ? elapsed_s * (total - done) / done : 0.0;
    char bar[width + 1];
    for (int i = 0; i < width; ++i) bar[i] = i < filled ? '#' : '.';
    bar[width] = 0;
    // One fprintf per update so the line is written whole.
    std::fprintf(stderr, "\r%s [%s] %d/%d spp %.1fs eta %.1fs   %s", label, bar, done, total, elapsed_s, eta,
                 done >= total ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace

ViewImage render_view(const scene::RayScene& rs, const msgs::CameraInfo& view, const Options& opt,
                      const PassCallback& on_pass) {
    const int w = static_cast<int>(view.width), h = static_cast<int>(view.height);
    const int spp = std::max(opt.spp, 1);
    const int pass = std::max(opt.pass_spp, 1);
    // Double accumulators: at thousands of samples a float sum's rounding (~1e-7 x N relative)
    // would reach the size of the Monte Carlo error the ground truth is meant to be below.
    cv::Mat sum(h, w, CV_64FC3, cv::Scalar::all(0));
    ViewImage img;
    img.coverage = cv::Mat(h, w, CV_8UC1, cv::Scalar(0));
    glm::dmat4 wfc = scene::world_from_camera_d(view);
    glm::mat3 rot(wfc);
    glm::vec3 eye(wfc[3]);
    const int threads = resolve_threads(opt.threads);
    std::vector<uint64_t> rays_per_row(h, 0);
    const uint64_t seed_key = splitmix(opt.seed);
    // Coverage from the pixel centre, independent of the jittered samples.
    {
        scene::Hit hit;
        uint64_t rays = 0;
        for (int v = 0; v < h; ++v)
            for (int u = 0; u < w; ++u) {
                glm::vec3 d = glm::normalize(rot * glm::vec3(scene::pinhole_ray(view, u + 0.5, v + 0.5)));
                if (primary_object_hit(rs, eye, d, hit, rays)) img.coverage.at<uint8_t>(v, u) = 255;
            }
    }
    auto t0 = std::chrono::steady_clock::now();
    for (int s0 = 0; s0 < spp; s0 += pass) {
        const int s1 = std::min(spp, s0 + pass);
        parallel_rows(h, threads, [&](int v) {
            auto* row = sum.ptr<glm::dvec3>(v);
            const uint8_t* cov = img.coverage.ptr<uint8_t>(v);
            uint64_t rays = 0;
            for (int u = 0; u < w; ++u) {
                if (!cov[u]) continue;
                const uint64_t pix = splitmix(seed_key ^ (static_cast<uint64_t>(v) << 32 | static_cast<uint32_t>(u)));
                // Added sample by sample (not per pass) so the sum's rounding does not depend on
                // the pass size.
                glm::dvec3& acc = row[u];
                for (int s = s0; s < s1; ++s) {
                    // Hashed seed per sample: PCG streams that share a seed are correlated.
                    Pcg32 rng(splitmix(pix + 0x9E3779B97F4A7C15ull * static_cast<uint64_t>(s + 1)), 0);
                    double jx = rng.uniform(), jy = rng.uniform();
                    glm::vec3 d = glm::normalize(rot * glm::vec3(scene::pinhole_ray(view, u + jx, v + jy)));
                    bool on_object = true;
                    glm::vec3 l = trace_path(rs, eye, d, opt, rng, rays, &on_object);
                    // A jittered sample that misses the object adds nothing: edge pixels average coverage.
                    if (on_object && std::isfinite(l.x + l.y + l.z)) acc += glm::dvec3(l);
                }
            }
            rays_per_row[v] += rays;
        });
        img.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (opt.progress_bar) draw_progress(opt.label, s1, spp, img.seconds);
        if (on_pass) {
            ViewImage partial;
            cv::Mat mean = sum / static_cast<double>(s1);
            mean.convertTo(partial.radiance, CV_32FC3);
            partial.coverage = img.coverage;
            partial.seconds = img.seconds;
            on_pass(partial, s1);
        }
    }
    cv::Mat mean = sum / static_cast<double>(spp);
    mean.convertTo(img.radiance, CV_32FC3);
    for (uint64_t r : rays_per_row) img.rays += r;
    return img;
}

void trace_split(const scene::RayScene& rs, const glm::vec3& eye, const JitterRay& ray, int spp, uint64_t key,
                 const Options& opt, SplitRadiance& acc, uint64_t* rays_out) {
    uint64_t rays = 0;
    const uint64_t k = splitmix(key);
    for (int s = 0; s < spp; ++s) {
        Pcg32 rng(splitmix(k + 0x9E3779B97F4A7C15ull * static_cast<uint64_t>(s + 1)), 0);
        const float jx = rng.uniform(), jy = rng.uniform();
        bool on_object = false;
        PathEnd end;
        glm::vec3 l = trace_path(rs, eye, ray(jx, jy), opt, rng, rays, &on_object, &end);
        ++acc.samples;
        if (!on_object) continue;
        ++acc.on_object;
        if (!std::isfinite(l.x + l.y + l.z)) continue;
        const double weight = (double(end.throughput.x) + end.throughput.y + end.throughput.z) / 3.0;
        if (end.kind == scene::HitKind::kActor) {
            acc.actors += glm::dvec3(l);
            acc.actor_weight += weight;
        } else if (end.kind == scene::HitKind::kBackground) {
            acc.room += glm::dvec3(l);
            acc.room_weight += weight;
        }
    }
    if (rays_out) *rays_out += rays;
}

namespace {
float display(float x) {
    x = std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f;
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}
glm::vec3 display(const glm::vec3& c) { return {display(c.x), display(c.y), display(c.z)}; }
}  // namespace

cv::Mat foreground_region(const ViewImage& a, const ViewImage& b, float threshold) {
    cv::Mat out(a.radiance.size(), CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < out.rows; ++v) {
        const auto* pa = a.radiance.ptr<glm::vec3>(v);
        const auto* pb = b.radiance.ptr<glm::vec3>(v);
        const uint8_t* cov = a.coverage.ptr<uint8_t>(v);
        uint8_t* o = out.ptr<uint8_t>(v);
        for (int u = 0; u < out.cols; ++u)
            if (cov[u] && glm::length(display(pa[u]) - display(pb[u])) >= threshold) o[u] = 255;
    }
    return out;
}

}  // namespace holo::pathtracer
