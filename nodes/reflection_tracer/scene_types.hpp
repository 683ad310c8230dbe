#pragma once
// Plain inputs of the tracer kernels: view cameras, the virtual object's mesh and materials, and
// the reflection framebuffer psi_r (paper Section 3.3).

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "shared/material/ggx.hpp"

namespace holo::rt {

/// A pinhole view from the eye E towards the object (one pyramid face). Image y runs down.
struct ViewCamera {
    glm::vec3 eye{2.0f, 0.0f, 0.3f};
    glm::vec3 target{0.0f, 0.0f, 0.3f};
    glm::vec3 up{0.0f, 0.0f, 1.0f};
    float fov_y_deg = 30.0f;
    int width = 512;
    int height = 512;

    /// Unit direction of the ray through continuous pixel (px, py).
    glm::vec3 ray_dir(float px, float py) const {
        glm::vec3 f = glm::normalize(target - eye);
        glm::vec3 r = glm::normalize(glm::cross(f, up));
        glm::vec3 u = glm::cross(r, f);
        float t = std::tan(glm::radians(fov_y_deg) * 0.5f);
        float x = (2.0f * px / float(width) - 1.0f) * t * float(width) / float(height);
        float y = (1.0f - 2.0f * py / float(height)) * t;
        return glm::normalize(f + x * r + y * u);
    }
};

/// Triangle mesh of the virtual object in the MR world frame, with per-vertex normals.
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::uvec3> triangles;
    std::vector<uint16_t> material_of_triangle;  ///< empty = material 0 everywhere
};

/// psi_r: what a view sees of the object, recomputed only when the eye or the object moves.
struct HitBuffer {
    int width = 0, height = 0;
    std::vector<uint8_t> valid;
    std::vector<glm::vec3> position;   ///< hit point, world
    std::vector<glm::vec3> normal;     ///< shading normal, facing the eye
    std::vector<glm::vec3> reflected;  ///< unit mirror direction of the view ray
    std::vector<float> n_dot_v;
    std::vector<uint16_t> material;

    void resize(int w, int h) {
        width = w; height = h;
        size_t n = size_t(w) * size_t(h);
        valid.assign(n, 0);
        position.assign(n, glm::vec3(0.0f));
        normal.assign(n, glm::vec3(0.0f));
        reflected.assign(n, glm::vec3(0.0f));
        n_dot_v.assign(n, 0.0f);
        material.assign(n, 0);
    }
    /// Fills pixel i from a hit at p with normal n seen along view direction d.
    void set(size_t i, const glm::vec3& p, glm::vec3 n, const glm::vec3& d, uint16_t mat) {
        glm::vec3 wo = -d;
        if (glm::dot(n, wo) < 0.0f) n = -n;
        valid[i] = 1;
        position[i] = p;
        normal[i] = n;
        reflected[i] = glm::normalize(ggx::reflect_dir(wo, n));
        n_dot_v[i] = std::clamp(glm::dot(n, wo), 1e-4f, 1.0f);
        material[i] = mat;
    }
};

/// psi_r of an analytic sphere (tests, and the object before a scene is loaded).
void hit_points_sphere(const ViewCamera& cam, const glm::vec3& centre, float radius,
                       uint16_t material, HitBuffer& out);

}  // namespace holo::rt
