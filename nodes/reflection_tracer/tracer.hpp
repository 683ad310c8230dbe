#pragma once
// The reflection tracer's per-view kernels (paper Section 3, steps 3-5, and the baselines of
// Section 4). Pure: no shm, no logging, no configuration parsing.
//
//   ours: psi_r -> one mirror ray per pixel through the voxel grid of omega_i -> at a collision,
//         rho_gamma / rho_g of the point's SOURCE camera at the layer whose Kawase width matches
//         the GGX lobe's footprint there (psi_d, phi_w) -> psi_s from rho_theta by roughness ->
//         psi_f = (psi_d w + psi_s (1 - w)) (F0 A + B).
//   ibl:  an environment map rendered at the object's centre from the panorama and the cloud,
//         prefiltered with the same GGX, looked up by direction for every reflection.
//   ssrt: the cloud reprojected into one equirectangular RGBD image at the origin O (nearest point
//         kept, so reprojection leaves holes), GGX-sampled rays marched against it at N spp.
//   mcpt: GGX-sampled rays at N spp against the voxel grid and the panorama (one bounce).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "nodes/reflection_tracer/ibl.hpp"
#include "nodes/reflection_tracer/image.hpp"
#include "nodes/reflection_tracer/point_grid.hpp"
#include "nodes/reflection_tracer/scene_types.hpp"

namespace holo::rt {

enum class Method : uint32_t { kOurs = 0, kIbl = 1, kSsrt = 2, kMcpt = 3 };

/// One source camera of the foreground: projection and its two pyramids.
struct FgCamera {
    bool present = false;
    glm::mat4 camera_from_world{1.0f};
    float fx = 0, fy = 0, cx = 0, cy = 0;
    int width = 0, height = 0;
    ForegroundPyramid pyramid;

