#pragma once
// Image-based lighting of the static background (paper Section 3, step 4): the panorama theta is
// prefiltered once into the roughness pyramid rho_theta with the project's GGX (split-sum, n = v =
// r), and the reflectance factor F0 * A + B comes from a lookup table integrated with the same
// ggx::sample. Both use shared/material/ggx.hpp only (docs/material_model.md).
//
// Equirectangular convention (MR world frame, z up): longitude phi = atan2(d.y, d.x) maps to
// u = (0.5 - phi / 2pi) * width, so +x is the centre column and +y is a quarter to the left;
// latitude: v = acos(d.z) / pi * height (row 0 is straight up).

#include <cstdint>
#include <string>
#include <vector>

#include "nodes/reflection_tracer/image.hpp"
#include "shared/core/result.hpp"

namespace holo::rt {

glm::vec3 equirect_direction(float u, float v, int width, int height);  ///< (u, v) continuous pixels
glm::vec2 equirect_pixel(const glm::vec3& d, int width, int height);

/// rho_theta: level m is the panorama prefiltered for roughness m / (levels - 1).
struct EnvPyramid {
    std::vector<Image3> levels;
    /// Radiance arriving along direction d for a lobe of the given roughness (trilinear).
    glm::vec3 lookup(const glm::vec3& d, float roughness) const;
};

struct PrefilterOptions {
    int levels = 6;             ///< roughness steps 0, 1/(levels-1), ..., 1
    int base_width = 256;       ///< width of level 1 (level 0 keeps the panorama's resolution)
    int min_width = 32;
    int samples = 64;           ///< GGX samples per texel (filtered importance sampling)
    int threads = 2;
};

/// Prefilters `panorama` (equirectangular, linear HDR). Deterministic (Hammersley points).
EnvPyramid prefilter_environment(const Image3& panorama, const PrefilterOptions& opt);

/// Split-sum lookup table: for (n.v, roughness), A and B such that the directional albedo of the
/// material is F0 * A + B.
struct DfgLut {
    int size = 0;                      ///< size x size, n.v along x in (0, 1], roughness along y
    std::vector<glm::vec2> ab;
    glm::vec2 lookup(float n_dot_v, float roughness) const;
    glm::vec3 reflectance(const glm::vec3& f0, float n_dot_v, float roughness) const {
        glm::vec2 v = lookup(n_dot_v, roughness);
        return f0 * v.x + glm::vec3(v.y);
    }
};
DfgLut build_dfg_lut(int size = 32, int samples = 1024);

/// A, B at one (n.v, roughness) by `samples` Hammersley draws of ggx::sample.
glm::vec2 integrate_dfg(float n_dot_v, float roughness, int samples);

/// Disk cache of a prefiltered pyramid: key is a hash of the panorama pixels and the options.
uint64_t prefilter_key(const Image3& panorama, const PrefilterOptions& opt);
Result<EnvPyramid> load_env_pyramid(const std::string& path, uint64_t key);
Result<void> save_env_pyramid(const std::string& path, uint64_t key, const EnvPyramid& p);

/// Box-filtered 2x downsampling chain (for filtered importance sampling and for the IBL baseline).
std::vector<Image3> box_mip_chain(const Image3& img, int min_width);

/// Radical inverse Hammersley point i of n.
inline glm::vec2 hammersley(uint32_t i, uint32_t n) {
    uint32_t b = i;
    b = (b << 16u) | (b >> 16u);
    b = ((b & 0x55555555u) << 1u) | ((b & 0xAAAAAAAAu) >> 1u);
    b = ((b & 0x33333333u) << 2u) | ((b & 0xCCCCCCCCu) >> 2u);
    b = ((b & 0x0F0F0F0Fu) << 4u) | ((b & 0xF0F0F0F0u) >> 4u);
    b = ((b & 0x00FF00FFu) << 8u) | ((b & 0xFF00FF00u) >> 8u);
    return {(float(i) + 0.5f) / float(n), float(b) * 2.3283064365386963e-10f};
}

}  // namespace holo::rt
