// The back end alone on ideal inputs: the four RGBD cameras of the living-room exhibit rendered
// without the sensor model (exact depth, the actor mask from the renderer), merged by the merger's
// kernel and traced by the tracer's kernels, against the path-traced ground truth over the
// dynamic foreground reflection region. Separates the tracer's error from the front end's
// (background subtraction and depth filtering), which reflection_graph_test includes.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "nodes/reflection_tracer/embree_backend.hpp"
#include "nodes/reflection_tracer/scene_setup.hpp"
#include "nodes/reflection_tracer/tracer.hpp"
#include "shared/eval/metrics.hpp"
#include "shared/pathtracer/pathtracer.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/image_io.hpp"
#include "shared/synth/renderer.hpp"
#include "tests/reflection/foreground_inputs.hpp"

using namespace holo;

namespace {
constexpr int kFrame = 30, kSize = 160, kSpp = 64;

cv::Mat to_mat(const rt::Image3& img) {
    cv::Mat m(img.height, img.width, CV_32FC3);
    std::memcpy(m.data, img.px.data(), img.px.size() * 12);
    return m;
}
}  // namespace

TEST(ReflectionIdeal, IdealCamerasAgainstGroundTruth) {
    const std::string path = std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/living_room.yaml";
    auto ex = scene::load_exhibit(path);
    ASSERT_TRUE(ex.ok()) << ex.error().message;
    ex->views.width = ex->views.height = kSize;
    const double t = ex->timeline.frame_time(kFrame);

    // Four ideal RGBD frames; colour as the driver sends it (sRGB8 of the radiance).
    auto cams = synth::camera_scene(*ex);
    ASSERT_TRUE(cams.ok());
    (*cams)->set_time(t);
    std::array<synth::RgbdImage, 4> img;
    std::array<cv::Mat, 4> srgb, mask;
    std::vector<merger::CameraFrame> frames;
    for (int c = 0; c < 4; ++c) {
        msgs::CameraInfo info = ex->camera_info(c);
        synth::render_camera(**cams, info, img[size_t(c)], 1, 2);
        srgb[size_t(c)] = synth::to_srgb8(img[size_t(c)].radiance);
        mask[size_t(c)] = img[size_t(c)].kind == uint8_t(scene::HitKind::kActor);
        frames.push_back(test::camera_frame(info, c, srgb[size_t(c)], img[size_t(c)].depth, mask[size_t(c)]));
    }
    merger::MergeOptions mo;
    mo.outlier = merger::OutlierFilter::kNone;
    std::vector<msgs::CloudPoint> pts;
    merger::MergeStats ms;
    merger::merge(frames, mo, pts, ms);
    ASSERT_GT(ms.lifted, 1000u);

    rt::SetupOptions so;
    so.exhibit = path;
    so.view_size = kSize;
    auto setup = rt::load_setup(so);
    ASSERT_TRUE(setup.ok()) << setup.error().message;
    rt::Foreground fg;
    for (int c = 0; c < 4; ++c)
        test::add_camera(fg, c, frames[size_t(c)].info, srgb[size_t(c)], mask[size_t(c)], /*colour_in_mask_only=*/false);
    test::add_cloud(fg, pts);
    fg.grid.build(fg.discs);

    rt::MeshBvh bvh;
    bvh.build(setup->mesh);
    rt::TraceOptions opt;
    opt.object_centre = setup->object_centre;
    rt::BaselineCache cache;
    rt::build_dynamic_environment(setup->scene, fg, opt, cache);

    auto full = scene::RayScene::build(*ex);
    auto still = scene::RayScene::build(*ex, scene::SceneContents{.background = true, .actors = false, .object = true});
    ASSERT_TRUE(full.ok() && still.ok());
    (*full)->set_time(t);
    pathtracer::Options po;
    po.spp = kSpp;
    po.threads = 2;
    std::vector<eval::RegionError> e_ours, e_ibl;
    for (int k = 0; k < 4; ++k) {
        rt::HitBuffer hits;
        bvh.hit_points(setup->views[size_t(k)], hits, 2);
        rt::ViewBuffers ours, ibl;
        rt::trace_foreground(hits, setup->scene, fg, opt, ours);
        rt::shade_static(hits, setup->scene, opt, ours);
        rt::composite_view(hits, setup->scene, opt, ours);
        rt::shade_ibl(hits, setup->scene, cache, opt, ibl);
        msgs::CameraInfo view = ex->view_info(k);
        pathtracer::ViewImage gt = pathtracer::render_view(**full, view, po);
        pathtracer::ViewImage gt_static = pathtracer::render_view(**still, view, po);
        cv::Mat region = pathtracer::foreground_region(gt, gt_static);
        cv::Mat g = eval::to_display(gt.radiance);
        e_ours.push_back(eval::mse_in_region(eval::to_display(to_mat(ours.psi_f)), g, region));
        if (const char* dump = std::getenv("HOLO_REFLECTION_DUMP")) {
            cv::Mat reg, row, bgr, w(kSize, kSize, CV_32FC1, ours.phi_w.px.data());
            cv::cvtColor(region, reg, cv::COLOR_GRAY2RGB);
            cv::Mat wv;
            cv::Mat w8;
            w.convertTo(w8, CV_8U, 255.0);
            cv::cvtColor(w8, wv, cv::COLOR_GRAY2RGB);
            std::vector<cv::Mat> parts = {eval::to_8bit(eval::to_display(to_mat(ours.psi_f))),
                                          eval::to_8bit(eval::to_display(to_mat(ibl.psi_f))), eval::to_8bit(g), reg, wv};
            cv::hconcat(parts, row);
            cv::cvtColor(row, bgr, cv::COLOR_RGB2BGR);
            cv::imwrite(std::string(dump) + "/ideal_view" + std::to_string(k) + ".png", bgr);
        }
        e_ibl.push_back(eval::mse_in_region(eval::to_display(to_mat(ibl.psi_f)), g, region));
    }
    eval::RegionError o = eval::pool(e_ours), i = eval::pool(e_ibl);
    std::printf("ideal cameras, frame %d, %dx%d views: %u points, region %zu px; MSE ours %.5f, ibl %.5f\n", kFrame,
                kSize, kSize, ms.output, o.pixels, o.mse, i.mse);
    ASSERT_GT(o.pixels, 50u) << "the dynamic region is empty: the test would prove nothing";
    // Measured 2026-12-13 on the redesigned exhibit (the visitor's blue book 0.6 m in front of
    // side 0, the ball 0.6 m in front of side 1, both inside the facing camera's view): ours
    // 0.0813, ibl 0.1077 over 446 px (ours / ibl = 0.75). The ground truth is seeded and
    // thread-count independent, so the numbers repeat; the margins below only absorb compiler and
    // library differences.
    //  - ours < 0.10: the absolute bound, the measured 0.081 with a margin.
    //  - ours < 0.85 x ibl: the paper's claim in this setting. The book and the ball are 0.6 m from
    //    the axis, so the environment map from the vase's centre misplaces their reflections by
    //    7-9 degrees while our rays start on the surface. The bound asks for a 15 % gain (measured
    //    25 %), not the paper's 2-4x, which this exhibit does not reach (docs/perf/reflection.md).
    EXPECT_LT(o.mse, 0.10);
    EXPECT_LT(o.mse, 0.85 * i.mse) << "ours must beat IBL where the foreground is close to the object";
}
