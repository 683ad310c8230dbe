#include "shared/scene/mesh.hpp"

#include <cmath>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace holo::scene {
namespace {

constexpr float kPi = 3.14159265358979323846f;

void add_quad(Mesh& m, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 n) {
    auto base = static_cast<uint32_t>(m.positions.size());
    for (const auto& p : {a, b, c, d}) {
        m.positions.push_back(p);
        m.normals.push_back(n);
    }
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
}

}  // namespace

void Mesh::append(const Mesh& other, const glm::mat4& m) {
    auto base = static_cast<uint32_t>(positions.size());
    glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(m)));
    for (size_t i = 0; i < other.positions.size(); ++i) {
        positions.push_back(glm::vec3(m * glm::vec4(other.positions[i], 1.0f)));
        normals.push_back(glm::normalize(nm * other.normals[i]));
    }
    for (const auto& t : other.triangles) triangles.push_back(t + glm::uvec3(base));
}

bool Mesh::bounds(glm::vec3& lo, glm::vec3& hi) const {
    if (positions.empty()) return false;
    lo = hi = positions.front();
    for (const auto& p : positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    return true;
}

Mesh make_box(const glm::vec3& size, bool inward) {
    Mesh m;
    glm::vec3 h = 0.5f * size;
    // Each face wound counter-clockwise seen from outside.
    add_quad(m, {h.x, -h.y, -h.z}, {h.x, h.y, -h.z}, {h.x, h.y, h.z}, {h.x, -h.y, h.z}, {1, 0, 0});
    add_quad(m, {-h.x, h.y, -h.z}, {-h.x, -h.y, -h.z}, {-h.x, -h.y, h.z}, {-h.x, h.y, h.z}, {-1, 0, 0});
    add_quad(m, {h.x, h.y, -h.z}, {-h.x, h.y, -h.z}, {-h.x, h.y, h.z}, {h.x, h.y, h.z}, {0, 1, 0});
    add_quad(m, {-h.x, -h.y, -h.z}, {h.x, -h.y, -h.z}, {h.x, -h.y, h.z}, {-h.x, -h.y, h.z}, {0, -1, 0});
    add_quad(m, {-h.x, -h.y, h.z}, {h.x, -h.y, h.z}, {h.x, h.y, h.z}, {-h.x, h.y, h.z}, {0, 0, 1});
    add_quad(m, {-h.x, h.y, -h.z}, {h.x, h.y, -h.z}, {h.x, -h.y, -h.z}, {-h.x, -h.y, -h.z}, {0, 0, -1});
    if (inward) {
        for (auto& t : m.triangles) std::swap(t.y, t.z);
        for (auto& n : m.normals) n = -n;
    }
    return m;
}

Mesh make_plane(const glm::vec2& size) {
    Mesh m;
    glm::vec2 h = 0.5f * size;
    add_quad(m, {-h.x, -h.y, 0}, {h.x, -h.y, 0}, {h.x, h.y, 0}, {-h.x, h.y, 0}, {0, 0, 1});
    return m;
}

Mesh make_sphere(float radius, int segments) {
    Mesh m;
    int rings = std::max(segments / 2, 3);
    int sectors = std::max(segments, 3);
    for (int i = 0; i <= rings; ++i) {
        float theta = kPi * i / rings;
        for (int j = 0; j <= sectors; ++j) {
            float phi = 2.0f * kPi * j / sectors;
            glm::vec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            m.positions.push_back(radius * n);
            m.normals.push_back(n);
        }
    }
    auto idx = [&](int i, int j) { return static_cast<uint32_t>(i * (sectors + 1) + j); };
    for (int i = 0; i < rings; ++i) {
        for (int j = 0; j < sectors; ++j) {
            // theta grows downwards from the north pole, so (i, j) -> (i+1, j) -> (i+1, j+1) is CCW from outside.
            if (i != 0) m.triangles.push_back({idx(i, j), idx(i + 1, j), idx(i, j + 1)});
            if (i != rings - 1) m.triangles.push_back({idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1)});
        }
    }
    return m;
}

