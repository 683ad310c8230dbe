#pragma once
// Start-up of the tracer from an exhibit (shared/scene/scene.hpp): the object mesh and materials,
// the four view cameras, the panorama theta (EXR from `holo scene panorama`) and its prefiltered
// pyramid rho_theta, cached on disk so only the first start pays for the prefilter.

#include <array>
#include <string>

#include "nodes/reflection_tracer/scene_types.hpp"
#include "nodes/reflection_tracer/tracer.hpp"
#include "shared/core/result.hpp"

namespace holo::scene {
class Exhibit;
}

namespace holo::rt {

/// <cache root>/tracer (shared/core/atomic_file.hpp: $HOLO_CACHE_DIR and its defaults).
std::string default_cache_dir();

struct SetupOptions {
    std::string exhibit;              ///< configs/exhibits/*.yaml
    std::string panorama;             ///< theta as EXR (linear RGB float)
    std::string cache_dir = default_cache_dir();  ///< "" = no cache
    PrefilterOptions prefilter;
    int lut_size = 32;
    int lut_samples = 1024;
    int view_size = 0;                ///< > 0: square views of this size (as `holo scene gt --size`)
};

struct Setup {
    Mesh mesh;
    StaticScene scene;
    std::array<ViewCamera, 4> views;
    glm::vec3 object_centre{0.0f};
    bool prefilter_from_cache = false;
    double prefilter_ms = 0.0;
};

Result<Setup> load_setup(const SetupOptions& opt);

/// The object mesh of an exhibit: every part merged, triangle -> part index as the material.
Mesh object_mesh(const scene::Exhibit& ex, std::vector<ggx::Material>& materials);

}  // namespace holo::rt
