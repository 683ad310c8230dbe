#include "nodes/point_cloud_merger/cloud_merge.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "nodes/point_cloud_merger/tests/expand_previous.hpp"
#include "nodes/point_cloud_merger/tests/expand_reference.hpp"
#include "nodes/point_cloud_merger/tests/synthetic_cloud.hpp"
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

namespace holo::merger {
namespace {

bool same_point(const msgs::CloudPoint& a, const msgs::CloudPoint& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.radius == b.radius && a.r == b.r && a.g == b.g &&
           a.b == b.b && a.camera == b.camera && a.u == b.u && a.v == b.v && a.expanded == b.expanded;
}

// expand_border (the mask's box, reused buffers, the float mask written over the union of this
// camera's box and the previous one's, samples whose taps read only zero rows or columns skipped)
// against the whole-image reference: the same points in the same order, for the four figure
// cameras (one cut by the image border), strides 1 to 3, 4 and 6 layers, and a camera without
// foreground; the float mask buffer is shared by the cameras of a call and kept between calls.
TEST(ExpandBorder, AddsExactlyThePointsOfTheWholeImageExpansion) {
    testing::FigureCameras cams(5);
    testing::FigureCameras empty(6, 1);
    std::fill(empty.mask[0].begin(), empty.mask[0].end(), uint8_t(0));
    std::vector<CameraFrame> frames = cams.frames;
    frames.push_back(empty.frames[0]);
    frames.back().camera_index = 1;
    for (int stride : {1, 2, 3})
        for (int levels : {4, 6}) {
            MergeOptions o;
            o.expand_stride = stride;
            o.expand_levels = levels;
            std::vector<msgs::CloudPoint> got, want;
            float d_got[4] = {-1, -1, -1, -1}, d_want[4] = {-1, -1, -1, -1};
            expand_border(frames, o, got, d_got);
            reference::expand_border(frames, o, want, d_want);
            // And the previous expand_border (the float mask converted over every pixel).
            std::vector<msgs::CloudPoint> prev;
            float d_prev[4];
            previous::expand_border(frames, o, prev, d_prev);
            ASSERT_EQ(prev.size(), want.size()) << "stride " << stride << " levels " << levels;
            for (size_t i = 0; i < prev.size(); ++i) ASSERT_TRUE(same_point(prev[i], want[i])) << i;
            ASSERT_GT(want.size(), 1000u) << "stride " << stride << " levels " << levels;
            ASSERT_EQ(got.size(), want.size()) << "stride " << stride << " levels " << levels;
            size_t differ = 0;
            for (size_t i = 0; i < got.size(); ++i) differ += !same_point(got[i], want[i]);
            EXPECT_EQ(differ, 0u) << "stride " << stride << " levels " << levels;
            for (int c = 0; c < 4; ++c) EXPECT_EQ(d_got[c], d_want[c]) << "camera " << c;
        }
    for (const CameraFrame& f : frames) EXPECT_EQ(border_depth(f), reference::border_depth(f));
    EXPECT_GT(border_depth(cams.frames[0]), 1.3f);
    EXPECT_EQ(border_depth(empty.frames[0]), 0.0f);
}

// The grid's k-nearest search against PCL's k-d tree: the same points survive, for several
// clouds, neighbour counts and thresholds (the flying pixels are what is removed).
TEST(StatisticalInliers, KeepsExactlyThePointsPclKeeps) {
    for (uint32_t seed : {1u, 2u, 3u})
        for (int k : {4, 8, 16})
            for (float mul : {1.0f, 1.5f}) {
                std::vector<msgs::CloudPoint> pts = testing::figure_cloud(seed, 0.012f);
                std::vector<uint32_t> grid, pcl;
                std::vector<uint32_t> per_point;
                statistical_inliers(pts, k, mul, grid);
                statistical_inliers(pts, k, mul, per_point, true);
                statistical_inliers_pcl(pts, k, mul, pcl);
                ASSERT_GT(pcl.size(), pts.size() / 2);
                ASSERT_LT(pcl.size(), pts.size());
                EXPECT_EQ(grid, pcl) << "seed " << seed << " k " << k << " mul " << mul;
                EXPECT_EQ(per_point, pcl) << "seed " << seed << " k " << k << " mul " << mul;
            }
}

// The same on what the merger filters: the four figure cameras lifted and thinned by the voxel
// grid (points on a lattice, so many neighbours tie in distance).
TEST(StatisticalInliers, KeepsExactlyThePointsPclKeepsOfAMergedCloud) {
    testing::FigureCameras cams(9);
    MergeOptions o;
    o.outlier = OutlierFilter::kNone;
    o.expand = false;
    o.max_points = 0;
    std::vector<msgs::CloudPoint> pts;
    MergeStats st;
    merge(cams.frames, o, pts, st);
    ASSERT_GT(pts.size(), 5000u);
    for (int k : {8, 20}) {
        std::vector<uint32_t> grid, per_point, pcl;
        statistical_inliers(pts, k, 1.5f, grid);
        statistical_inliers(pts, k, 1.5f, per_point, true);
        statistical_inliers_pcl(pts, k, 1.5f, pcl);
        ASSERT_LT(pcl.size(), pts.size());
        EXPECT_EQ(grid, pcl) << "k " << k;
        EXPECT_EQ(per_point, pcl) << "k " << k;
    }
}

TEST(StatisticalInliers, SmallAndDegenerateClouds) {
    std::vector<msgs::CloudPoint> pts(12);
    for (size_t i = 0; i < pts.size(); ++i) pts[i].x = float(i % 3) * 0.01f;  // duplicates, a line
    pts.back().x = 5.0f;
    std::vector<uint32_t> grid, pcl;
    statistical_inliers(pts, 8, 1.0f, grid);
    statistical_inliers_pcl(pts, 8, 1.0f, pcl);
    EXPECT_EQ(grid, pcl);
}

}  // namespace
}  // namespace holo::merger
