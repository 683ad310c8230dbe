#pragma once
// Plain inputs of the tracer kernels: view cameras, the virtual object's mesh and materials, and
// the reflection framebuffer psi_r (paper Section 3.3).

#include <atomic>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "msgs/camera.hpp"
#include "shared/material/ggx.hpp"

namespace holo::rt {

/// A pinhole view of one pyramid face (the exhibit's view_info(k)): OpenCV camera frame (x right,
/// y down, z forward), pixel centres at +0.5 (shared/scene/projection.hpp).
struct ViewCamera {
    glm::vec3 eye{2.0f, 0.0f, 0.3f};
    glm::vec3 right{0.0f, 1.0f, 0.0f}, down{0.0f, 0.0f, -1.0f}, forward{-1.0f, 0.0f, 0.0f};
    float fx = 512.0f, fy = 512.0f, cx = 256.0f, cy = 256.0f;
    int width = 512;
    int height = 512;

    /// Unit direction of the ray through continuous pixel (px, py).
    glm::vec3 ray_dir(float px, float py) const {
        return glm::normalize(right * ((px - cx) / fx) + down * ((py - cy) / fy) + forward);
    }
    /// The same view with n x n samples per pixel (sample (i, j) of pixel (x, y) sits at
    /// (x + (i + 0.5) / n, y + (j + 0.5) / n) of this camera's pixels).
    ViewCamera supersampled(int n) const {
        ViewCamera c = *this;
        c.width = width * n;
        c.height = height * n;
        c.fx = fx * float(n); c.fy = fy * float(n);
        c.cx = cx * float(n); c.cy = cy * float(n);
        return c;
    }
    /// The camera at `eye` looking at `target`, world +z up, square pixels of vertical fov.
    static ViewCamera look_at(const glm::vec3& eye, const glm::vec3& target, float fov_deg, int w,
                              int h) {
        ViewCamera c;
        c.eye = eye;
        c.forward = glm::normalize(target - eye);
        c.right = glm::normalize(glm::cross(c.forward, glm::vec3(0, 0, 1)));
        c.down = glm::cross(c.forward, c.right);
        c.width = w;
        c.height = h;
        c.fy = c.fx = 0.5f * float(h) / std::tan(glm::radians(fov_deg) * 0.5f);
        c.cx = 0.5f * float(w);
        c.cy = 0.5f * float(h);
        return c;
    }
    /// From a CameraInfo (distortion ignored: views are ideal pinholes).
    static ViewCamera from_info(const msgs::CameraInfo& c) {
        ViewCamera v;
        const double* m = c.world_from_camera;  // column-major
        v.right = glm::normalize(glm::vec3(float(m[0]), float(m[1]), float(m[2])));
        v.down = glm::normalize(glm::vec3(float(m[4]), float(m[5]), float(m[6])));
        v.forward = glm::normalize(glm::vec3(float(m[8]), float(m[9]), float(m[10])));
        v.eye = glm::vec3(float(m[12]), float(m[13]), float(m[14]));
        v.fx = float(c.fx); v.fy = float(c.fy); v.cx = float(c.cx); v.cy = float(c.cy);
        v.width = int(c.width);
        v.height = int(c.height);
        return v;
    }
    /// The same camera moved to another eye, still looking at `target` (eye tracking).
    ViewCamera moved_to(const glm::vec3& new_eye, const glm::vec3& target) const {
        ViewCamera c = look_at(new_eye, target, 30.0f, width, height);
        c.fx = fx; c.fy = fy; c.cx = cx; c.cy = cy;
        return c;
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
    /// Which fill of the buffer this is: a number no other fill of any HitBuffer had, taken by
    /// resize() (every fill starts with it). Per-view caches of what depends on psi_r alone
    /// (ViewBuffers) are keyed on it.
    uint64_t generation = 0;

    void resize(int w, int h) {
        static std::atomic<uint64_t> fills{0};
        generation = ++fills;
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
