#pragma once
// Small exhibits built in code for the scene tests (no file, exact geometry).

#include "shared/scene/scene.hpp"

namespace holo::scene::testing {

/// Exhibit YAML lines for the lighting tests: a 1 s timeline at 10 Hz and a mirror ball
/// (radius 0.1 m, roughness 0.05) 0.12 m above the base; the test adds its name, room and lamp.
inline constexpr const char* kMirrorBallYaml = R"(timeline: {duration_s: 1.0, frame_rate_hz: 10}
virtual_object:
  name: ball
  pose: {position: [0, 0, 0.12]}
  parts:
    - mesh: {type: sphere, radius: 0.1, segments: 32}
      material: {f0: [0.9, 0.9, 0.9], roughness: 0.05}
)";

/// A camera CameraInfo at `pos` looking at `target`, small resolution, square-ish pixels.
inline msgs::CameraInfo test_camera(const glm::vec3& pos, const glm::vec3& target, uint32_t w = 64, uint32_t h = 48,
                                    float hfov = 70.0f, float vfov = 55.0f) {
    return make_camera_info("test", w, h, hfov, vfov, look_at_world_from_camera(pos, target), 0.2f, 20.0f);
}

inline Surface surface(std::string name, Mesh mesh, const glm::mat4& m, Texture t) {
    Surface s;
    s.name = std::move(name);
    s.mesh = std::move(mesh);
    s.parent_from_local = m;
    s.texture = t;
    return s;
}

inline Texture constant(const glm::vec3& c) {
    Texture t;
    t.kind = Texture::Kind::kConstant;
    t.color_a = c;
    return t;
}

/// An exhibit with a sphere object of `radius` at `center` and nothing else.
inline Exhibit sphere_object_exhibit(float radius, const glm::vec3& center, ggx::Material mat, int segments = 128) {
    Exhibit ex;
    ex.name = "test_sphere";
    VirtualPart p;
    p.name = "sphere";
    p.mesh.append(make_sphere(radius, segments), Pose{center}.matrix());
    p.material = mat;
    ex.object.parts.push_back(std::move(p));
    ex.object.bounds_min = center - glm::vec3(radius);
    ex.object.bounds_max = center + glm::vec3(radius);
    return ex;
}

}  // namespace holo::scene::testing
