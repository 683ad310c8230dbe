// The ground-truth path tracer: converges like 1/sqrt(spp), is deterministic for a seed (whatever
// the thread count), sees actors in reflections and marks the foreground region.

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "shared/pathtracer/pathtracer.hpp"
#include "tests/scene/test_scenes.hpp"

namespace holo::pathtracer {
namespace {

using scene::testing::sphere_object_exhibit;
using scene::testing::test_camera;

double rmse(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
    double sum = 0.0;
    int n = 0;
    for (int v = 0; v < a.rows; ++v)
        for (int u = 0; u < a.cols; ++u) {
            if (!mask.at<uint8_t>(v, u)) continue;
            glm::vec3 d = a.at<glm::vec3>(v, u) - b.at<glm::vec3>(v, u);
            sum += glm::dot(d, d);
            ++n;
        }
    return std::sqrt(sum / std::max(n, 1));
}

msgs::CameraInfo view() { return test_camera({1.2f, 0.0f, 0.0f}, {0, 0, 0}, 24, 24, 40.0f, 40.0f); }

TEST(PathTracer, MirrorSphereInConstantEnvironmentIsFresnel) {
    // A near-mirror (roughness 0: alpha clamped to 1e-3) reflects the constant environment once:
    // radiance = L * F(cos) exactly, F from Schlick, so the pixel values are known.
    auto ex = sphere_object_exhibit(0.3f, {0, 0, 0}, {glm::vec3(0.5f), 0.0f});
    auto rs = scene::RayScene::build(ex);
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    Options o;
    o.spp = 4;
    o.environment = glm::vec3(2.0f);
    o.threads = 2;
    msgs::CameraInfo cam = test_camera({1.2f, 0.0f, 0.0f}, {0, 0, 0}, 24, 24, 40.0f, 40.0f);
    ViewImage img = render_view(**rs, cam, o);
    // Centre pixel: normal incidence, F = F0.
    glm::vec3 c = img.radiance.at<glm::vec3>(12, 12);
    EXPECT_NEAR(c.x, 2.0f * 0.5f, 0.02f);
    EXPECT_GT(cv::countNonZero(img.coverage), 100);
    EXPECT_EQ(img.coverage.at<uint8_t>(0, 0), 0);
    EXPECT_EQ(img.radiance.at<glm::vec3>(0, 0), glm::vec3(0.0f));
}

// The RMSE of a sphere of `mat` (radius 0.3 m, constant environment 1) at 16, 64 and 256 spp
// against a render at ref_spp, over the reference's coverage eroded by an erode x erode box;
// each pooled over `seeds` renders (seed seed_step * i + k + 1 for render k of count i).
void rmse_at_16_64_256(const ggx::Material& mat, int ref_spp, int erode, int seeds, int seed_step, double e[3]) {
    e[0] = e[1] = e[2] = std::nan("");  // what the ratios see when the scene does not build
    const auto ex = sphere_object_exhibit(0.3f, {0, 0, 0}, mat);  // the scene refers to it
    auto rs = scene::RayScene::build(ex);
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    Options o;
    o.environment = glm::vec3(1.0f);
    o.threads = 2;
    o.spp = ref_spp;
    o.seed = 99;
    ViewImage ref = render_view(**rs, view(), o);
    cv::Mat interior;
    cv::erode(ref.coverage, interior, cv::Mat::ones(erode, erode, CV_8U));
    const int spps[3] = {16, 64, 256};
    for (int i = 0; i < 3; ++i) {
        double mse = 0.0;
        for (int k = 0; k < seeds; ++k) {
            o.spp = spps[i];
            o.seed = uint64_t(seed_step * i + k + 1);
            const double r = rmse(render_view(**rs, view(), o).radiance, ref.radiance, interior);
            mse += r * r / seeds;
        }
        e[i] = std::sqrt(mse);
    }
}

TEST(PathTracer, ErrorFallsLikeOneOverSqrtSpp) {
    // Interior pixels only: edge pixels also carry coverage (jitter) variance of another scale.
    double e[3];
    rmse_at_16_64_256({glm::vec3(0.9f, 0.7f, 0.5f), 0.5f}, 2048, 3, 1, 1, e);
    // 4x the samples halves the error (the reference's own noise is ~1/3 of e[2]).
    EXPECT_NEAR(e[0] / e[1], 2.0, 0.45) << e[0] << " " << e[1];
    EXPECT_NEAR(e[1] / e[2], 2.0, 0.5) << e[1] << " " << e[2];
    EXPECT_GT(e[0], 1e-3) << "the sphere is glossy: there must be noise to converge";
}

TEST(PathTracer, MirrorSphereErrorFallsLikeOneOverSqrtSpp) {
    // A mirror (roughness 0) in a constant environment: every path is deterministic given its
    // position in the pixel, so the noise is that of the pixel-footprint integral (Fresnel varying
    // over the pixel). Interior pixels: the silhouette's partial coverage is a Bernoulli variable
    // of another scale whose few pixels would dominate the RMSE. Away from the rim too (a 5 x 5
    // erosion): near grazing angles Fresnel changes fast and a few pixels would dominate; the
    // RMSE is pooled over three seeds for the same reason.
    double e[3];
    rmse_at_16_64_256({glm::vec3(0.6f, 0.5f, 0.4f), 0.0f}, 4096, 5, 3, 10, e);
    EXPECT_NEAR(e[0] / e[1], 2.0, 0.45) << e[0] << " " << e[1];
    EXPECT_NEAR(e[1] / e[2], 2.0, 0.5) << e[1] << " " << e[2];
    EXPECT_GT(e[0], 1e-5) << "a mirror still has pixel-footprint noise";
}

TEST(PathTracer, SameSeedSameImageAnyThreadCount) {
    auto ex = sphere_object_exhibit(0.3f, {0, 0, 0}, {glm::vec3(0.9f), 0.3f});
    ex.background.push_back(scene::testing::surface("floor", scene::make_plane({4, 4}),
                                                    scene::Pose{{0, 0, -0.5f}}.matrix(),
                                                    scene::Texture{scene::Texture::Kind::kChecker,
                                                                   {0.9f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.9f}, 0.1f}));
    auto rs = scene::RayScene::build(ex);
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    Options o;
    o.spp = 24;
    o.pass_spp = 8;
    o.environment = glm::vec3(0.3f);
    o.threads = 1;
    ViewImage a = render_view(**rs, view(), o);
    o.threads = 2;
    o.pass_spp = 5;
    ViewImage b = render_view(**rs, view(), o);
    EXPECT_EQ(cv::norm(a.radiance, b.radiance, cv::NORM_INF), 0.0);
    o.seed = 2;
    ViewImage c = render_view(**rs, view(), o);
    EXPECT_GT(cv::norm(a.radiance, c.radiance, cv::NORM_INF), 0.0) << "another seed, other noise";
}

TEST(PathTracer, ActorNearTheObjectMakesAForegroundRegion) {
    auto ex = sphere_object_exhibit(0.3f, {0, 0, 0}, {glm::vec3(0.95f), 0.1f});
    ex.background.push_back(scene::testing::surface("room", scene::make_box({6, 6, 6}, true), glm::mat4(1.0f),
                                                    scene::testing::constant({0.3f, 0.3f, 0.3f})));
    scene::Actor ball;
    ball.name = "ball";
    ball.path.push_back({0.0, {0.35f, 0.45f, 0.0f}, 0.0f});
    ball.parts.push_back(scene::testing::surface("ball", scene::make_sphere(0.15f, 32), glm::mat4(1.0f),
                                                 scene::testing::constant({1.0f, 1.0f, 0.0f})));
    ex.actors.push_back(ball);
    auto with = scene::RayScene::build(ex);
    auto without = scene::RayScene::build(ex, {.background = true, .actors = false, .object = true});
    ASSERT_TRUE(with.ok() && without.ok());
    Options o;
    o.spp = 16;
    o.threads = 2;
    ViewImage a = render_view(**with, view(), o);
    ViewImage b = render_view(**without, view(), o);
    cv::Mat region = foreground_region(a, b, 0.2f);
    int n = cv::countNonZero(region);
    EXPECT_GT(n, 5) << "the yellow ball is reflected";
    EXPECT_LT(n, cv::countNonZero(a.coverage) / 2);
    // The same render twice has no region: the same seed gives the same noise.
    EXPECT_EQ(cv::countNonZero(foreground_region(b, render_view(**without, view(), o), 0.2f)), 0);
    // The reflection sits on the +y side of the sphere, which is image right for this camera
    // (looking along -x with z up, x_cam = forward cross up = +y).
    int right = cv::countNonZero(region(cv::Rect(12, 0, 12, 24)));
    EXPECT_GT(right, n * 3 / 4);
}

}  // namespace
}  // namespace holo::pathtracer
