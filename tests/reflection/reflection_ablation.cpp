// bench_reflection_ablation: the reflection graph's front end, replayed in one process with the
// nodes' own kernels and default parameters, stage by stage against the exact inputs the synthetic
// exhibit can give, to find which stage's error costs the MSE of tests/reflection_graph_test.cpp.
//
//   bench_reflection_ablation [EXHIBIT] [--start 64] [--eval 75] [--size 96] [--spp 64] [--bg 5]
//                             [--dump DIR] [--old-warmup] [--no-miss-fallback] [--ss N]
//                             [--lobe-scale X]
// (--old-warmup: the depth filter with warmup_output_fill off, as it was before README R13;
//  HOLO_ABLATION_DEBUG_VIEW=k prints every region pixel of view k: ray, hit, weight, colours.)
//
// Per camera it plays what the graph plays (gamma_s frames, then frames start..eval through the
// synthetic camera with the sensor model) through background_subtractor's BackgroundSubtractor and
// temporal_depth_filter's DepthFilter, a second filter chain fed the renderer's exact actor mask,
// and keeps at the evaluated frame: the MOG2 mask, the exact mask, the sensor depth, the filtered
// depths and the exact depth. It prints how the masks and depths differ, then for every
// combination (mask x depth x d_bor expansion) merges with the merger's kernel (node defaults) and
// traces ours and ibl with the tracer's kernels (node defaults) against the ground truth of
// `holo scene gt` (the cache the graph test uses), over the dynamic foreground reflection region.
// The row "mog2 / filtered / expand" is what the graph computes. docs/perf/reflection.md section 4.

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "msgs/message.hpp"
#include "shared/core/check.hpp"
#include "nodes/background_subtractor/mask_kernel.hpp"
#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "nodes/reflection_tracer/embree_backend.hpp"
#include "nodes/reflection_tracer/scene_setup.hpp"
#include "nodes/reflection_tracer/tracer.hpp"
#include "nodes/temporal_depth_filter/depth_filter.hpp"
#include "shared/core/atomic_file.hpp"
#include "shared/eval/ground_truth.hpp"
#include "shared/eval/metrics.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/renderer.hpp"
#include "shared/synth/synthetic_camera.hpp"
#include "tests/reflection/foreground_inputs.hpp"

namespace fs = std::filesystem;
using namespace holo;
using holo::rt::GridHit;

namespace {

struct Args {
    std::string exhibit = std::string(HOLO_SOURCE_DIR) + "/configs/exhibits/living_room.yaml";
    int start = 64, eval = 75, size = 96, spp = 64, bg = 5;
    std::string dump;  // folder for per-camera mask images ("" = none)
    bool old_warmup = false;  // the filter as before R13 (warm-up frames publish the blend push)
    bool miss_fallback = true;  // the tracer's miss_fallback (false: the paper's step 3 exactly)
    int ss = 1;                 // psi_r samples per pixel per axis (the tracer's supersample)
    float lobe_scale = 1.0f;    // the tracer's lobe_scale
    int env_levels = 0;         // the tracer's env_levels (0 = its default)
};

/// What one camera leaves at the evaluated frame.
struct CamAtEval {
    msgs::CameraInfo info{};
    cv::Mat rgb;                        // sensor colour (sRGB8)
    cv::Mat mask_mog2, mask_exact;      // 255 foreground
    cv::Mat depth_sensor, depth_exact;  // metres, 0 invalid
    cv::Mat depth_filt_mog2, depth_filt_exact;  // the filter fed each mask
};

struct Mse {
    double ours = 0, ibl = 0;
    size_t pixels = 0;
    uint32_t points = 0, expanded = 0;
    std::array<double, 4> view_ours{}, view_ibl{};
    std::array<size_t, 4> view_px{};
    // Region pixels split by whether ours' mirror ray finds a disc of omega_i (squared errors
    // summed, display values): where it finds none, ours shows the static room.
    size_t hit_px = 0, miss_px = 0;
    double whole_ours = 0, whole_ibl = 0;  // over the whole object (the stability scenarios' error)
    double hit_ours = 0, hit_ibl = 0, miss_ours = 0, miss_ibl = 0;
};

class Backend {
public:
    Backend(const Args& a, const eval::GtFrame& gt) : a_(a), gt_(gt) {
        rt::SetupOptions so;
        so.exhibit = a.exhibit;
        so.view_size = a.size;
        if (a.env_levels > 0) so.prefilter.levels = a.env_levels;
        auto s = rt::load_setup(so);
        HOLO_CHECK(s.ok(), "setup: %s", s.error().message.c_str());
        setup_ = std::move(*s);
        bvh_.build(setup_.mesh);
        for (int k = 0; k < 4; ++k) bvh_.hit_points(setup_.views[size_t(k)], hits_[size_t(k)], 2);
        if (a.ss > 1) {
            so.view_size = a.size * a.ss;
            auto s2 = rt::load_setup(so);
            HOLO_CHECK(s2.ok(), "setup: %s", s2.error().message.c_str());
            for (int k = 0; k < 4; ++k) bvh_.hit_points(s2->views[size_t(k)], hits_ss_[size_t(k)], 2);
        }
    }

