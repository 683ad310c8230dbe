// Renderer conventions: analytic depth on a plane and a sphere; pinhole and equirectangular
// projections agree on the world points they see.

#include <gtest/gtest.h>

#include <cmath>

#include "shared/scene/projection.hpp"
#include "shared/scene/ray_scene.hpp"
#include "shared/synth/renderer.hpp"
#include "tests/scene/test_scenes.hpp"

namespace holo::scene {
namespace {

using testing::constant;
using testing::surface;
using testing::test_camera;

TEST(Render, PlaneDepthIsConstantZ) {
    // A wall at x = 3 facing the camera at the origin looking along +x: z-depth is 3 at every
    // pixel (the range along the ray is not).
    Exhibit ex;
    Pose wall{{3.0f, 0.0f, 0.0f}, {0.0f, -90.0f, 0.0f}};
    ex.background.push_back(surface("wall", make_plane({20, 20}), wall.matrix(), constant({0.5f, 0.5f, 0.5f})));
    auto rs = RayScene::build(ex);
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    msgs::CameraInfo cam = test_camera({0, 0, 0}, {1, 0, 0});
    synth::RgbdImage img;
    synth::render_camera(**rs, cam, img, 1, 2);
    for (int v = 0; v < img.depth.rows; ++v)
        for (int u = 0; u < img.depth.cols; ++u) {
            ASSERT_NEAR(img.depth.at<float>(v, u), 3.0f, 2e-5f) << u << "," << v;
            ASSERT_NEAR(img.radiance.at<glm::vec3>(v, u).x, 0.5f, 1e-6f);
            ASSERT_EQ(img.kind.at<uint8_t>(v, u), static_cast<uint8_t>(HitKind::kBackground));
        }
}

TEST(Render, SphereDepthMatchesAnalyticIntersection) {
    const glm::dvec3 c(2.5, 0.3, -0.2);
    const double r = 0.6;
    Exhibit ex;
    ex.background.push_back(surface("ball", make_sphere(static_cast<float>(r), 512),
                                    Pose{glm::vec3(c)}.matrix(), constant({1, 0, 0})));
    auto rs = RayScene::build(ex);
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    msgs::CameraInfo cam = test_camera({0, 0, 0}, {1, 0, 0});
    synth::RgbdImage img;
    synth::render_camera(**rs, cam, img, 1, 2);
    glm::dmat4 wfc = world_from_camera_d(cam);
    int hits = 0, checked = 0;
    for (int v = 0; v < img.depth.rows; ++v) {
        for (int u = 0; u < img.depth.cols; ++u) {
            glm::dvec3 rc = pinhole_ray(cam, u + 0.5, v + 0.5);
            glm::dvec3 d = glm::normalize(glm::dmat3(wfc) * rc);
            // |t d - c|^2 = r^2 with |d| = 1.
            double b = glm::dot(d, c), disc = b * b - (glm::dot(c, c) - r * r);
            float z = img.depth.at<float>(v, u);
            if (disc < 1e-4) {  // clear miss (grazing pixels skipped: the mesh is a polygon)
                if (disc < -1e-3) EXPECT_EQ(z, 0.0f) << u << "," << v;
                continue;
            }
            double t = b - std::sqrt(disc);
            double z_expect = t / glm::length(rc);
            ++checked;
            // 512 segments: the inscribed polygon lies within r * (1 - cos(pi/256)) = 4.5e-5 m.
            if (std::abs(z - z_expect) < 2e-4) ++hits;
        }
    }
    EXPECT_GT(checked, 200);
    EXPECT_GE(hits, checked * 99 / 100) << hits << " of " << checked;
}

TEST(Projection, EquirectRoundTrip) {
    for (double u = 0.25; u < 64; u += 3.7)
        for (double v = 0.25; v < 32; v += 2.9) {
            glm::dvec2 p = equirect_pixel(equirect_direction(u, v, 64, 32), 64, 32);
            EXPECT_NEAR(p.x, u, 1e-9);
            EXPECT_NEAR(p.y, v, 1e-9);
        }
    // +x is the centre column, +y left of it, up is row 0.
    EXPECT_NEAR(equirect_pixel({1, 0, 0}, 64, 32).x, 32.0, 1e-9);
    EXPECT_LT(equirect_pixel({0, 1, 0}, 64, 32).x, 32.0);
    EXPECT_NEAR(equirect_pixel({0, 0, 1}, 64, 32).y, 0.0, 1e-9);
}

TEST(Projection, CameraAndPanoramaSeeTheSameWorldPoints) {
    auto ex = load_exhibit(std::filesystem::path(HOLO_SOURCE_DIR) / "configs/exhibits/living_room.yaml");
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    auto rs = synth::background_scene(*ex);
    ASSERT_TRUE(rs.ok()) << rs.error().message;
    const int pw = 512, ph = 256;
    int agree = 0, total = 0;
    for (int k = 0; k < kSideCount; ++k) {
        msgs::CameraInfo cam = ex->camera_info(k);
        // A small version of the real camera: same FOV and pose.
        cam = make_camera_info("cam", 64, 36, ex->camera_model.hfov_deg, ex->camera_model.vfov_deg,
                               world_from_camera(cam), 0.2f, 20.0f);
        synth::RgbdImage img;
        synth::render_camera(**rs, cam, img, 1, 2);
        for (int v = 1; v < 36; v += 3)
            for (int u = 1; u < 64; u += 3) {
                float z = img.depth.at<float>(v, u);
                if (z <= 0) continue;
                glm::dvec3 p = back_project(cam, u + 0.5, v + 0.5, z);
                glm::dvec3 o(ex->panorama.position);
                glm::dvec2 px = equirect_pixel(p - o, pw, ph);
                glm::dvec3 d = equirect_direction(px.x, px.y, pw, ph);
                Hit hit;
                ASSERT_TRUE((*rs)->intersect(glm::vec3(o), glm::vec3(d), 0.0f, 1e9f, hit));
                glm::dvec3 q = o + double(hit.t) * d;
                ++total;
                // Points hidden from the panorama (behind furniture) see something nearer.
                if (glm::length(q - p) < 2e-3) ++agree;
            }
    }
    EXPECT_GT(total, 300);
    EXPECT_GE(agree, total * 9 / 10) << agree << " of " << total;
}

}  // namespace
}  // namespace holo::scene
