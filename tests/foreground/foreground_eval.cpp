// bench_foreground_eval: the Table 2 reproduction (paper Section 4.1.3). Runs synthetic
// sequences with known ground truth through background_subtractor's kernel and then through
// temporal_depth_filter's kernel with every method, and prints per method:
//   MSE'   Eq. 2: mean over adjacent frame pairs of the mean squared depth difference (cm^2) over
//          the pixels that have a filtered depth in both frames
//   RMSE   against the ground-truth depth (cm) over the pixels with a filtered depth that are
//          truly the figure, and the share of them within 1 / 2 / 5 cm
//   fill   share of the figure's true pixels that have a filtered depth
// The first --skip live frames are not scored (the pull-push filter spends C = 30 gathering its
// distributions, TAA and the realsense filter fill their history).
//
//   bench_foreground_eval [--width 640] [--height 360] [--frames 150] [--skip 40] [--threads 2]
//                         [--sequences still,moving] [--seed 1]
//                         [--exhibit configs/exhibits/X.yaml --camera 0 --start 0]
// With --exhibit the sequence is frames start .. start+frames-1 of that exhibit's camera, rendered
// by shared/synth with its ZED2-like sensor model (shared/synth/sensor_model.hpp), after 10 background frames; the
// figure's true mask is where the true depth is more than 2 cm nearer than the static room's.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "nodes/background_subtractor/mask_kernel.hpp"
#include "nodes/temporal_depth_filter/depth_filter.hpp"
#include "tests/foreground/synthetic_sequence.hpp"

#ifdef HOLO_HAVE_SYNTH
#include "shared/core/strings.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/synthetic_camera.hpp"
#endif

namespace {

using holo::tdf::Method;

struct Scores {
    double mse_sum = 0;  // sum over pairs of the pair's mean squared difference (cm^2)
    int pairs = 0;
    double sq_err = 0;
    uint64_t scored = 0, within1 = 0, within2 = 0, within5 = 0;
    uint64_t filled = 0, truth = 0;
    double sq_measured = 0, sq_holes = 0;  // split by whether the raw depth was valid there
    uint64_t n_measured = 0, n_holes = 0;
    double mse() const { return pairs ? mse_sum / pairs : 0.0; }
    double rmse() const { return scored ? std::sqrt(sq_err / double(scored)) : 0.0; }
    double share(uint64_t n) const { return scored ? double(n) / double(scored) : 0.0; }
    double fill() const { return truth ? double(filled) / double(truth) : 0.0; }
    double rmse_measured() const { return n_measured ? std::sqrt(sq_measured / double(n_measured)) : 0.0; }
    double rmse_holes() const { return n_holes ? std::sqrt(sq_holes / double(n_holes)) : 0.0; }
};

// Mean squared difference (cm^2) between two depth maps over the pixels valid in both.
bool pair_mse(const cv::Mat& a, const cv::Mat& b, double* mse) {
    double sum = 0;
    uint64_t n = 0;
    for (int v = 0; v < a.rows; ++v) {
        const float* pa = a.ptr<float>(v);
        const float* pb = b.ptr<float>(v);
        for (int u = 0; u < a.cols; ++u) {
            if (pa[u] > 0.0f && pb[u] > 0.0f) {
                const double d = (double(pa[u]) - double(pb[u])) * 100.0;
                sum += d * d;
                ++n;
            }
        }
    }
    if (n == 0) return false;
    *mse = sum / double(n);
    return true;
}

void score_frame(const cv::Mat& out, const cv::Mat& prev_out, const holo::fgeval::Frame& f,
                 Scores& s) {
    double m;
    if (!prev_out.empty() && pair_mse(out, prev_out, &m)) {
        s.mse_sum += m;
        ++s.pairs;
    }
    for (int v = 0; v < out.rows; ++v) {
        const float* o = out.ptr<float>(v);
        const float* g = f.gt_depth.ptr<float>(v);
        const uint8_t* gm = f.gt_mask.ptr<uint8_t>(v);
        const float* raw = f.depth.ptr<float>(v);
        for (int u = 0; u < out.cols; ++u) {
            if (gm[u] == 0) continue;
            ++s.truth;
            if (o[u] <= 0.0f) continue;
            ++s.filled;
            const double e = std::fabs(double(o[u]) - double(g[u])) * 100.0;
            s.sq_err += e * e;
            ++s.scored;
            if (raw[u] > 0.0f) {
                s.sq_measured += e * e;
                ++s.n_measured;
            } else {
                s.sq_holes += e * e;
                ++s.n_holes;
            }
            s.within1 += e <= 1.0;
            s.within2 += e <= 2.0;
            s.within5 += e <= 5.0;
        }
    }
}

struct Source {
    std::string name, description;
    int background_frames = 0;
    int count = 0;
    std::function<holo::fgeval::Frame(int)> frame;
};

}  // namespace

