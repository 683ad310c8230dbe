#pragma once
// Triangle meshes of an exhibit: procedural generators (boxes, spheres, cylinders, surfaces of
// revolution) and file loading through assimp. Meshes are plain values in their own local frame
// (metres, z up); an exhibit places them with a world_from_local transform.

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "shared/core/result.hpp"

namespace holo::scene {

/// Indexed triangle mesh. Triangles are counter-clockwise seen from the side their normal faces.
/// Thread-safety: a value type; const access from many threads is safe.
struct Mesh {
    std::vector<glm::vec3> positions;   ///< metres, local frame
    std::vector<glm::vec3> normals;     ///< unit, per vertex (smooth shading), same count as positions
    std::vector<glm::uvec3> triangles;  ///< vertex indices

    size_t triangle_count() const { return triangles.size(); }
    /// Appends `other` transformed by `m` (normals by its inverse transpose).
    void append(const Mesh& other, const glm::mat4& m = glm::mat4(1.0f));
    /// Axis-aligned bounds; returns false for an empty mesh.
    bool bounds(glm::vec3& lo, glm::vec3& hi) const;
};

/// Axis-aligned box centred at the origin; `inward` flips faces so the inside is visible (a room).
Mesh make_box(const glm::vec3& size, bool inward = false);
/// Rectangle in the local xy plane centred at the origin, normal +z.
Mesh make_plane(const glm::vec2& size);
/// UV sphere centred at the origin.
Mesh make_sphere(float radius, int segments = 32);
/// Closed cylinder along +z from z = 0 to z = height.
Mesh make_cylinder(float radius, float height, int segments = 24);
/// Surface of revolution about +z of a profile of (radius, z) points, in order (bottom to top).
/// Radii of 0 at the ends close the surface. Normals face away from the axis for a profile whose
/// z increases.
Mesh make_revolution(std::span<const glm::vec2> profile, int segments = 64);
/// Loads a mesh file (OBJ, PLY, ... anything assimp reads), merges all its meshes, triangulates,
/// generates smooth normals when the file has none. Error names the file and assimp's reason.
Result<Mesh> load_mesh_file(const std::filesystem::path& path);

}  // namespace holo::scene
