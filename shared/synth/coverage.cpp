#include "shared/synth/coverage.hpp"

#include <algorithm>
#include <limits>
#include <mutex>

#include "shared/core/parallel.hpp"
#include "shared/scene/projection.hpp"

namespace holo::synth {

long ActorCoverage::actor_pixels(size_t actor) const {
    long n = 0;
    for (long p : pixels.at(actor)) n += p;
    return n;
}

ActorCoverage actor_coverage(const scene::RayScene& rs, const msgs::CameraInfo& info, int threads) {
    const scene::Exhibit& ex = rs.exhibit();
    ActorCoverage out;
    for (const auto& a : ex.actors) out.pixels.emplace_back(a.parts.size(), 0);
    const int w = static_cast<int>(info.width), h = static_cast<int>(info.height);
    out.total = static_cast<long>(w) * h;
    const glm::dmat4 wfc = scene::world_from_camera_d(info);
    const glm::mat3 rot(wfc);
    const glm::vec3 org(wfc[3]);
    const std::vector<std::vector<long>> zero = out.pixels;  // counts of the right shape, all 0
    std::mutex mu;
    parallel_rows(h, threads, [&](int v) {
        std::vector<std::vector<long>> row = zero;
        scene::Hit hit;
        for (int u = 0; u < w; ++u) {
            glm::vec3 d = glm::normalize(rot * glm::vec3(scene::pinhole_ray(info, u + 0.5, v + 0.5)));
            if (!rs.intersect(org, d, 0.0f, std::numeric_limits<float>::infinity(), hit)) continue;
            if (hit.kind != scene::HitKind::kActor || hit.index < 0 || hit.part < 0) continue;
            ++row[static_cast<size_t>(hit.index)][static_cast<size_t>(hit.part)];
        }
        std::lock_guard<std::mutex> lock(mu);
        for (size_t a = 0; a < row.size(); ++a)
            for (size_t p = 0; p < row[a].size(); ++p) out.pixels[a][p] += row[a][p];
    });
    return out;
}

msgs::CameraInfo scaled_camera(const msgs::CameraInfo& info, double factor) {
    msgs::CameraInfo c = info;
    c.width = std::max<uint32_t>(1, static_cast<uint32_t>(info.width * factor + 0.5));
    c.height = std::max<uint32_t>(1, static_cast<uint32_t>(info.height * factor + 0.5));
    const double sx = static_cast<double>(c.width) / info.width, sy = static_cast<double>(c.height) / info.height;
    c.fx = info.fx * sx;
    c.fy = info.fy * sy;
    c.cx = info.cx * sx;
    c.cy = info.cy * sy;
    return c;
}

}  // namespace holo::synth