int main(int argc, char** argv) {
    holo::fgeval::SequenceParams base;
    int skip = 40, threads = 2;
    bool only_ours = false, per_frame = false;
    std::string exhibit;
    int camera = 0, start = 0;
    holo::tdf::DepthFilterParams tuned;  // pull-push settings under study (defaults = the node's)
    std::string sequences = "still,moving";
    for (int i = 1; i < argc; ++i) {
        auto next = [&](const char* name) -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", name);
                std::exit(2);
            }
            return argv[++i];
        };
        if (!std::strcmp(argv[i], "--width")) base.width = std::atoi(next("--width"));
        else if (!std::strcmp(argv[i], "--height")) base.height = std::atoi(next("--height"));
        else if (!std::strcmp(argv[i], "--frames")) base.frames = std::atoi(next("--frames"));
        else if (!std::strcmp(argv[i], "--skip")) skip = std::atoi(next("--skip"));
        else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(next("--threads"));
        else if (!std::strcmp(argv[i], "--seed")) base.seed = std::strtoull(next("--seed"), nullptr, 10);
        else if (!std::strcmp(argv[i], "--sequences")) sequences = next("--sequences");
        else if (!std::strcmp(argv[i], "--recursive")) tuned.pull_push.recursive = std::atoi(next("--recursive")) != 0;
        else if (!std::strcmp(argv[i], "--push")) tuned.pull_push.push_mode = std::strcmp(next("--push"), "blend") ? holo::tdf::PushMode::kFill : holo::tdf::PushMode::kBlend;
        else if (!std::strcmp(argv[i], "--tolerance")) tuned.pull_push.confidence_tolerance = float(std::atof(next("--tolerance")));
        else if (!std::strcmp(argv[i], "--levels")) tuned.pull_push.levels = std::atoi(next("--levels"));
        else if (!std::strcmp(argv[i], "--max-weight")) tuned.pull_push.max_precursor_weight = float(std::atof(next("--max-weight")));
        else if (!std::strcmp(argv[i], "--only-ours")) only_ours = std::atoi(next("--only-ours")) != 0;
        else if (!std::strcmp(argv[i], "--hole-from-precursor")) tuned.pull_push.hole_from_precursor = std::atoi(next("--hole-from-precursor")) != 0;
        else if (!std::strcmp(argv[i], "--flow-scale")) tuned.flow_scale = float(std::atof(next("--flow-scale")));
        else if (!std::strcmp(argv[i], "--flow-preset")) tuned.flow_preset = std::atoi(next("--flow-preset"));
        else if (!std::strcmp(argv[i], "--exhibit")) exhibit = next("--exhibit");
        else if (!std::strcmp(argv[i], "--camera")) camera = std::atoi(next("--camera"));
        else if (!std::strcmp(argv[i], "--start")) start = std::atoi(next("--start"));
        else if (!std::strcmp(argv[i], "--warmup-fill")) tuned.pull_push.warmup_fill_only = std::atoi(next("--warmup-fill")) != 0;
        else if (!std::strcmp(argv[i], "--max-jump")) tuned.pull_push.max_depth_jump_m = float(std::atof(next("--max-jump")));
        else if (!std::strcmp(argv[i], "--keep-within")) tuned.pull_push.push_keep_within_m = float(std::atof(next("--keep-within")));
        else if (!std::strcmp(argv[i], "--per-frame")) per_frame = std::atoi(next("--per-frame")) != 0;
        else if (!std::strcmp(argv[i], "--warmup")) tuned.pull_push.warmup_frames = std::atoi(next("--warmup"));
        else {
            std::fprintf(stderr,
                         "usage: %s [--width W] [--height H] [--frames N] [--skip N] [--threads N] "
                         "[--sequences still,moving] [--seed S]\n",
                         argv[0]);
            return 2;
        }
    }
    cv::setNumThreads(threads);
    const std::vector<Method> methods = {Method::kPullPush, Method::kNone, Method::kMedian,
                                         Method::kTaa, Method::kRealsenseTemporal};
    const char* paper_name[] = {"FPCG_ours", "FPC_ori", "FPCG_mf", "FPCG_taa", "-"};
    const holo::tdf::PullPushParams& pp = tuned.pull_push;
    std::printf("%dx%d, %d live frames per sequence (first %d not scored), seed %llu; pull_push: "
                "levels %d, C %d, push %s, recursive %d, hole_from_precursor %d, "
                "max_precursor_weight %.2f, tolerance %.2f, max_depth_jump %.3f m, push_keep_within %.3f m, warmup_fill_only %d; DIS preset %d at scale %.2f\n\n",
                base.width, base.height, base.frames, skip, (unsigned long long)base.seed, pp.levels,
                pp.warmup_frames, pp.push_mode == holo::tdf::PushMode::kBlend ? "blend" : "fill",
                int(pp.recursive), int(pp.hole_from_precursor), double(pp.max_precursor_weight),
                double(pp.confidence_tolerance), double(pp.max_depth_jump_m), double(pp.push_keep_within_m), int(pp.warmup_fill_only), tuned.flow_preset, double(tuned.flow_scale));
    std::vector<Source> sources;
