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
/// equirect_pixel(d, w, h) = equirect_unit(d) * (w, h), with the same arithmetic (bit for bit).
glm::vec2 equirect_unit(const glm::vec3& d);
/// equirect_unit with an atan2 of its own for the longitude (Cephes' polynomial, no libm call):
/// u within 3e-7 of equirect_unit's, v the same (Equirect.FastEquirectIsWithinFloatRounding).
glm::vec2 equirect_unit_fast(const glm::vec3& d);

/// rho_theta: level m is the panorama prefiltered for roughness m / (levels - 1).
struct EnvPyramid {
    std::vector<Image3> levels;
    /// Radiance arriving along direction d for a lobe of the given roughness (trilinear).
    glm::vec3 lookup(const glm::vec3& d, float roughness) const;
    /// The same at d's equirect_unit coordinates (bit for bit).
    glm::vec3 lookup_unit(const glm::vec2& uv, float roughness) const;
    /// What lookup_unit(uv, roughness) reads: per level used, the bilinear texels and weights,
    /// and the blend of the two levels; lookup_taps replays it on the same levels' current
    /// contents bit for bit (a pixel whose direction and material stay reads the same texels).
    struct Taps {
        uint16_t x[2][2], y[2][2];  ///< per level used: columns xa, xb and rows ya, yb
        float ax[2], ay[2];
        float t = 0.0f;             ///< weight of the second level
        uint8_t level[2] = {0, 0};
        uint8_t count = 0;          ///< levels used: 0 (no levels), 1 or 2
    };
    Taps taps_unit(const glm::vec2& uv, float roughness) const;
    glm::vec3 lookup_taps(const Taps& t) const;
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

/// The GGX lobe of one prefiltered level (n = v = r), the same for every texel of the level: each
/// tap's direction in r's frame (z along r), its weight F G2 / G1 and the source mip it reads
/// (filtered importance sampling over a source of `source_width` x `source_height` texels).
struct LobeTable {
    struct Tap {
        glm::vec3 wi;
        float weight;
        float lod;
    };
    std::vector<Tap> taps;
    float max_angle_rad = 0.0f;  ///< the widest tap's angle from r
    float max_lod = 0.0f;        ///< the coarsest mip a tap reads (before the chain's clamp)
};
LobeTable make_lobe_table(float roughness, int samples, int source_width, int source_height,
                          int chain_levels);
/// One texel of a prefiltered level: the lobe's taps around r over the box mip chain of the
/// source (box_mip_chain(source, 8)); prefilter_environment's arithmetic exactly.
glm::vec3 prefilter_texel(const std::vector<Image3>& chain, const LobeTable& lobe,
                          const glm::vec3& r);

/// The environment at one point rebuilt every frame as the static panorama S seen from there plus
/// a foreground D that covers part of it (the IBL baseline's map at the object centre). Both the
/// box mip chain and the prefilter are linear, so prefilter(S + D) = prefilter(S) + prefilter(D):
/// S's levels are prefiltered once (set_static), and per frame a texel of a level is S's texel
/// plus D's prefiltered texel (its taps placed by equirect_unit_fast) summed over only the taps
/// that can read D: a tap reads texels within
/// its angle from the texel's direction plus the footprint of the mips it reads (filtered
/// importance sampling sends the lobe's tails to coarse mips, so some taps reach far), and D is
/// non-zero only on the tiles marked this frame. Taps are sorted by that reach, so each tile of a
/// level sums a prefix of them; a tile no tap of which reaches D keeps S's texels. Skipped taps
/// read exact zeros, so the result equals prefilter_environment(S + D) up to float rounding (the
/// order of the sum; tests/tracer_test.cpp). Buffers are kept from frame to frame.
class DynamicEnvironment {
public:
    static constexpr int kTile = 8;    ///< texels per tile edge of the prefiltered levels
    static constexpr int kTile0 = 16;  ///< texels per tile edge of level 0 (the marks)
    /// Prefilters S (equirectangular) with `opt`; keeps its levels and tile geometry.
    void set_static(const Image3& s, const PrefilterOptions& opt);
    bool ready() const { return !static_.levels.empty(); }
    const Image3& static_map() const { return static_.levels[0]; }
    /// The full map E = S + D of this frame, written by the caller before update(): every texel,
    /// with the tiles where E differs from S marked through mark_tile.
    Image3& map() { return env_.levels[0]; }
    /// Marks the level-0 tile of texel (x, y) as holding foreground (from one thread per kTile0
    /// rows: parallel_for with chunk kTile0).
    void mark_tile(int x, int y) { active_[size_t((y / kTile0) * tiles_x0_ + x / kTile0)] = 1; }
    void clear_marks();
    /// Recomputes the levels for this frame's map; `threads` as parallel_for's. Levels m >= 1
    /// whose bit (1 << m) is clear in `level_mask` are left as S's alone (a scene whose materials
    /// never read them; EnvPyramid::lookup reads the two levels around roughness (L - 1)).
    void update(int threads, uint32_t level_mask = ~0u);
    const EnvPyramid& environment() const { return env_; }
    /// Direction of level-0 texel i (row-major), its centre's.
    const glm::vec3& direction(size_t i) const { return levels_[0].dirs[i]; }
    /// false: D's taps placed by equirect_unit (libm's atan2) instead (bench_tracer compares).
    void set_fast_longitude(bool on) { fast_longitude_ = on; }
    /// Taps summed by the last update over those a whole prefilter sums, levels >= 1 (0..1).
    double recomputed_share() const { return recomputed_share_; }

private:
    // The directions of a tile's texels lie within `radius` of `axis`.
    struct Cone {
        glm::vec3 axis;
        float radius;
    };
    struct Level {
        LobeTable lobe;               // taps sorted by reach, widest first
        std::vector<float> reach;     // per tap: how far from a texel's direction it reads
        float weight_sum = 0.0f;      // of all taps, in prefilter_environment's order
        int tiles_x = 0, tiles_y = 0;
        std::vector<Cone> tiles;
        std::vector<glm::vec3> dirs;  // texel centre directions
        std::vector<uint16_t> taps, had_taps;  // per tile: taps summed this frame / the last
    };
    static std::vector<Cone> tile_cones(int width, int height, int tile, int& tiles_x, int& tiles_y);

    EnvPyramid static_;             // S and its prefiltered levels
    EnvPyramid env_;                // this frame's E and its levels
    std::vector<Image3> delta_chain_;  // box mip chain of D = E - S
    std::vector<Level> levels_;     // [0] unused
    std::vector<Cone> tiles0_;      // level-0 tiles
    int tiles_x0_ = 0, tiles_y0_ = 0;
    std::vector<uint8_t> active_;   // level-0 tiles where D may be non-zero this frame
    std::vector<uint32_t> active_list_;
    double recomputed_share_ = 0.0;
    bool fast_longitude_ = true;
};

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
