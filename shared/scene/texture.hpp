#pragma once
// Procedural solid textures: radiance as a function of the point in the surface's local frame
// (metres), so no UVs are needed and a texture moves with its actor. Every non-virtual surface of
// an exhibit is an emitter whose radiance is its texture (docs/exhibits.md): cameras, panorama and
// the ground truth see the same radiance.

#include <cstdint>

#include <glm/glm.hpp>

namespace holo::scene {

/// A solid texture. Radiance is linear RGB (1.0 = a white wall the cameras expose to sRGB 255).
/// Thread-safety: a value type; eval is const and pure.
struct Texture {
    enum class Kind : uint8_t {
        kConstant,  ///< color_a everywhere (textureless: the ZED2 model drops depth on it)
        kChecker,   ///< 3-D checker of cell scale_m
        kStripes,   ///< stripes of period scale_m along `axis`
        kNoise,     ///< value noise (4 octaves) of feature size scale_m, mixing color_a and color_b
        kGradient,  ///< color_a at p[axis] = -scale_m to color_b at p[axis] = +scale_m, clamped
    };
    Kind kind = Kind::kConstant;
    glm::vec3 color_a{0.5f};
    glm::vec3 color_b{0.2f};
    float scale_m = 0.25f;
    int axis = 0;              ///< 0 x, 1 y, 2 z (stripes, gradient)
    float intensity = 1.0f;    ///< multiplies the result (lamps > 1)

    glm::vec3 eval(const glm::vec3& p_local) const;
};

/// Smooth deterministic value noise in [0, 1] (exposed for tests and the sensor model).
float value_noise(const glm::vec3& p, uint32_t seed = 0);

}  // namespace holo::scene