#ifdef HOLO_HAVE_SYNTH
    holo::scene::Exhibit ex;
    std::unique_ptr<holo::synth::SyntheticCamera> cam;
    cv::Mat room_gt;
    if (!exhibit.empty()) {
        auto loaded = holo::scene::load_exhibit(exhibit);
        if (!loaded) {
            std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
            return 1;
        }
        ex = std::move(loaded).value();
        auto created = holo::synth::SyntheticCamera::create(ex, camera, threads);
        if (!created) {
            std::fprintf(stderr, "%s\n", created.error().message.c_str());
            return 1;
        }
        cam = std::move(created).value();
        holo::synth::CameraFrame bg;
        cam->render_background(bg, 0);
        room_gt = bg.gt_depth.clone();
        Source src;
        src.name = ex.name + "/cam" + std::to_string(camera);
        src.description = "exhibit " + exhibit + ", frames " + std::to_string(start) + ".." +
                          std::to_string(start + base.frames - 1);
        src.background_frames = 10;
        src.count = src.background_frames + base.frames;
        const int nb = src.background_frames;
        src.frame = [&, nb](int k) {
            holo::synth::CameraFrame cf;
            holo::fgeval::Frame f;
            f.seq = uint64_t(k);
            f.background = k < nb;
            if (f.background) {
                cam->render_background(cf, uint64_t(k));
            } else {
                cam->render(uint64_t(start + k - nb), cf);
            }
            f.color = cf.rgb8;
            f.depth = cf.depth;
            f.gt_depth = cf.gt_depth;
            f.gt_mask = (cf.gt_depth > 0.0f) & ((room_gt <= 0.0f) | (cf.gt_depth < room_gt - 0.02f));
            if (f.background) f.gt_mask.setTo(0);
            return f;
        };
        sources.push_back(std::move(src));
    }
#else
    if (!exhibit.empty()) {
        std::fprintf(stderr, "--exhibit needs the shared/synth unit in the build\n");
        return 2;
    }