    Mse run(const std::array<CamAtEval, 4>& cams, const std::array<const cv::Mat*, 4>& masks,
            const std::array<const cv::Mat*, 4>& depths, bool expand, std::array<rt::Image3, 4>* ours_out,
            std::array<rt::Image3, 4>* ibl_out = nullptr) const {
        std::vector<merger::CameraFrame> frames;
        for (int c = 0; c < 4; ++c) {
            frames.push_back(test::camera_frame(cams[size_t(c)].info, c, cams[size_t(c)].rgb, *depths[size_t(c)], *masks[size_t(c)]));
        }
        merger::MergeOptions mo;  // the merger node's defaults (statistical outlier removal)
        mo.expand = expand;
        std::vector<msgs::CloudPoint> pts;
        merger::MergeStats ms;
        merger::merge(frames, mo, pts, ms);

        rt::Foreground fg;
        for (int c = 0; c < 4; ++c)
            test::add_camera(fg, c, frames[size_t(c)].info, cams[size_t(c)].rgb, *masks[size_t(c)],
                             /*colour_in_mask_only=*/true);
        test::add_cloud(fg, pts);
        fg.grid.build(fg.discs, 8.0f);
        rt::TraceOptions opt;
        opt.object_centre = setup_.object_centre;
        opt.miss_fallback = a_.miss_fallback;
        opt.lobe_scale = a_.lobe_scale;
        rt::BaselineCache cache;
        rt::build_dynamic_environment(setup_.scene, fg, opt, cache);

        std::vector<eval::RegionError> eo, ei, wo, wi;  // dynamic region; whole object
        Mse r;
        for (int k = 0; k < 4; ++k) {
            rt::ViewBuffers ours, ibl;
            const rt::HitBuffer& hb = a_.ss > 1 ? hits_ss_[size_t(k)] : hits_[size_t(k)];
            rt::trace_foreground(hb, setup_.scene, fg, opt, ours);
            rt::shade_static(hb, setup_.scene, opt, ours);
            rt::composite_view(hb, setup_.scene, opt, ours);
            rt::shade_ibl(hb, setup_.scene, cache, opt, ibl);
            if (a_.ss > 1) {  // box average of linear radiance, uncovered samples black (as the gt)
                ours.psi_f = box_down(ours.psi_f, a_.ss);
                ibl.psi_f = box_down(ibl.psi_f, a_.ss);
                ours.phi_w = rt::ImageF(ours.psi_f.width, ours.psi_f.height);
            }
            cv::Mat g = eval::to_display(gt_.radiance[size_t(k)]);
            if (const char* dv = std::getenv("HOLO_ABLATION_DEBUG_VIEW"); dv && std::atoi(dv) == k) {
                cv::Mat od = eval::to_display(to_mat(ours.psi_f)), id = eval::to_display(to_mat(ibl.psi_f));
                cv::Mat gs = eval::to_display(gt_.radiance_static[size_t(k)]);
                for (int y = 0; y < g.rows; ++y)
                    for (int x = 0; x < g.cols; ++x) {
                        if (!gt_.region[size_t(k)].at<uint8_t>(y, x)) continue;
                        size_t i = size_t(y) * size_t(g.cols) + size_t(x);
                        GridHit h = fg.grid.intersect(hits_[size_t(k)].position[i], hits_[size_t(k)].reflected[i], 1e-4f, 1e4f);
                        auto pr = [](const cv::Vec3f& v) { return fmt::format("({:.2f} {:.2f} {:.2f})", v[0], v[1], v[2]); };
                        glm::vec3 rd = hits_[size_t(k)].reflected[i];
                        std::printf("  v%d (%2d,%2d) dir (%.2f %.2f %.2f) hit %s t %.2f cam %d w %.2f | ours %s ibl %s gt %s gt_static %s\n", k, x, y,
                                    rd.x, rd.y, rd.z, h ? "y" : "n", h ? h.t : 0.f, h ? int(fg.sources[h.index].camera) : -1,
                                    ours.phi_w.px[i], pr(od.at<cv::Vec3f>(y, x)).c_str(), pr(id.at<cv::Vec3f>(y, x)).c_str(),
                                    pr(g.at<cv::Vec3f>(y, x)).c_str(), pr(gs.at<cv::Vec3f>(y, x)).c_str());
                    }
            }
            eo.push_back(eval::mse_in_region(eval::to_display(to_mat(ours.psi_f)), g, gt_.region[size_t(k)]));
            wo.push_back(eval::mse_in_region(eval::to_display(to_mat(ours.psi_f)), g, gt_.coverage[size_t(k)]));
            wi.push_back(eval::mse_in_region(eval::to_display(to_mat(ibl.psi_f)), g, gt_.coverage[size_t(k)]));
            ei.push_back(eval::mse_in_region(eval::to_display(to_mat(ibl.psi_f)), g, gt_.region[size_t(k)]));
            if (ours_out) (*ours_out)[size_t(k)] = ours.psi_f;
            if (ibl_out) (*ibl_out)[size_t(k)] = ibl.psi_f;
            r.view_ours[size_t(k)] = eo.back().mse;
            r.view_ibl[size_t(k)] = ei.back().mse;
            r.view_px[size_t(k)] = eo.back().pixels;
            {
                cv::Mat od = eval::to_display(to_mat(ours.psi_f)), id = eval::to_display(to_mat(ibl.psi_f));
                for (int y = 0; y < g.rows; ++y)
                    for (int x = 0; x < g.cols; ++x) {
                        if (!gt_.region[size_t(k)].at<uint8_t>(y, x)) continue;
                        size_t i = size_t(y) * size_t(g.cols) + size_t(x);
                        const bool hit = hits_[size_t(k)].valid[i] && !fg.grid.empty() &&
                                         fg.grid.intersect(hits_[size_t(k)].position[i], hits_[size_t(k)].reflected[i],
                                                           1e-4f, 1e4f);
                        cv::Vec3f eo3 = od.at<cv::Vec3f>(y, x) - g.at<cv::Vec3f>(y, x);
                        cv::Vec3f ei3 = id.at<cv::Vec3f>(y, x) - g.at<cv::Vec3f>(y, x);
                        (hit ? r.hit_px : r.miss_px) += 1;
                        (hit ? r.hit_ours : r.miss_ours) += double(eo3.dot(eo3));
                        (hit ? r.hit_ibl : r.miss_ibl) += double(ei3.dot(ei3));
                    }
            }
        }
        eval::RegionError o = eval::pool(eo), i = eval::pool(ei);
        r.ours = o.mse;
        r.ibl = i.mse;
        r.whole_ours = eval::pool(wo).mse;
        r.whole_ibl = eval::pool(wi).mse;
        r.pixels = o.pixels;
        r.points = ms.output;
        r.expanded = ms.expanded;
        return r;
    }