Mesh make_revolution(std::span<const glm::vec2> profile, int segments) {
    Mesh m;
    int n = static_cast<int>(profile.size());
    if (n < 2) return m;
    segments = std::max(segments, 3);
    // Per-profile-point normal from the neighbouring segments' (dz, -dr) directions.
    std::vector<glm::vec2> pn(n);
    for (int i = 0; i < n; ++i) {
        glm::vec2 acc(0.0f);
        if (i > 0) {
            glm::vec2 d = profile[i] - profile[i - 1];
            acc += glm::normalize(glm::vec2(d.y, -d.x));
        }
        if (i < n - 1) {
            glm::vec2 d = profile[i + 1] - profile[i];
            acc += glm::normalize(glm::vec2(d.y, -d.x));
        }
        pn[i] = glm::length(acc) > 1e-9f ? glm::normalize(acc) : glm::vec2(0, 1);
    }
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j <= segments; ++j) {
            float phi = 2.0f * kPi * j / segments;
            float c = std::cos(phi), s = std::sin(phi);
            m.positions.push_back({profile[i].x * c, profile[i].x * s, profile[i].y});
            glm::vec3 nn(pn[i].x * c, pn[i].x * s, pn[i].y);
            m.normals.push_back(glm::normalize(nn));
        }
    }
    auto idx = [&](int i, int j) { return static_cast<uint32_t>(i * (segments + 1) + j); };
    for (int i = 0; i < n - 1; ++i) {
        for (int j = 0; j < segments; ++j) {
            // A ring of radius 0 (a closed end) collapses one of the two triangles: leave it out.
            if (profile[i].x > 0.0f) m.triangles.push_back({idx(i, j), idx(i, j + 1), idx(i + 1, j + 1)});
            if (profile[i + 1].x > 0.0f) m.triangles.push_back({idx(i, j), idx(i + 1, j + 1), idx(i + 1, j)});
        }
    }
    return m;
}

Mesh make_cylinder(float radius, float height, int segments) {
    const glm::vec2 profile[] = {{0.0f, 0.0f}, {radius, 0.0f}, {radius, height}, {0.0f, height}};
    // Revolve the cap and side rings separately so the rim keeps hard edges.
    Mesh m;
    m.append(make_revolution(std::span(profile, 2), segments));
    m.append(make_revolution(std::span(profile + 1, 2), segments));
    m.append(make_revolution(std::span(profile + 2, 2), segments));
    return m;
}

Result<Mesh> load_mesh_file(const std::filesystem::path& path) {
    Assimp::Importer importer;
    const aiScene* s = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                            aiProcess_GenSmoothNormals |
                                                            aiProcess_PreTransformVertices);
    if (!s || !s->mRootNode) {
        return make_error("{}: cannot load mesh: {}", path.string(), importer.GetErrorString());
    }
    Mesh out;
    for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
        const aiMesh* am = s->mMeshes[mi];
        auto base = static_cast<uint32_t>(out.positions.size());
        for (unsigned v = 0; v < am->mNumVertices; ++v) {
            out.positions.push_back({am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z});
            glm::vec3 n = am->HasNormals() ? glm::vec3(am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z)
                                           : glm::vec3(0, 0, 1);
            float len = glm::length(n);
            out.normals.push_back(len > 1e-12f && std::isfinite(len) ? n / len : glm::vec3(0, 0, 1));
        }
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
            const aiFace& face = am->mFaces[f];
            if (face.mNumIndices != 3) continue;  // points and lines left by triangulation
            out.triangles.push_back(glm::uvec3(face.mIndices[0], face.mIndices[1], face.mIndices[2]) + glm::uvec3(base));
        }
    }
    if (out.triangles.empty()) return make_error("{}: mesh file has no triangles", path.string());
    return out;
}

}  // namespace holo::scene
