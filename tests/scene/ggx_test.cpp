// White furnace tests of shared/material/ggx.hpp as the path tracer uses it: the mean of
// ggx::sample's weight is the directional albedo that integrating eval_cos over the hemisphere gives;
// with F0 = 1 it never exceeds 1 and is close to 1 for low roughness.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shared/material/ggx.hpp"

namespace holo::ggx {
namespace {

glm::vec3 wo_at(float theta) { return {std::sin(theta), 0.0f, std::cos(theta)}; }

double mean_sample_weight(const Material& m, const glm::vec3& wo, int n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += sample(m, wo, u01(rng), u01(rng)).weight.x;
    return sum / n;
}

/// Albedo by integrating eval_cos over the hemisphere (midpoint rule in cos theta and phi).
double integrated_albedo(const Material& m, const glm::vec3& wo) {
    const int nt = 600, np = 600;
    double sum = 0.0;
    for (int i = 0; i < nt; ++i) {
        double ct = (i + 0.5) / nt;
        double st = std::sqrt(1.0 - ct * ct);
        for (int j = 0; j < np; ++j) {
            double phi = 2.0 * kPi * (j + 0.5) / np;
            glm::vec3 wi(static_cast<float>(st * std::cos(phi)), static_cast<float>(st * std::sin(phi)),
                         static_cast<float>(ct));
            sum += eval_cos(m, wo, wi).x;
        }
    }
    return sum * (2.0 * kPi) / (nt * np);  // d omega = d(cos theta) d phi
}

TEST(GgxFurnace, SampleWeightsIntegrateToTheAlbedo) {
    for (float rough : {0.3f, 0.5f, 0.8f}) {
        for (float theta : {0.1f, 0.7f, 1.2f}) {
            Material m{glm::vec3(0.8f), rough};
            glm::vec3 wo = wo_at(theta);
            double mc = mean_sample_weight(m, wo, 200000, 3);
            double quad = integrated_albedo(m, wo);
            EXPECT_NEAR(mc, quad, 0.01 + 0.02 * quad) << "roughness " << rough << " theta " << theta;
        }
    }
}

TEST(GgxFurnace, PerfectReflectorConservesEnergy) {
    for (float rough : {0.05f, 0.1f, 0.3f, 0.6f, 1.0f}) {
        for (float theta : {0.0f, 0.5f, 1.0f, 1.4f}) {
            Material m{glm::vec3(1.0f), rough};
            double e = mean_sample_weight(m, wo_at(theta), 100000, 5);
            EXPECT_LE(e, 1.0 + 1e-3) << "roughness " << rough << " theta " << theta;
            // Single scattering loses energy to masking as roughness grows (the height-correlated
            // G2/G1 weight); below 0.2 the loss is under a few percent.
            if (rough <= 0.1f && theta < 1.2f) EXPECT_GT(e, 0.97) << "roughness " << rough << " theta " << theta;
        }
    }
}

TEST(GgxFurnace, SampleDensityMatchesPdfVisible) {
    // weight = eval_cos / pdf_visible for every sampled direction.
    Material m{glm::vec3(0.9f, 0.6f, 0.5f), 0.4f};
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    glm::vec3 wo = glm::normalize(glm::vec3(0.3f, 0.2f, 0.8f));
    float alpha = alpha_from_roughness(m.roughness);
    for (int i = 0; i < 1000; ++i) {
        Sample s = sample(m, wo, u01(rng), u01(rng));
        if (s.weight == glm::vec3(0.0f)) continue;
        glm::vec3 ratio = eval_cos(m, wo, s.wi) / pdf_visible(wo, s.wi, alpha);
        EXPECT_NEAR(ratio.x, s.weight.x, 1e-3f * std::max(1.0f, s.weight.x));
        EXPECT_NEAR(ratio.z, s.weight.z, 1e-3f * std::max(1.0f, s.weight.z));
    }
}

}  // namespace
}  // namespace holo::ggx