    static rt::Image3 box_down(const rt::Image3& img, int n) {
        rt::Image3 out(img.width / n, img.height / n);
        for (int y = 0; y < out.height; ++y)
            for (int x = 0; x < out.width; ++x) {
                glm::vec3 sum(0.0f);
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) sum += img.at(x * n + i, y * n + j);
                out.at(x, y) = sum / float(n * n);
            }
        return out;
    }

    static cv::Mat to_mat(const rt::Image3& img) {
        cv::Mat m(img.height, img.width, CV_32FC3);
        std::memcpy(m.data, img.px.data(), img.px.size() * 12);
        return m;
    }

private:
    const Args& a_;
    const eval::GtFrame& gt_;
    rt::Setup setup_;
    rt::MeshBvh bvh_;
    std::array<rt::HitBuffer, 4> hits_;
    std::array<rt::HitBuffer, 4> hits_ss_;  // at size * ss (--ss)
};

void play_camera(const Args& a, const scene::Exhibit& ex, int c, CamAtEval& out) {
    auto cam = synth::SyntheticCamera::create(ex, c, 2);
    HOLO_CHECK(cam.ok(), "camera %d: %s", c, cam.error().message.c_str());
    auto ideal = synth::camera_scene(ex);
    HOLO_CHECK(ideal.ok(), "camera scene");
    bgs::BackgroundSubtractor sub{bgs::MaskParams{}};
    tdf::DepthFilterParams fp;
    fp.pull_push.warmup_output_fill = !a.old_warmup;
    tdf::DepthFilter filt_mog2{fp}, filt_exact{fp};
    out.info = (*cam)->info();
    synth::CameraFrame f;
    cv::Mat mask, empty;
    uint64_t seq = 0;
    (*cam)->render_background(f, 0);  // cache mode replays one gamma_s frame
    for (int b = 0; b < a.bg; ++b, ++seq) {
        sub.process(f.rgb8, f.depth, seq, msgs::kFlagBackground, mask);
        filt_mog2.process(f.rgb8, f.depth, mask, seq, msgs::kFlagBackground);
        filt_exact.process(f.rgb8, f.depth, mask, seq, msgs::kFlagBackground);
    }
    for (int k = a.start; k <= a.eval; ++k, ++seq) {
        (*cam)->render(uint64_t(k), f);
        sub.process(f.rgb8, f.depth, seq, 0, mask);
        (*ideal)->set_time(ex.timeline.frame_time(k));
        synth::RgbdImage img;
        synth::render_camera(**ideal, out.info, img, 1, 2);
        cv::Mat exact = img.kind == uint8_t(scene::HitKind::kActor);
        auto r1 = filt_mog2.process(f.rgb8, f.depth, mask, seq, 0);
        auto r2 = filt_exact.process(f.rgb8, f.depth, exact, seq, 0);
        if (k == a.eval) {
            out.rgb = f.rgb8.clone();
            out.mask_mog2 = mask.clone();
            out.mask_exact = exact.clone();
            out.depth_sensor = f.depth.clone();
            out.depth_exact = f.gt_depth.clone();
            out.depth_filt_mog2 = r1.depth.clone();
            out.depth_filt_exact = r2.depth.clone();
        }
    }
}

