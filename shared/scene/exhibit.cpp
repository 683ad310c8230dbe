// Exhibit queries: poses at time t, camera and view calibration.

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "shared/scene/scene.hpp"

namespace holo::scene {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}  // namespace

glm::mat4 Pose::matrix() const {
    glm::vec3 r = glm::radians(rpy_deg);
    glm::mat4 m = glm::translate(glm::mat4(1.0f), position);
    m = glm::rotate(m, r.z, glm::vec3(0, 0, 1));
    m = glm::rotate(m, r.y, glm::vec3(0, 1, 0));
    m = glm::rotate(m, r.x, glm::vec3(1, 0, 0));
    return glm::scale(m, glm::vec3(scale));
}

bool ExposureStep::applies_to(int camera) const {
    return cameras.empty() || std::find(cameras.begin(), cameras.end(), camera) != cameras.end();
}

float SensorModel::exposure_gain(int camera, double t_s) const {
    constexpr double kTimeEpsilonS = 1e-9;
    float gain = 1.0f;
    for (const ExposureStep& s : exposure_steps) {
        if (s.at_s > t_s + kTimeEpsilonS) break;  // sorted by at_s
        if (s.applies_to(camera)) gain = s.gain;
    }
    return gain;
}

glm::mat4 Actor::world_from_actor(double t_s) const {
    if (path.empty()) return glm::mat4(1.0f);
    double t0 = path.front().t_s, t1 = path.back().t_s;
    double t = t_s;
    if (loop && t1 > t0) {
        t = std::fmod(t - t0, t1 - t0);
        if (t < 0) t += t1 - t0;
        t += t0;
    }
    t = std::clamp(t, t0, t1);
    size_t i = 0;
    while (i + 1 < path.size() && path[i + 1].t_s < t) ++i;
    const Keyframe& a = path[i];
    const Keyframe& b = path[std::min(i + 1, path.size() - 1)];
    float w = b.t_s > a.t_s ? static_cast<float>((t - a.t_s) / (b.t_s - a.t_s)) : 0.0f;
    w = std::clamp(w, 0.0f, 1.0f);
    glm::vec3 p = glm::mix(a.position, b.position, w);
    float dyaw = std::remainder(b.yaw_deg - a.yaw_deg, 360.0f);  // shortest arc
    float yaw = a.yaw_deg + w * dyaw;
    glm::mat4 m = glm::translate(glm::mat4(1.0f), p);
    return glm::rotate(m, glm::radians(yaw), glm::vec3(0, 0, 1));
}

glm::mat4 look_at_world_from_camera(const glm::vec3& position, const glm::vec3& target) {
    glm::vec3 z = glm::normalize(target - position);
    glm::vec3 up(0, 0, 1);
    if (std::abs(glm::dot(z, up)) > 0.999f) up = glm::vec3(0, 1, 0);
    glm::vec3 x = glm::normalize(glm::cross(z, up));
    glm::vec3 y = glm::cross(z, x);
    glm::mat4 m(1.0f);
    m[0] = glm::vec4(x, 0);
    m[1] = glm::vec4(y, 0);
    m[2] = glm::vec4(z, 0);
    m[3] = glm::vec4(position, 1);
    return m;
}

msgs::CameraInfo make_camera_info(std::string_view id, uint32_t width, uint32_t height, float hfov_deg,
                                  float vfov_deg, const glm::mat4& wfc, float min_depth_m, float max_depth_m) {
    msgs::CameraInfo c{};
    c.width = width;
    c.height = height;
    c.fx = 0.5 * width / std::tan(0.5 * hfov_deg * kDegToRad);
    c.fy = 0.5 * height / std::tan(0.5 * vfov_deg * kDegToRad);
    c.cx = 0.5 * width;
    c.cy = 0.5 * height;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) c.world_from_camera[col * 4 + row] = wfc[col][row];
    c.min_depth_m = min_depth_m;
    c.max_depth_m = max_depth_m;
    std::memset(c.camera_id, 0, sizeof(c.camera_id));
    std::memcpy(c.camera_id, id.data(), std::min(id.size(), sizeof(c.camera_id) - 1));
    return c;
}

glm::mat4 world_from_camera(const msgs::CameraInfo& c) {
    glm::mat4 m;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) m[col][row] = static_cast<float>(c.world_from_camera[col * 4 + row]);
    return m;
}

msgs::CameraInfo Exhibit::camera_info(int k) const {
    const CameraModel& m = camera_model;
    return make_camera_info("cam" + std::to_string(k), m.width, m.height, m.hfov_deg, m.vfov_deg,
                            look_at_world_from_camera(cameras[k].position, cameras[k].target), m.min_depth_m,
                            m.max_depth_m);
}

msgs::CameraInfo Exhibit::view_info(int k) const {
    // Square pixels: the horizontal FOV follows from the vertical one and the aspect ratio.
    float vfov = views.fov_deg;
    float hfov = 2.0f * std::atan(std::tan(0.5f * vfov * static_cast<float>(kDegToRad)) * views.width /
                                  static_cast<float>(views.height)) /
                 static_cast<float>(kDegToRad);
    return make_camera_info("view" + std::to_string(k), views.width, views.height, hfov, vfov,
                            look_at_world_from_camera(views.eyes[k], views.target), 0.01f, 100.0f);
}

float Exhibit::emission_scale(int background_index, double t_s) const {
    constexpr double kTimeEpsilonS = 1e-9;
    float scale = 1.0f;
    for (const LightingStep& s : lighting_steps) {
        if (s.at_s > t_s + kTimeEpsilonS) break;  // sorted by at_s
        if (std::find(s.surfaces.begin(), s.surfaces.end(), background_index) != s.surfaces.end()) scale = s.scale;
    }
    return scale;
}

std::vector<glm::mat4> Exhibit::actor_poses(double t_s) const {
    std::vector<glm::mat4> out;
    out.reserve(actors.size());
    for (const auto& a : actors) out.push_back(a.world_from_actor(t_s));
    return out;
}

}  // namespace holo::scene
