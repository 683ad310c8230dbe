#pragma once
// The one material model of the project (docs/material_model.md): a GGX conductor with
// alpha = roughness^2, height-correlated Smith masking-shadowing and Schlick Fresnel from F0.
// The ground-truth path tracer, the IBL prefilter and its lookup table, and the reflection tracer
// all call these functions, so no error in a comparison comes from two renderers disagreeing.
//
// Conventions: every vector is unit length and in a shading frame whose +z is the surface normal,
// unless the function takes the normal explicitly. wo points away from the surface (towards the
// eye), wi points away from the surface (towards the light). Angles in radians.

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace holo::ggx {

inline constexpr float kPi = 3.14159265358979323846f;

/// A metallic material: F0 is the normal-incidence reflectance per RGB channel (linear).
struct Material {
    glm::vec3 f0{0.95f, 0.64f, 0.54f};
    float roughness = 0.2f;  ///< perceptual roughness in [0, 1]; alpha = roughness^2
};

inline float alpha_from_roughness(float roughness) {
    // Clamped away from 0 so a mirror stays finite in D; 1e-3 is below what any pyramid layer resolves.
    float r = std::clamp(roughness, 0.0f, 1.0f);
    return std::max(r * r, 1e-3f);
}

/// GGX normal distribution D(h); cos_h = n.h.
inline float d_ggx(float cos_h, float alpha) {
    float a2 = alpha * alpha;
    float c2 = cos_h * cos_h;
    float t = c2 * (a2 - 1.0f) + 1.0f;
    return a2 / (kPi * t * t);
}

/// Smith Lambda for GGX; cos_v = n.v > 0.
inline float lambda_ggx(float cos_v, float alpha) {
    float c2 = std::max(cos_v * cos_v, 1e-12f);
    float tan2 = (1.0f - c2) / c2;
    return 0.5f * (-1.0f + std::sqrt(1.0f + alpha * alpha * tan2));
}

/// Smith G1 (masking of one direction).
inline float g1_smith(float cos_v, float alpha) { return 1.0f / (1.0f + lambda_ggx(cos_v, alpha)); }

/// Height-correlated masking-shadowing G2 = 1 / (1 + Lambda(o) + Lambda(i)).
inline float g2_height_correlated(float cos_o, float cos_i, float alpha) {
    return 1.0f / (1.0f + lambda_ggx(cos_o, alpha) + lambda_ggx(cos_i, alpha));
}

/// Schlick Fresnel for a conductor described by F0; cos_d = wo.h.
inline glm::vec3 fresnel_schlick(const glm::vec3& f0, float cos_d) {
    float m = std::clamp(1.0f - cos_d, 0.0f, 1.0f);
    float m5 = (m * m) * (m * m) * m;
    return f0 + (glm::vec3(1.0f) - f0) * m5;
}

/// BRDF value times cos(theta_i) for local-frame directions (z = normal).
inline glm::vec3 eval_cos(const Material& m, const glm::vec3& wo, const glm::vec3& wi) {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return glm::vec3(0.0f);
    float alpha = alpha_from_roughness(m.roughness);
    glm::vec3 h = glm::normalize(wo + wi);
    float d = d_ggx(h.z, alpha);
    float g = g2_height_correlated(wo.z, wi.z, alpha);
    glm::vec3 f = fresnel_schlick(m.f0, std::max(glm::dot(wo, h), 0.0f));
    return f * (d * g / (4.0f * wo.z));
}

/// Samples a visible normal (Heitz 2018, "Sampling the GGX distribution of visible normals").
/// wo in the local frame with wo.z > 0; u1, u2 uniform in [0, 1).
inline glm::vec3 sample_visible_normal(const glm::vec3& wo, float alpha, float u1, float u2) {
    glm::vec3 vh = glm::normalize(glm::vec3(alpha * wo.x, alpha * wo.y, wo.z));
    float len2 = vh.x * vh.x + vh.y * vh.y;
    glm::vec3 t1 = len2 > 0.0f ? glm::vec3(-vh.y, vh.x, 0.0f) / std::sqrt(len2) : glm::vec3(1, 0, 0);
    glm::vec3 t2 = glm::cross(vh, t1);
    float r = std::sqrt(u1);
    float phi = 2.0f * kPi * u2;
    float p1 = r * std::cos(phi);
    float p2 = r * std::sin(phi);
    float s = 0.5f * (1.0f + vh.z);
    p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * p2;
    glm::vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * vh;
    return glm::normalize(glm::vec3(alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)));
}

/// Density of wi = reflect(wo, h) when h is drawn by sample_visible_normal.
inline float pdf_visible(const glm::vec3& wo, const glm::vec3& wi, float alpha) {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
    glm::vec3 h = glm::normalize(wo + wi);
    float dh = g1_smith(wo.z, alpha) * std::max(glm::dot(wo, h), 0.0f) * d_ggx(h.z, alpha) / wo.z;
    return dh / (4.0f * std::max(glm::dot(wo, h), 1e-8f));
}

struct Sample {
    glm::vec3 wi{0.0f};
    glm::vec3 weight{0.0f};  ///< f * cos / pdf = F * G2 / G1(wo); zero when wi is below the surface
};

/// Draws wi by visible normals; the weight is exact for this material (no D, no pdf division).
inline Sample sample(const Material& m, const glm::vec3& wo, float u1, float u2) {
    Sample s;
    if (wo.z <= 0.0f) return s;
    float alpha = alpha_from_roughness(m.roughness);
    glm::vec3 h = sample_visible_normal(wo, alpha, u1, u2);
    float cos_d = glm::dot(wo, h);
    s.wi = 2.0f * cos_d * h - wo;
    if (s.wi.z <= 0.0f) return s;
    float g1 = g1_smith(wo.z, alpha);
    float g2 = g2_height_correlated(wo.z, s.wi.z, alpha);
    s.weight = fresnel_schlick(m.f0, cos_d) * (g2 / g1);
    return s;
}

/// Builds an orthonormal basis (t, b, n) around n (Duff et al. 2017, branchless).
inline void basis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    float sign = std::copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float bb = n.x * n.y * a;
    t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x);
    b = glm::vec3(bb, sign + n.y * n.y * a, -n.y);
}

/// Mirror direction of the view: wo and n in world space, result in world space.
inline glm::vec3 reflect_dir(const glm::vec3& wo, const glm::vec3& n) {
    return 2.0f * glm::dot(wo, n) * n - wo;
}

}  // namespace holo::ggx
