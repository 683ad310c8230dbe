#include "nodes/point_cloud_merger/cloud_merge.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "shared/image/kawase.hpp"

namespace holo::merger {
namespace {

// A 160x90 camera at (0, 0, 0.5) looking along +x (OpenCV frame: z forward = world +x,
// x right = world -y, y down = world -z).
struct TestCamera {
    int w = 160, h = 90;
    std::vector<uint8_t> color, mask;
    std::vector<float> depth;
    CameraFrame frame;

    TestCamera() : color(size_t(w) * h * 3, 0), mask(size_t(w) * h, 0), depth(size_t(w) * h, 0.0f) {
        msgs::CameraInfo& c = frame.info;
        c.width = uint32_t(w);
        c.height = uint32_t(h);
        c.fx = c.fy = 100.0;
        c.cx = w / 2.0;
        c.cy = h / 2.0;
        double m[16] = {0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0.5, 1};
        std::copy(m, m + 16, c.world_from_camera);
        c.min_depth_m = 0.2f;
        c.max_depth_m = 20.0f;
        frame.width = w;
        frame.height = h;
        frame.color = color.data();
        frame.color_step = size_t(w) * 3;
        frame.depth = depth.data();
        frame.depth_step = size_t(w) * 4;
        frame.mask = mask.data();
        frame.mask_step = size_t(w);
    }
    void set(int u, int v, float z, uint8_t r = 200) {
        mask[size_t(v) * w + u] = 255;
        depth[size_t(v) * w + u] = z;
        color[(size_t(v) * w + u) * 3] = r;
    }
};

MergeOptions plain() {
    MergeOptions o;
    o.voxel_leaf_m = 0.0f;
    o.outlier = OutlierFilter::kNone;
    o.expand = false;
    o.max_points = 0;
    return o;
}

TEST(Merge, LiftsForegroundPixelsToTheWorldFrameAndKeepsTheirSource) {
    TestCamera cam;
    cam.frame.camera_index = 2;
    for (int v = 30; v < 60; ++v)
        for (int u = 60; u < 100; ++u) cam.set(u, v, 2.0f);
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(std::span(&cam.frame, 1), plain(), pts, st);
    ASSERT_EQ(pts.size(), 30u * 40u);
    EXPECT_EQ(st.lifted, 1200u);
    for (const auto& p : pts) {
        EXPECT_EQ(p.camera, 2);
        EXPECT_EQ(p.expanded, 0);
        EXPECT_EQ(p.r, 200);
        EXPECT_NEAR(p.x, 2.0f, 1e-5f);
        EXPECT_NEAR(p.y, -(p.u + 0.5 - 80.0) / 100.0 * 2.0, 1e-5);
        EXPECT_NEAR(p.z, 0.5 - (p.v + 0.5 - 45.0) / 100.0 * 2.0, 1e-5);
        EXPECT_NEAR(p.radius, 0.71f * 2.0f / 100.0f, 1e-6f);
    }
}

TEST(Merge, InvalidDepthAndBackgroundAreNotLifted) {
    TestCamera cam;
    cam.set(10, 10, 0.0f);         // invalid
    cam.set(11, 10, 0.1f);         // nearer than min_depth
    cam.set(12, 10, NAN);          // not a number
    cam.depth[size_t(20) * cam.w + 20] = 3.0f;  // depth but not foreground
    cam.set(13, 10, 1.0f);
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(std::span(&cam.frame, 1), plain(), pts, st);
    ASSERT_EQ(pts.size(), 1u);
    EXPECT_EQ(pts[0].u, 13);
}

TEST(Merge, VoxelGridThinsAndKeepsAMemberPixel) {
    TestCamera cam;
    for (int v = 0; v < 90; ++v)
        for (int u = 0; u < 160; ++u) cam.set(u, v, 1.0f);
    MergeOptions o = plain();
    o.voxel_leaf_m = 0.05f;
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(std::span(&cam.frame, 1), o, pts, st);
    EXPECT_EQ(st.lifted, 14400u);
    EXPECT_LT(pts.size(), 14400u / 10);
    EXPECT_GT(pts.size(), 100u);
    for (const auto& p : pts) {
        // The member's own lifted position lies in the same voxel as the centroid.
        double y = -(p.u + 0.5 - 80.0) / 100.0, z = 0.5 - (p.v + 0.5 - 45.0) / 100.0;
        EXPECT_LT(std::abs(p.y - y), 0.05 * 1.01);
        EXPECT_LT(std::abs(p.z - z), 0.05 * 1.01);
        EXPECT_GE(p.radius, 0.025f);
    }
}

TEST(Merge, StatisticalAndRadiusFiltersRemoveStrayPoints) {
    for (OutlierFilter f : {OutlierFilter::kStatistical, OutlierFilter::kRadius}) {
        TestCamera cam;
        for (int v = 20; v < 70; ++v)
            for (int u = 40; u < 120; ++u) cam.set(u, v, 1.5f);
        // Flying pixels far behind the surface, isolated from each other.
        const int strays[][2] = {{5, 5}, {150, 80}, {5, 80}, {150, 5}};
        for (auto& s : strays) cam.set(s[0], s[1], 6.0f);
        MergeOptions o = plain();
        o.outlier = f;
        o.ror_radius_m = 0.05f;
        std::vector<msgs::CloudPoint> pts;
        MergeStats st;
        merge(std::span(&cam.frame, 1), o, pts, st);
        EXPECT_EQ(st.lifted, 4004u);
        for (const auto& p : pts) EXPECT_LT(p.x, 2.0f) << "stray survived, filter " << int(f);
        EXPECT_GT(pts.size(), 3900u);
    }
}

TEST(Merge, ExpansionAddsTheBlurBandAtTheBorderDepth) {
    TestCamera cam;
    // A 40x30 block: edge pixels at 1.5 m, interior at 1.0 m, so d_bor = 1.5 exactly.
    for (int v = 30; v < 60; ++v)
        for (int u = 60; u < 100; ++u) {
            bool edge = v == 30 || v == 59 || u == 60 || u == 99;
            cam.set(u, v, edge ? 1.5f : 1.0f);
        }
    EXPECT_FLOAT_EQ(border_depth(cam.frame), 1.5f);
    MergeOptions o = plain();
    o.expand = true;
    o.expand_levels = 4;
    o.expand_stride = 1;
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(std::span(&cam.frame, 1), o, pts, st);
    EXPECT_FLOAT_EQ(st.d_bor_m[0], 1.5f);
    ASSERT_GT(st.expanded, 100u);
    EXPECT_EQ(pts.size(), st.lifted + st.expanded);
    // The reference band, computed here from the same pyramid.
    image::ImageF mask(cam.w, cam.h, 0.0f);
    for (int v = 0; v < cam.h; ++v)
        for (int u = 0; u < cam.w; ++u) mask.at(u, v) = cam.mask[size_t(v) * cam.w + u] ? 1.0f : 0.0f;
    auto rho = image::build_weight_pyramid(mask, 4);
    uint32_t band = 0;
    for (int v = 0; v < cam.h; ++v)
        for (int u = 0; u < cam.w; ++u) {
            float w = image::sample_layer(rho[3], 3, u + 0.5f, v + 0.5f);
            if (w > 1e-4f && w < 1 - 1e-4f && !cam.mask[size_t(v) * cam.w + u]) ++band;
        }
    EXPECT_EQ(st.expanded, band);
    for (const auto& p : pts) {
        if (!p.expanded) continue;
        EXPECT_NEAR(p.x, 1.5f, 1e-5f);  // depth along the optical axis = world x here
        EXPECT_EQ(cam.mask[size_t(p.v) * cam.w + p.u], 0);
        // Within the blur's reach of the block.
        EXPECT_GT(p.u, 60 - 40);
        EXPECT_LT(p.u, 100 + 40);
    }
}

TEST(Merge, PointBudgetIsHonoured) {
    TestCamera cam;
    for (int v = 0; v < 90; ++v)
        for (int u = 0; u < 160; ++u) cam.set(u, v, 1.0f);
    MergeOptions o = plain();
    o.max_points = 1000;
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(std::span(&cam.frame, 1), o, pts, st);
    EXPECT_EQ(pts.size(), 1000u);
    EXPECT_EQ(st.budget_dropped, 14400u - 1000u);
    EXPECT_GT(pts[0].radius, 0.71f * 0.01f * 3.0f);  // grown by sqrt(14.4)
}

TEST(Merge, CamerasAreMergedWithTheirOwnPoses) {
    TestCamera a, b;
    b.frame.camera_index = 1;
    // b is a rotated 90 degrees about z: looks along +y.
    double m[16] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0.5, 1};
    std::copy(m, m + 16, b.frame.info.world_from_camera);
    a.set(80, 45, 2.0f);
    b.set(80, 45, 3.0f);
    CameraFrame frames[2] = {a.frame, b.frame};
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(frames, plain(), pts, st);
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_NEAR(pts[0].x, 2.0f, 1e-5f);
    EXPECT_EQ(pts[1].camera, 1);
    EXPECT_NEAR(pts[1].y, 3.0f, 1e-5f);
    EXPECT_NEAR(pts[1].x, 0.5 / 100.0 * 3.0, 1e-5);
}

}  // namespace
}  // namespace holo::merger