    /// Camera-frame position of a world point; .z is the depth along the optical axis.
    glm::vec3 to_camera(const glm::vec3& w) const {
        return glm::vec3(camera_from_world * glm::vec4(w, 1.0f));
    }
};

/// One point of omega_i as the tracer needs it: where it came from.
struct PointSource {
    uint8_t camera = 0;
    glm::vec3 color_linear{0.0f};  ///< the point's own colour (baselines; ours reads the pyramid)
};

/// The foreground of one frame: cameras, points and the voxel grid over them.
struct Foreground {
    std::array<FgCamera, 4> cameras;
    std::vector<Disc> discs;
    std::vector<PointSource> sources;
    PointGrid grid;
};

/// The static inputs: materials, rho_theta of the panorama, the split-sum LUT.
struct StaticScene {
    std::vector<ggx::Material> materials{ggx::Material{}};
    EnvPyramid environment;
    DfgLut lut;
};

struct TraceOptions {
    Method method = Method::kOurs;
    int threads = 2;
    float fg_radiance_scale = 1.0f;  ///< linear radiance of a camera pixel of value 1.0
    float lobe_scale = 1.0f;         ///< footprint multiplier of the roughness -> layer mapping
    /// ours: a mirror ray that finds no disc of omega_i is cast again from object_centre in the
    /// same direction (the parallax IBL accepts, but only where the hit point's own ray found
    /// nothing: parts of an actor no camera sees behind the parts it does see). false = the
    /// paper's step 3 exactly (such pixels show the static background).
    bool miss_fallback = true;
    /// The fallback rays are culled by a direction mask of the object centre alone (false: by
    /// the one mask of the view, whose ball then holds the centre too; the same output).
    bool centre_mask = true;
    int spp = 4;                     ///< ssrt, mcpt: samples per pixel
    uint32_t frame = 0;              ///< seeds the per-pixel random numbers of ssrt and mcpt
    int ibl_env_width = 256;         ///< ibl: environment map regenerated at the object centre
    int ibl_samples = 32;
    glm::vec3 object_centre{0.0f};
    int ssrt_width = 1024;           ///< ssrt: equirectangular reprojection at O
    int ssrt_steps = 64;
    float ssrt_max_distance_m = 6.0f;
    float ssrt_thickness_m = 0.15f;
};

/// Per-view outputs of the passes; separate buffers so each step is timed on its own.
struct ViewBuffers {
    Image3 psi_d;       ///< dynamic foreground radiance (ours)
    ImageF phi_w;       ///< weight of psi_d (ours)
    Image3 psi_s;       ///< static background radiance
    Image3 psi_f;       ///< final HDR radiance
    /// Split-sum reflectance (F0 A + B) of each covered pixel's material, written by shade_static
    /// with psi_s (it depends on psi_r only) and applied by composite_view.
    Image3 reflectance;
    bool reflectance_ready = false;
    /// ibl, written by prepare_ibl (all depend on psi_r only): the covered pixels, and for each
    /// the environment texels its reflected direction and roughness read, and its reflectance.
    struct IblPixel {
        uint32_t index;
        EnvPyramid::Taps taps;
        glm::vec3 reflectance;
    };
    std::vector<IblPixel> ibl_pixels;
    uint64_t ibl_key = 0;  ///< BaselineCache::ibl_key of the environment ibl_pixels index
    bool ibl_ready = false;
    std::vector<uint8_t> coverage;
    /// ours: the covered pixels of the hits these buffers were last used with, each with the
    /// direction-mask cell of its reflected ray (both depend on psi_r only); trace_foreground and
    /// composite_view walk these alone, having zeroed the other pixels' outputs once per fill.
    struct Covered {
        uint32_t index;
        uint32_t cell;
    };
    std::vector<Covered> covered;
    uint64_t covered_generation = 0;  ///< HitBuffer::generation `covered` was built from
    uint64_t fg_cleared = 0;          ///< generation whose uncovered psi_d, w are zero
    uint64_t composite_cleared = 0;   ///< generation whose coverage and uncovered psi_f are set
    /// ours: the box of the covered pixels' hit points (the ball of the view's direction mask),
    /// for the generation `hit_box_generation` (it depends on psi_r only).
    glm::vec3 hit_lo{1e30f}, hit_hi{-1e30f};
    uint64_t hit_box_generation = 0;
    /// ours: the covered pixels (indices) grouped by the direction-mask cell of their reflected
    /// ray, cell c's at [cell_start[c], cell_start[c + 1]) in index order (per fill of psi_r), and
    /// per cell 1 when every one of its pixels has psi_d = 0 and w = 0 at present.
    std::vector<uint32_t> by_cell, cell_start;
    uint64_t by_cell_generation = 0;
    std::vector<uint8_t> cell_zero;
    /// `covered` for these hits (rebuilt when they were filled again).
    const std::vector<Covered>& covered_of(const HitBuffer& hits);
    void resize(int w, int h);
};

/// Per row of a view, the first and last pixel with non-zero coverage (x1 < x0: none), for the
/// ViewBuffers::composite_cleared generation it was made from.
struct CoveredRows {
    std::vector<int32_t> x0, x1;
    uint64_t generation = 0;
};
/// The covered rows of `b` (b.coverage, as composite_view set it), rebuilt only when its
/// composite_cleared generation changed.
const CoveredRows& covered_rows(const ViewBuffers& b, CoveredRows& rows);

/// One view into the planes of a message: psi_f into `radiance` (rows `radiance_step` bytes apart)
/// and the coverage into `coverage`. With `rows` (covered_rows of these buffers), the planes are
/// known to hold this generation's output already outside the covered pixels (psi_f 0 there and
/// the same coverage everywhere, from an earlier write_view of the same composite_cleared
/// generation): then only psi_f of each row's covered span is written. The planes end up the same.
void write_view(const ViewBuffers& b, uint8_t* radiance, size_t radiance_step, uint8_t* coverage,
                size_t coverage_step, const CoveredRows* rows);

/// Box filter of an n x n supersampled view into `out` (width / n x height / n): linear radiance
/// averaged with uncovered samples counted black (as the ground truth's jittered samples that miss
/// the object add nothing), coverage = the covered share x 255.
void downsample_view(const ViewBuffers& in, int n, Image3& radiance, std::vector<uint8_t>& coverage);

/// The rows and columns of a mask that may hold non-zero values (inclusive; empty: x1 < x0).
struct MaskBox {
    int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
};

/// A received foreground frame (8-bit sRGB colour and 8-bit mask rows) as the pyramids' input:
/// mask 1 / 0, linear colour where the mask is set (colour elsewhere is left as it was: the
/// pyramids read it nowhere else). `color` and `mask` are reused from an earlier frame whose
/// mask lay in `box`: only the union of that box and this frame's is written, since outside it
/// both masks are 0. `box` becomes this frame's. The same mask and masked colour as converting
/// every pixel (Tracer.ForegroundInputWritesOnlyTheBoxesAndEqualsTheWholeConversion).
void foreground_input(const uint8_t* rgb, size_t rgb_step, const uint8_t* m, size_t mask_step,
                      int width, int height, Image3& color, ImageF& mask, MaskBox& box);

/// Per-frame work shared by the views of the "ibl" and "ssrt" baselines.
struct BaselineCache {
    /// ibl: the environment at the object centre, S (the panorama seen from there) prefiltered
    /// once and the foreground's share re-prefiltered per frame; ibl_key names the S it holds.
    DynamicEnvironment ibl;
    uint64_t ibl_key = 0;
    const EnvPyramid& dynamic_env() const { return ibl.environment(); }
    Image3 ssrt_color;       ///< ssrt: reprojected colour at O
    ImageF ssrt_distance;    ///< ssrt: distance from O, 0 = hole
};

/// Standard deviation (radians, per axis) used for a GGX lobe of this roughness: the slope
/// distribution's scale alpha (docs/material_model.md explains the choice).
inline float lobe_sigma_rad(float roughness) { return ggx::alpha_from_roughness(roughness); }

/// Pyramid layer for a collision at distance t_m from the hit point, depth z_m in its source
/// camera of focal length f_px.
inline float layer_for_collision(float roughness, float t_m, float z_m, float f_px, int levels,
                                 float lobe_scale = 1.0f) {
    if (roughness <= 0.0f || z_m <= 0.0f) return 0.0f;
    return layer_for_sigma(lobe_scale * lobe_sigma_rad(roughness) * t_m * f_px / z_m, levels);
}

/// psi_f = psi_d * w + psi_s * (1 - w).
inline glm::vec3 composite(const glm::vec3& psi_d, float w, const glm::vec3& psi_s) {
    return psi_d * w + psi_s * (1.0f - w);
}

/// Step 3 (ours): psi_d and phi_w of one view.
void trace_foreground(const HitBuffer& hits, const StaticScene& scene, const Foreground& fg,
                      const TraceOptions& opt, ViewBuffers& out);
/// Step 4: psi_s from rho_theta, and the pixels' split-sum reflectance (both depend on psi_r
/// only: run it again whenever the hits change, before composite_view).
void shade_static(const HitBuffer& hits, const StaticScene& scene, const TraceOptions& opt,
                  ViewBuffers& out);
/// Step 5: psi_f with the split-sum reflectance (shade_static's, or computed here when
/// shade_static has not run on these buffers).
void composite_view(const HitBuffer& hits, const StaticScene& scene, const TraceOptions& opt,
                    ViewBuffers& out);

/// ibl: regenerates the environment at opt.object_centre from the panorama and the cloud: an
/// ibl_env_width map of the panorama with the cloud's first hit along each texel's direction
/// composited over it, prefiltered with ibl_samples GGX samples per texel into the levels of
/// rho_theta (DynamicEnvironment: only what the foreground changes is prefiltered again).
void build_dynamic_environment(const StaticScene& scene, const Foreground& fg,
                               const TraceOptions& opt, BaselineCache& cache);
/// The levels of an environment of `levels` levels that EnvPyramid::lookup reads for the scene's
/// materials (bit m = level m); build_dynamic_environment brings only these up to date.
uint32_t ibl_levels_read(const StaticScene& scene, int levels);
/// ibl: the per-pixel inputs of shade_ibl that depend on psi_r only (run again whenever the hits
/// change, after build_dynamic_environment has sized cache's levels), and the outputs of the
/// uncovered pixels; shade_ibl then writes psi_f of the covered
/// pixels alone (psi_s is left as it is). On buffers this has not run on, shade_ibl computes
/// every pixel itself, psi_s included.
void prepare_ibl(const HitBuffer& hits, const StaticScene& scene, const BaselineCache& cache,
                 const TraceOptions& opt, ViewBuffers& out);
void shade_ibl(const HitBuffer& hits, const StaticScene& scene, const BaselineCache& cache,
               const TraceOptions& opt, ViewBuffers& out);

/// ssrt: reprojects the cloud into the equirectangular RGBD image at O.
void build_ssrt_image(const Foreground& fg, const TraceOptions& opt, BaselineCache& cache);
void shade_ssrt(const HitBuffer& hits, const StaticScene& scene, const BaselineCache& cache,
                const TraceOptions& opt, ViewBuffers& out);

/// mcpt: one bounce of GGX-sampled rays against the grid and the panorama.
void shade_mcpt(const HitBuffer& hits, const StaticScene& scene, const Foreground& fg,
                const TraceOptions& opt, ViewBuffers& out);

/// Radiance of the foreground at a collision (ours: source camera's pyramid at `layer`; layer < 0:
/// the layer of the GGX lobe's footprint, widened by `extra_sigma_rad` added in quadrature).
FgSample foreground_radiance(const Foreground& fg, uint32_t point, const glm::vec3& x,
                             float layer, float t_m, float roughness, const TraceOptions& opt,
                             float extra_sigma_rad = 0.0f);

}  // namespace holo::rt