void mask_report(int c, const CamAtEval& m) {
    cv::Mat a = m.mask_mog2 != 0, b = m.mask_exact != 0;
    int na = cv::countNonZero(a), nb = cv::countNonZero(b);
    int fp = cv::countNonZero(a & ~b), fn = cv::countNonZero(~a & b);
    // Distance of false-positive pixels from the exact silhouette (how far the mask bulges).
    cv::Mat dist;
    cv::distanceTransform(~b, dist, cv::DIST_L2, 3);
    double fp_mean = 0, fp_max = 0;
    if (fp > 0) {
        cv::Mat fpm = a & ~b;
        fp_mean = cv::mean(dist, fpm)[0];
        cv::minMaxLoc(dist, nullptr, &fp_max, nullptr, nullptr, fpm);
    }
    auto depth_err = [&](const cv::Mat& d, const cv::Mat& where, double& mean_abs, int& n, int& invalid) {
        mean_abs = 0;
        n = 0;
        invalid = 0;
        for (int y = 0; y < d.rows; ++y)
            for (int x = 0; x < d.cols; ++x) {
                if (!where.at<uint8_t>(y, x)) continue;
                float z = d.at<float>(y, x), g = m.depth_exact.at<float>(y, x);
                if (!(z > 0)) { ++invalid; continue; }
                mean_abs += std::abs(double(z) - g);
                ++n;
            }
        if (n) mean_abs /= n;
    };
    double e_raw, e_fm, e_fe, e_fp;
    int n1, n2, n3, n4, i1, i2, i3, i4;
    cv::Mat both = a & b;
    depth_err(m.depth_sensor, b, e_raw, n1, i1);
    depth_err(m.depth_filt_mog2, both, e_fm, n2, i2);
    depth_err(m.depth_filt_exact, b, e_fe, n3, i3);
    cv::Mat fpm = a & ~b;
    depth_err(m.depth_filt_mog2, fpm, e_fp, n4, i4);
    std::printf("cam%d mask: mog2 %6d px, exact %6d px, false+ %5d (mean %.1f px, max %.1f px outside), "
                "false- %5d | depth |err| m: sensor-in-exact %.3f (%d invalid), filt(mog2)-in-both %.3f (%d invalid), "
                "filt(exact)-in-exact %.3f (%d invalid), filt(mog2)-in-false+ %.3f (vs exact bg depth)\n",
                c, na, nb, fp, fp_mean, fp_max, fn, e_raw, i1, e_fm, i2, e_fe, i3, e_fp);
}

}  // namespace

