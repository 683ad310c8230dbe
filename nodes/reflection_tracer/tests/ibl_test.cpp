#include "nodes/reflection_tracer/ibl.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "shared/material/ggx.hpp"

namespace holo::rt {
namespace {

TEST(Equirect, DirectionAndPixelAreInverse) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.01f, 0.99f);
    for (int i = 0; i < 200; ++i) {
        float px = u(rng) * 256, py = u(rng) * 128;
        glm::vec2 back = equirect_pixel(equirect_direction(px, py, 256, 128), 256, 128);
        EXPECT_NEAR(back.x, px, 1e-2f);
        EXPECT_NEAR(back.y, py, 1e-2f);
    }
    glm::vec2 up = equirect_pixel({0, 0, 1}, 256, 128);
    EXPECT_NEAR(up.y, 0.0f, 1e-4f);
    glm::vec2 px = equirect_pixel({1, 0, 0}, 256, 128);
    EXPECT_NEAR(px.x, 128.0f, 1e-3f);
}

// Independent reference: midpoint quadrature of the BRDF * cos over the hemisphere.
glm::vec3 albedo_by_quadrature(const ggx::Material& m, float n_dot_v) {
    glm::vec3 wo(std::sqrt(1 - n_dot_v * n_dot_v), 0, n_dot_v);
    const int nt = 1024, np = 512;
    glm::dvec3 sum(0.0);
    for (int i = 0; i < nt; ++i) {
        double th = (i + 0.5) / nt * ggx::kPi / 2;
        for (int j = 0; j < np; ++j) {
            double ph = (j + 0.5) / np * 2 * ggx::kPi;
            glm::vec3 wi(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
            sum += glm::dvec3(ggx::eval_cos(m, wo, wi)) * std::sin(th);
        }
    }
    return glm::vec3(sum * (double(ggx::kPi) / 2 / nt) * (2 * double(ggx::kPi) / np));
}

TEST(Equirect, FastEquirectIsWithinFloatRounding) {
    // Every octant, the poles, the seam at phi = pi and the axes.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<glm::vec3> dirs = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                                   {-1, 1e-7f, 0}, {-1, -1e-7f, 0}, {1e-6f, 0, 1}, {0, 1e-6f, -1}};
    for (int i = 0; i < 200000; ++i) {
        glm::vec3 d(u(rng), u(rng), u(rng));
        if (glm::length(d) > 1e-3f) dirs.push_back(glm::normalize(d));
    }
    float worst = 0.0f;
    for (const glm::vec3& d : dirs) {
        glm::vec2 a = equirect_unit(d), b = equirect_unit_fast(d);
        float du = std::abs(a.x - b.x);
        du = std::min(du, std::abs(1.0f - du));  // u wraps at the seam
        worst = std::max({worst, du, std::abs(a.y - b.y)});
    }
    EXPECT_LT(worst, 3e-7f);
}

TEST(DfgLut, MatchesNumericalIntegration) {
    DfgLut lut = build_dfg_lut(32, 1024);
    ggx::Material m{{0.95f, 0.64f, 0.54f}, 0.0f};
    for (float rough : {0.3f, 0.5f, 0.8f}) {
        for (float nv : {0.3f, 0.6f, 0.95f}) {
            m.roughness = rough;
            glm::vec3 ref = albedo_by_quadrature(m, nv);
            glm::vec3 got = lut.reflectance(m.f0, nv, rough);
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(got[c], ref[c], 0.02f * ref[c] + 2e-3f)
                    << "roughness " << rough << " n.v " << nv << " channel " << c;
        }
    }
}

TEST(DfgLut, MatchesRandomGgxSampleEstimate) {
    // The LUT uses Hammersley points; a plain Monte Carlo of ggx::sample must agree with it.
    DfgLut lut = build_dfg_lut(32, 1024);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    ggx::Material m{{0.9f, 0.5f, 0.2f}, 0.4f};
    const float nv = 0.5f;
    glm::vec3 wo(std::sqrt(1 - nv * nv), 0, nv);
    glm::dvec3 sum(0.0);
    const int n = 200000;
    for (int i = 0; i < n; ++i) sum += glm::dvec3(ggx::sample(m, wo, u(rng), u(rng)).weight);
    glm::vec3 mc = glm::vec3(sum / double(n));
    glm::vec3 got = lut.reflectance(m.f0, nv, m.roughness);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], mc[c], 0.01f);
}

