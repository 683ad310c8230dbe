#include "shared/image/kawase.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace holo::image {
namespace {

// Response of layer `level`, read at every source pixel centre, to an impulse at (px, px).
ImageF impulse_response(int level, int size, int px) {
    ImageF img(size, size, 0.0f);
    img.at(px, px) = 1.0f;
    std::vector<ImageF> layers = build_weight_pyramid(img, level + 1);
    ImageF r(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            r.at(x, y) = sample_layer(layers[size_t(level)], level, x + 0.5f, y + 0.5f);
    return r;
}

struct Moments {
    double sum = 0, mx = 0, my = 0, vx = 0, vy = 0;
};
Moments moments(const ImageF& r) {
    Moments m;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            m.sum += r.at(x, y);
            m.mx += r.at(x, y) * x;
            m.my += r.at(x, y) * y;
        }
    m.mx /= m.sum;
    m.my /= m.sum;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            m.vx += r.at(x, y) * (x - m.mx) * (x - m.mx);
            m.vy += r.at(x, y) * (y - m.my) * (y - m.my);
        }
    m.vx /= m.sum;
    m.vy /= m.sum;
    return m;
}

TEST(Kawase, LevelsHaveTheVarianceTheyStandFor) {
    // Averaged over the impulse's phase within a layer pixel (the read is shift-variant).
    for (int level = 1; level <= 5; ++level) {
        double v = 0;
        int n = 1 << level;
        for (int ph = 0; ph < n; ++ph) {
            Moments m = moments(impulse_response(level, 512, 256 + ph));
            EXPECT_NEAR(m.sum, 1.0, 2e-3) << level;
            v += 0.5 * (m.vx + m.vy);
        }
        v /= n;
        EXPECT_NEAR(v, kawase_variance(level), 0.05 * kawase_variance(level)) << level;
    }
}

TEST(Kawase, LevelsApproximateTheGaussianOfThatWidth) {
    // L1 distance between the response and the Gaussian of the layer's nominal sigma (centred on
    // the response's mean). Measured 0.105-0.116 for levels 1-5; the bound leaves a margin.
    for (int level = 1; level <= 5; ++level) {
        ImageF r = impulse_response(level, 512, 256);
        Moments m = moments(r);
        double s2 = kawase_variance(level), gsum = 0, l1 = 0;
        auto g = [&](int x, int y) {
            return std::exp(-((x - m.mx) * (x - m.mx) + (y - m.my) * (y - m.my)) / (2 * s2));
        };
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) gsum += g(x, y);
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) l1 += std::abs(g(x, y) / gsum - r.at(x, y));
        std::printf("level %d sigma %.2f px L1 %.3f\n", level, std::sqrt(s2), l1);
        EXPECT_LT(l1, 0.15) << "level " << level;
    }
}

TEST(Kawase, LayerForSigmaInvertsTheTable) {
    EXPECT_EQ(layer_for_sigma(0.0f, 6), 0.0f);
    for (int l = 1; l < 6; ++l) EXPECT_NEAR(layer_for_sigma(kawase_sigma(l), 6), float(l), 1e-4f);
    EXPECT_EQ(layer_for_sigma(1e6f, 6), 5.0f);
    float prev = -1.0f;
    for (float s = 0.0f; s < 20.0f; s += 0.25f) {
        float l = layer_for_sigma(s, 8);
        EXPECT_GE(l, prev);
        prev = l;
    }
}

TEST(Kawase, PremultipliedPyramidKeepsBackgroundOut) {
    // Foreground red on the left half, bright green background on the right half: the blurred
    // foreground radiance must stay red even where the weight falls off.
    Image3 color(256, 32);
    ImageF mask(256, 32, 0.0f);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 256; ++x) {
            bool fg = x < 128;
            color.at(x, y) = fg ? glm::vec3(1, 0, 0) : glm::vec3(0, 10, 0);
            mask.at(x, y) = fg ? 1.0f : 0.0f;
        }
    ForegroundPyramid p;
    build_foreground_pyramid(color, mask, 5, p);
    ASSERT_EQ(p.levels(), 5);
    FgSample edge = sample_foreground(p, 128.0f, 16.5f, 4.0f);
    EXPECT_GT(edge.weight, 0.05f);
    EXPECT_LT(edge.weight, 0.95f);
    EXPECT_NEAR(edge.radiance.r, 1.0f, 1e-4f);
    EXPECT_NEAR(edge.radiance.g, 0.0f, 1e-4f);
    FgSample inside = sample_foreground(p, 8.5f, 16.5f, 0.0f);
    EXPECT_FLOAT_EQ(inside.weight, 1.0f);
    FgSample outside = sample_foreground(p, 250.5f, 16.5f, 4.0f);
    EXPECT_EQ(outside.weight, 0.0f);
    // The weight pyramid alone (what the merger builds) is the same arithmetic.
    std::vector<ImageF> alone = build_weight_pyramid(mask, 5);
    ASSERT_EQ(alone.size(), 5u);
    EXPECT_EQ(alone[4].px, p.weight[4].px);
}

TEST(Kawase, EmptyMaskGivesZeroWeightEverywhere) {
    Image3 color(16, 16, glm::vec3(1.0f));
    ImageF mask(16, 16, 0.0f);
    ForegroundPyramid p;
    build_foreground_pyramid(color, mask, 4, p);
    EXPECT_EQ(sample_foreground(p, 8, 8, 3.0f).weight, 0.0f);
}

}  // namespace
}  // namespace holo::image