#endif
    std::vector<std::unique_ptr<holo::fgeval::SyntheticSequence>> synthetic;
    for (const std::string& name : exhibit.empty() ? holo::strings::split(sequences) : std::vector<std::string>{}) {
        holo::fgeval::SequenceParams p = base;
        if (name == "still") p.motion = holo::fgeval::Motion::kStill;
        else if (name == "moving") p.motion = holo::fgeval::Motion::kMoving;
        else {
            std::fprintf(stderr, "unknown sequence '%s' (still, moving)\n", name.c_str());
            return 2;
        }
        synthetic.push_back(std::make_unique<holo::fgeval::SyntheticSequence>(p));
        holo::fgeval::SyntheticSequence* sq = synthetic.back().get();
        Source src;
        src.name = name;
        src.description = p.motion == holo::fgeval::Motion::kStill ? "figure holds still"
                                                                   : "figure moves ~0.4 m/s";
        src.background_frames = p.background_frames;
        src.count = sq->frame_count();
        src.frame = [sq](int k) { return sq->frame(k); };
        sources.push_back(std::move(src));
    }
    for (const Source& source : sources) {
        holo::bgs::BackgroundSubtractor subtractor;
        std::vector<holo::tdf::DepthFilter> filters;
        for (Method m : methods) {
            holo::tdf::DepthFilterParams fp = tuned;
            fp.method = m;
            filters.emplace_back(fp);
        }
        std::vector<Scores> scores(methods.size());
        std::vector<cv::Mat> prev(methods.size());
        Scores gt_scores;
        cv::Mat prev_gt;
        double iou_sum = 0;
        int iou_n = 0;
        cv::Mat mask;
        for (int k = 0; k < source.count; ++k) {
            holo::fgeval::Frame f = source.frame(k);
            subtractor.process(f.color, f.depth, f.seq, f.background ? 1u : 0u, mask);
            const bool scored = !f.background && k - source.background_frames >= skip;
            if (scored) {
                const double inter = cv::countNonZero(mask & f.gt_mask);
                const double uni = cv::countNonZero(mask | f.gt_mask);
                iou_sum += uni > 0 ? inter / uni : 1.0;
                ++iou_n;
                cv::Mat gt_fg = cv::Mat::zeros(f.gt_depth.size(), CV_32F);
                f.gt_depth.copyTo(gt_fg, f.gt_mask);
                score_frame(gt_fg, prev_gt, f, gt_scores);
                prev_gt = gt_fg;
            }
            for (size_t i = 0; i < (only_ours ? 1 : methods.size()); ++i) {  // ours is methods[0]
                auto out = filters[i].process(f.color, f.depth, mask, f.seq, 0);
                if (scored) {
                    if (per_frame && i == 0) {
                        // Diagnostics: this frame's error of ours, split measured / hole, the
                        // raw depth's, and the figure's mean true depth.
                        Scores one;
                        score_frame(out.depth, cv::Mat(), f, one);
                        Scores raw;
                        cv::Mat raw_fg = cv::Mat::zeros(f.depth.size(), CV_32F);
                        f.depth.copyTo(raw_fg, mask);
                        score_frame(raw_fg, cv::Mat(), f, raw);
                        std::printf("frame %3d: gt mean %.3f m, ours RMSE %.2f (measured %.2f / hole %.2f) cm, raw %.2f cm, fill %.1f%%\n",
                                    k - source.background_frames, cv::mean(f.gt_depth, f.gt_mask)[0],
                                    one.rmse(), one.rmse_measured(), one.rmse_holes(), raw.rmse(),
                                    100 * one.fill());
                    }
                    score_frame(out.depth, prev[i], f, scores[i]);
                    prev[i] = out.depth;
                }
            }
        }
        std::printf("### sequence `%s` (%s; mask IoU vs truth %.3f)\n\n", source.name.c_str(),
                    source.description.c_str(), iou_n ? iou_sum / iou_n : 0.0);
        std::printf("| method | paper | MSE' (cm^2) | MSE' / ours | RMSE (cm) | RMSE measured / hole px | <=1 cm | <=2 cm | <=5 cm | fill |\n");
        std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        const double ours = scores[0].mse();
        for (size_t i = 0; i < (only_ours ? 1 : methods.size()); ++i) {
            const Scores& s = scores[i];
            std::printf("| %s | %s | %.3f | %.1fx | %.2f | %.2f / %.2f | %.1f%% | %.1f%% | %.1f%% | %.1f%% |\n",
                        std::string(holo::tdf::method_name(methods[i])).c_str(), paper_name[i],
                        s.mse(), ours > 0 ? s.mse() / ours : 0.0, s.rmse(), s.rmse_measured(),
                        s.rmse_holes(), 100 * s.share(s.within1),
                        100 * s.share(s.within2), 100 * s.share(s.within5), 100 * s.fill());
        }
        std::printf("| ground truth | - | %.3f | - | 0 | 0 / 0 | 100%% | 100%% | 100%% | 100%% |\n\n",
                    gt_scores.mse());
    }
    return 0;
}