TEST(DfgLut, MirrorIsSchlick) {
    DfgLut lut = build_dfg_lut(32, 256);
    glm::vec3 f0(0.9f, 0.6f, 0.5f);
    for (float nv : {0.4f, 0.7f, 0.98f}) {
        glm::vec3 got = lut.reflectance(f0, nv, 0.0f);
        glm::vec3 ref = ggx::fresnel_schlick(f0, nv);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], ref[c], 0.01f);
    }
}

Image3 test_panorama(int w) {
    Image3 p(w, w / 2);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            glm::vec3 d = equirect_direction(x + 0.5f, y + 0.5f, p.width, p.height);
            p.at(x, y) = glm::vec3(0.5f) + 0.5f * d;
        }
    return p;
}

TEST(Prefilter, ConstantEnvironmentStaysConstant) {
    Image3 pano(64, 32, glm::vec3(0.25f, 0.5f, 2.0f));
    PrefilterOptions o;
    o.levels = 4;
    o.base_width = 32;
    o.min_width = 8;
    o.samples = 32;
    EnvPyramid p = prefilter_environment(pano, o);
    ASSERT_EQ(p.levels.size(), 4u);
    for (float r : {0.0f, 0.33f, 0.7f, 1.0f}) {
        glm::vec3 v = p.lookup(glm::normalize(glm::vec3(0.3f, -0.2f, 0.5f)), r);
        EXPECT_NEAR(v.r, 0.25f, 1e-3f);
        EXPECT_NEAR(v.b, 2.0f, 1e-2f);
    }
}

TEST(Prefilter, RoughLevelsBlurALinearEnvironmentTowardsItsMean) {
    // For L(d) = 0.5 + 0.5 d, a lobe of growing width averages d, so the prefiltered value along
    // +z moves from 1.0 towards the mean 0.5 + 0.5 E[cos] monotonically.
    PrefilterOptions o;
    o.levels = 5;
    o.base_width = 64;
    o.min_width = 16;
    o.samples = 128;
    EnvPyramid p = prefilter_environment(test_panorama(128), o);
    float prev = 2.0f;
    for (int m = 0; m < 5; ++m) {
        float v = p.lookup({0, 0, 1}, float(m) / 4.0f).z;
        EXPECT_LT(v, prev + 1e-3f) << m;
        prev = v;
    }
    EXPECT_GT(p.lookup({0, 0, 1}, 0.0f).z, 0.98f);
    EXPECT_LT(p.lookup({0, 0, 1}, 1.0f).z, 0.9f);
}

TEST(Prefilter, CacheRoundTripsAndRejectsOtherKeys) {
    PrefilterOptions o;
    o.levels = 3;
    o.base_width = 16;
    o.min_width = 8;
    o.samples = 8;
    Image3 pano = test_panorama(32);
    EnvPyramid p = prefilter_environment(pano, o);
    uint64_t key = prefilter_key(pano, o);
    std::string path = ::testing::TempDir() + "/holo_env_cache_test.bin";
    ASSERT_TRUE(save_env_pyramid(path, key, p).ok());
    auto back = load_env_pyramid(path, key);
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->levels.size(), p.levels.size());
    EXPECT_EQ(back->levels[2].px, p.levels[2].px);
    EXPECT_FALSE(load_env_pyramid(path, key + 1).ok());
    o.samples = 9;
    EXPECT_NE(prefilter_key(pano, o), key);
    std::remove(path.c_str());
}

}  // namespace
}  // namespace holo::rt
