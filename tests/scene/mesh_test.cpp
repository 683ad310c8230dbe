// Mesh generators and loading: areas match the analytic surfaces, vertex normals agree with the
// triangles' winding, the teapot file loads, and the solid textures do what the exhibit schema says.

#include <gtest/gtest.h>

#include <cmath>

#include "shared/scene/mesh.hpp"
#include "shared/scene/texture.hpp"

namespace holo::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;

double area(const Mesh& m) {
    double a = 0.0;
    for (const auto& t : m.triangles)
        a += 0.5 * glm::length(glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]));
    return a;
}

/// Fraction of triangles whose winding normal points the way their vertex normals do.
double winding_agreement(const Mesh& m) {
    int agree = 0;
    for (const auto& t : m.triangles) {
        glm::vec3 n = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
        glm::vec3 vn = m.normals[t.x] + m.normals[t.y] + m.normals[t.z];
        agree += glm::dot(n, vn) > 0.0f;
    }
    return double(agree) / m.triangles.size();
}

TEST(Mesh, SphereAreaAndOutwardNormals) {
    Mesh m = make_sphere(0.5f, 128);
    EXPECT_NEAR(area(m), 4 * kPi * 0.25, 4 * kPi * 0.25 * 2e-3);
    EXPECT_EQ(winding_agreement(m), 1.0);
    for (size_t i = 0; i < m.positions.size(); ++i) EXPECT_GT(glm::dot(m.positions[i], m.normals[i]), 0.0f);
}

TEST(Mesh, BoxInwardFacesTheInside) {
    Mesh out = make_box({2, 3, 4}), in = make_box({2, 3, 4}, true);
    EXPECT_NEAR(area(out), 2 * (6 + 8 + 12), 1e-4);
    EXPECT_EQ(winding_agreement(out), 1.0);
    EXPECT_EQ(winding_agreement(in), 1.0);
    for (size_t i = 0; i < in.positions.size(); ++i) EXPECT_LT(glm::dot(in.positions[i], in.normals[i]), 0.0f);
}

TEST(Mesh, CylinderAndRevolution) {
    Mesh c = make_cylinder(0.1f, 0.5f, 256);
    EXPECT_NEAR(area(c), 2 * kPi * 0.1 * 0.5 + 2 * kPi * 0.01, 1e-3);
    EXPECT_EQ(winding_agreement(c), 1.0);
    // A cone frustum profile: lateral area pi (r1 + r2) s.
    const glm::vec2 profile[] = {{0.2f, 0.0f}, {0.1f, 0.3f}};
    Mesh f = make_revolution(profile, 256);
    double s = std::sqrt(0.1 * 0.1 + 0.3 * 0.3);
    EXPECT_NEAR(area(f), kPi * 0.3 * s, 1e-3);
    EXPECT_EQ(winding_agreement(f), 1.0);
    glm::vec3 lo, hi;
    ASSERT_TRUE(f.bounds(lo, hi));
    EXPECT_NEAR(hi.z, 0.3f, 1e-6f);
    EXPECT_NEAR(hi.x, 0.2f, 1e-6f);
}

TEST(Mesh, AppendTransformsPositionsAndNormals) {
    Mesh m;
    m.append(make_plane({1, 1}), glm::mat4(glm::vec4(0, 0, -2, 0), glm::vec4(0, 1, 0, 0), glm::vec4(1, 0, 0, 0),
                                           glm::vec4(5, 0, 0, 1)));  // z -> x, non-uniform scale in x
    for (const auto& n : m.normals) EXPECT_NEAR(glm::length(n - glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
    for (const auto& p : m.positions) EXPECT_NEAR(p.x, 5.0f, 1e-6f);
}

TEST(Mesh, TeapotLoads) {
    auto m = load_mesh_file(std::filesystem::path(HOLO_SOURCE_DIR) / "configs/meshes/teapot.obj");
    ASSERT_TRUE(m.ok()) << m.error().message;
    EXPECT_EQ(m->triangle_count(), 992u);
    glm::vec3 lo, hi;
    ASSERT_TRUE(m->bounds(lo, hi));
    EXPECT_NEAR(hi.z - lo.z, 15.75f, 1e-3f) << "z up after the conversion";
    auto missing = load_mesh_file("/nonexistent/mesh.obj");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("/nonexistent/mesh.obj"), std::string::npos);
}

TEST(Texture, KindsBehaveAsDocumented) {
    Texture t;
    t.color_a = {1, 0, 0};
    t.color_b = {0, 0, 1};
    t.scale_m = 0.5f;
    t.kind = Texture::Kind::kConstant;
    EXPECT_EQ(t.eval({3, 4, 5}), glm::vec3(1, 0, 0));
    t.kind = Texture::Kind::kChecker;
    EXPECT_NE(t.eval({0.25f, 0.25f, 0.25f}), t.eval({0.75f, 0.25f, 0.25f}));
    EXPECT_EQ(t.eval({0.25f, 0.25f, 0.25f}), t.eval({0.75f, 0.75f, 0.25f}));
    t.kind = Texture::Kind::kStripes;
    t.axis = 1;
    EXPECT_EQ(t.eval({0.0f, 0.25f, 0}), t.eval({9.0f, 0.25f, 3}));
    EXPECT_NE(t.eval({0.0f, 0.25f, 0}), t.eval({0.0f, 0.75f, 0}));
    t.kind = Texture::Kind::kGradient;
    t.axis = 2;
    EXPECT_EQ(t.eval({0, 0, -1}), glm::vec3(1, 0, 0));
    EXPECT_EQ(t.eval({0, 0, 1}), glm::vec3(0, 0, 1));
    t.kind = Texture::Kind::kNoise;
    t.intensity = 2.0f;
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < 1000; ++i) {
        glm::vec3 c = t.eval({i * 0.037f, i * 0.011f, 0.3f});
        EXPECT_NEAR(c.x + c.z, 2.0f, 1e-5f) << "a mix of the two colours, times the intensity";
        lo = std::min(lo, double(c.x));
        hi = std::max(hi, double(c.x));
    }
    EXPECT_GT(hi - lo, 1.0) << "noise has contrast";
}

}  // namespace
}  // namespace holo::scene
