#include "shared/synth/renderer.hpp"

#include <limits>

#include "shared/core/parallel.hpp"
#include "shared/scene/projection.hpp"

namespace holo::synth {

void render_camera(const scene::RayScene& rs, const msgs::CameraInfo& info, RgbdImage& out, int ss, int threads) {
    const int w = static_cast<int>(info.width), h = static_cast<int>(info.height);
    out.radiance.create(h, w, CV_32FC3);
    out.depth.create(h, w, CV_32FC1);
    out.kind.create(h, w, CV_8UC1);
    glm::dmat4 wfc = scene::world_from_camera_d(info);
    glm::mat3 rot(wfc);
    glm::vec3 org(wfc[3]);
    ss = std::max(ss, 1);
    const float inf = std::numeric_limits<float>::infinity();
    if (ss == 1) {
        // One ray per pixel: strips of 16 pixels go through Embree's packet path.
        parallel_rows(h, threads, [&](int v) {
            auto* rad = out.radiance.ptr<glm::vec3>(v);
            auto* dep = out.depth.ptr<float>(v);
            auto* kind = out.kind.ptr<uint8_t>(v);
            glm::vec3 dirs[16];
            float lens[16];
            scene::Hit hits[16];
            for (int u0 = 0; u0 < w; u0 += 16) {
                const int n = std::min(16, w - u0);
                for (int i = 0; i < n; ++i) {
                    glm::vec3 d = rot * glm::vec3(scene::pinhole_ray(info, u0 + i + 0.5, v + 0.5));
                    lens[i] = glm::length(d);
                    dirs[i] = d / lens[i];
                }
                rs.intersect16(n, org, dirs, 0.0f, inf, hits);
                for (int i = 0; i < n; ++i) {
                    const int u = u0 + i;
                    if (hits[i].kind == scene::HitKind::kNone) {
                        rad[u] = glm::vec3(0.0f);
                        dep[u] = 0.0f;
                        kind[u] = 0;
                        continue;
                    }
                    rad[u] = rs.emitted(hits[i]);
                    dep[u] = hits[i].t / lens[i];  // z-depth: the camera-frame ray has z = 1
                    kind[u] = static_cast<uint8_t>(hits[i].kind);
                }
            }
        });
        return;
    }
    parallel_rows(h, threads, [&](int v) {
        auto* rad = out.radiance.ptr<glm::vec3>(v);
        auto* dep = out.depth.ptr<float>(v);
        auto* kind = out.kind.ptr<uint8_t>(v);
        scene::Hit hit;
        for (int u = 0; u < w; ++u) {
            glm::vec3 sum(0.0f);
            dep[u] = 0.0f;
            kind[u] = 0;
            for (int sy = 0; sy < ss; ++sy) {
                for (int sx = 0; sx < ss; ++sx) {
                    bool centre = ss == 1 || (sx == ss / 2 && sy == ss / 2);
                    double du = ss == 1 ? 0.5 : (sx + 0.5) / ss, dv = ss == 1 ? 0.5 : (sy + 0.5) / ss;
                    if (centre) du = dv = 0.5;
                    glm::dvec3 rc = scene::pinhole_ray(info, u + du, v + dv);
                    glm::vec3 dir = rot * glm::vec3(rc);
                    float len = glm::length(dir);
                    if (rs.intersect(org, dir / len, 0.0f, inf, hit)) {
                        sum += rs.emitted(hit);
                        if (centre) {
                            dep[u] = hit.t / len;  // z-depth: the camera-frame ray has z = 1
                            kind[u] = static_cast<uint8_t>(hit.kind);
                        }
                    }
                }
            }
            rad[u] = sum / float(ss * ss);
        }
    });
}

cv::Mat render_panorama(const scene::RayScene& rs, const glm::vec3& position, int width, int height, int ss,
                        int threads) {
    cv::Mat out(height, width, CV_32FC3);
    ss = std::max(ss, 1);
    const float inf = std::numeric_limits<float>::infinity();
    parallel_rows(height, threads, [&](int v) {
        auto* row = out.ptr<glm::vec3>(v);
        scene::Hit hit;
        for (int u = 0; u < width; ++u) {
            glm::vec3 sum(0.0f);
            for (int sy = 0; sy < ss; ++sy)
                for (int sx = 0; sx < ss; ++sx) {
                    glm::vec3 d(scene::equirect_direction(u + (sx + 0.5) / ss, v + (sy + 0.5) / ss, width, height));
                    if (rs.intersect(position, d, 0.0f, inf, hit)) sum += rs.emitted(hit);
                }
            row[u] = sum / float(ss * ss);
        }
    });
    return out;
}

Result<std::unique_ptr<scene::RayScene>> camera_scene(const scene::Exhibit& ex) {
    return scene::RayScene::build(ex, {.background = true, .actors = true, .object = false});
}

Result<std::unique_ptr<scene::RayScene>> background_scene(const scene::Exhibit& ex) {
    return scene::RayScene::build(ex, {.background = true, .actors = false, .object = false});
}

}  // namespace holo::synth