int main(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (s == "--start") a.start = std::stoi(next());
        else if (s == "--eval") a.eval = std::stoi(next());
        else if (s == "--size") a.size = std::stoi(next());
        else if (s == "--spp") a.spp = std::stoi(next());
        else if (s == "--bg") a.bg = std::stoi(next());
        else if (s == "--dump") a.dump = next();
        else if (s == "--old-warmup") a.old_warmup = true;
        else if (s == "--no-miss-fallback") a.miss_fallback = false;
        else if (s == "--ss") a.ss = std::stoi(next());
        else if (s == "--lobe-scale") a.lobe_scale = std::stof(next());
        else if (s == "--env-levels") a.env_levels = std::stoi(next());
        else if (!s.empty() && s[0] != '-') a.exhibit = s;
        else {
            std::fprintf(stderr, "usage: %s [EXHIBIT] [--start N] [--eval N] [--size PX] [--spp N] [--bg N] [--dump DIR] [--old-warmup] [--no-miss-fallback] [--ss N] [--lobe-scale X] [--env-levels N]\n", argv[0]);
            return 2;
        }
    }
    auto ex = scene::load_exhibit(a.exhibit);
    if (!ex) {
        std::fprintf(stderr, "%s\n", ex.error().message.c_str());
        return 1;
    }
    const fs::path bin = fs::path(HOLO_BINARY_DIR) / "bin";
    eval::GtRequest req;
    req.exhibit = a.exhibit;
    req.frame = a.eval;
    req.spp = a.spp;
    req.size = a.size;
    // The graph test's folder for the same case (reflection_graph_test.cpp), so the two share it.
    const fs::path gt_dir = files::cache_root() / "gt_h6_test" /
                            (fs::path(a.exhibit).stem().string() + "_frame" + std::to_string(a.eval));
    auto gt = eval::ensure_gt(bin / "holo-scene", req, gt_dir, fs::temp_directory_path() / "reflection_ablation_gt.log");
    if (!gt) {
        std::fprintf(stderr, "ground truth: %s\n", gt.error().message.c_str());
        return 1;
    }
    std::array<CamAtEval, 4> cams;
    for (int c = 0; c < 4; ++c) play_camera(a, *ex, c, cams[size_t(c)]);
    std::printf("exhibit %s, gamma_s %d, frames %d..%d, views %d px, gt %d spp, filter warmup_output_fill %d\n",
                ex->name.c_str(), a.bg, a.start, a.eval, a.size, a.spp, int(!a.old_warmup));
    for (int c = 0; c < 4; ++c) mask_report(c, cams[size_t(c)]);
    if (!a.dump.empty()) {
        fs::create_directories(a.dump);
        for (int c = 0; c < 4; ++c) {
            // red = mog2 only (false +), green = exact only (false -), white = both
            cv::Mat vis(cams[size_t(c)].rgb.size(), CV_8UC3, cv::Scalar(0, 0, 0));
            cv::Mat a1 = cams[size_t(c)].mask_mog2 != 0, b1 = cams[size_t(c)].mask_exact != 0;
            vis.setTo(cv::Scalar(0, 0, 255), a1 & ~b1);
            vis.setTo(cv::Scalar(0, 255, 0), ~a1 & b1);
            vis.setTo(cv::Scalar(255, 255, 255), a1 & b1);
            cv::Mat bgr;
            cv::cvtColor(cams[size_t(c)].rgb, bgr, cv::COLOR_RGB2BGR);
            cv::Mat row;
            cv::hconcat(bgr, vis, row);
            cv::imwrite(a.dump + "/cam" + std::to_string(c) + "_masks.png", row);
        }
    }

    Backend be(a, *gt);
    struct Variant {
        const char* mask;
        const char* depth;
    };
    const Variant variants[] = {{"mog2", "filtered"}, {"mog2", "sensor"}, {"mog2", "exact"},
                                {"exact", "filtered"}, {"exact", "sensor"}, {"exact", "exact"}};
    std::printf("%-6s %-9s %-7s %9s %9s %8s %7s %7s %6s\n", "mask", "depth", "expand", "ours", "ibl", "ours/ibl",
                "points", "expand", "px");
    for (const Variant& v : variants) {
        const bool exact_mask = std::string(v.mask) == "exact";
        std::array<const cv::Mat*, 4> masks, depths;
        for (int c = 0; c < 4; ++c) {
            const CamAtEval& m = cams[size_t(c)];
            masks[size_t(c)] = exact_mask ? &m.mask_exact : &m.mask_mog2;
            std::string d = v.depth;
            depths[size_t(c)] = d == "sensor" ? &m.depth_sensor
                                : d == "exact" ? &m.depth_exact
                                : exact_mask   ? &m.depth_filt_exact
                                               : &m.depth_filt_mog2;
        }
        for (bool expand : {true, false}) {
            std::array<rt::Image3, 4> img, iimg;
            Mse r = be.run(cams, masks, depths, expand, a.dump.empty() ? nullptr : &img, a.dump.empty() ? nullptr : &iimg);
            std::printf("%-6s %-9s %-7s %9.5f %9.5f %8.3f %7u %7u %6zu\n", v.mask, v.depth, expand ? "on" : "off",
                        r.ours, r.ibl, r.ours / std::max(r.ibl, 1e-12), r.points, r.expanded, r.pixels);
            for (int k = 0; k < 4; ++k)
                std::printf("    view %d: %4zu px, ours %.4f, ibl %.4f\n", k, r.view_px[size_t(k)], r.view_ours[size_t(k)],
                            r.view_ibl[size_t(k)]);
            auto per = [](double se, size_t n) { return n ? se / double(n) : 0.0; };
            std::printf("    ray finds omega_i: %zu px, MSE ours %.4f ibl %.4f | finds nothing: %zu px, ours %.4f ibl %.4f\n",
                        r.hit_px, per(r.hit_ours, r.hit_px), per(r.hit_ibl, r.hit_px), r.miss_px,
                        per(r.miss_ours, r.miss_px), per(r.miss_ibl, r.miss_px));
            std::printf("    whole object: ours %.5f ibl %.5f (%.3f)\n", r.whole_ours, r.whole_ibl,
                        r.whole_ours / std::max(r.whole_ibl, 1e-12));
            std::fflush(stdout);
            if (!a.dump.empty()) {
                std::vector<std::vector<cv::Mat>> rows;
                for (int k = 0; k < 4; ++k)
                    rows.push_back({Backend::to_mat(img[size_t(k)]), Backend::to_mat(iimg[size_t(k)]),
                                    gt->radiance[size_t(k)], gt->region[size_t(k)]});
                cv::imwrite(a.dump + "/ours_" + v.mask + "_" + v.depth + (expand ? "_exp" : "_noexp") + ".png",
                            eval::view_sheet(rows));
            }
        }
    }
    return 0;
}
