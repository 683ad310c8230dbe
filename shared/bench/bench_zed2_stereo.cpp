// Stereo accuracy and speed on image pairs with ground truth, and the throughput of the whole
// ZED2 backend (YUYV side-by-side -> RGBD frame) on a fake source.
//
//   bench_zed2_stereo eval LEFT RIGHT GT [--gt-scale S] [--runs N] [--name NAME]
//       For sgbm and bm at scales 1, 1/2, 1/4: bad-pixel rates at the GT's full resolution
//       (disparity upsampled by nearest neighbour and multiplied by 1/scale) and median time.
//       Baseline in the same run: cv::blur 5x5 over the full-resolution grey image.
//   bench_zed2_stereo pipeline LEFT RIGHT [--runs N]
//       Zed2Backend on a FakeStereoSource at HD (2 x 1280 x 720 YUYV), per matcher and scale.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/zed2/fake_source.hpp"
#include "shared/zed2/stereo.hpp"
#include "shared/zed2/stereo_eval.hpp"
#include "shared/zed2/zed2_backend.hpp"

using namespace holo::zed2;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

template <typename F>
double median_ms(int runs, F&& f) {
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
        auto t0 = Clock::now();
        f();
        t.push_back(ms_since(t0));
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

const char* arg(int argc, char** argv, const char* name, const char* def) {
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == name) return argv[i + 1];
    return def;
}

int eval(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: %s eval LEFT RIGHT GT [--gt-scale S] [--runs N] [--name NAME]\n", argv[0]);
        return 2;
    }
    const double gt_scale = std::atof(arg(argc, argv, "--gt-scale", "1"));
    const int runs = std::atoi(arg(argc, argv, "--runs", "5"));
    const std::string name = arg(argc, argv, "--name", argv[2]);
    cv::Mat l = cv::imread(argv[2], cv::IMREAD_GRAYSCALE), r = cv::imread(argv[3], cv::IMREAD_GRAYSCALE);
    auto gt = load_ground_truth(argv[4], gt_scale);
    if (l.empty() || r.empty() || !gt) {
        std::fprintf(stderr, "cannot read inputs%s\n", gt ? "" : (": " + gt.error().message).c_str());
        return 1;
    }
    double max_gt = 0;
    cv::minMaxLoc(*gt, nullptr, &max_gt);
    cv::Mat blurred;
    const double blur_ms = median_ms(runs, [&] { cv::blur(l, blurred, cv::Size(5, 5)); });
    fmt::print("{}: {}x{}, GT max disparity {:.1f} px, {} runs; baseline cv::blur 5x5 full-res grey {:.2f} ms\n",
               name, l.cols, l.rows, max_gt, runs, blur_ms);
    fmt::print("| matcher | scale | input | num_disp | bad>1px | bad>2px | bad>4px | MAE px | density | ms (median) |\n");
    fmt::print("|---|---|---|---|---|---|---|---|---|---|\n");
    for (Matcher m : {Matcher::kSgbm, Matcher::kBm}) {
        for (double scale : {1.0, 0.5, 0.25}) {
            cv::Mat ls, rs;
            if (scale == 1.0) {
                ls = l;
                rs = r;
            } else {
                cv::resize(l, ls, cv::Size(), scale, scale, cv::INTER_AREA);
                cv::resize(r, rs, cv::Size(), scale, scale, cv::INTER_AREA);
            }
            MatcherParams p;
            p.matcher = m;
            p.num_disparities = std::max(16, static_cast<int>(std::ceil(max_gt * scale * 1.1 / 16.0)) * 16);
            p.block_size = m == Matcher::kBm ? (scale < 0.5 ? 7 : 9) : 5;
            auto est = DisparityEstimator::create(p);
            if (!est) {
                std::fprintf(stderr, "%s\n", est.error().message.c_str());
                return 1;
            }
            cv::Mat disp;
            const double ms = median_ms(runs, [&] { est->compute(ls, rs, disp); });
            cv::Mat full;
            cv::resize(disp, full, gt->size(), 0, 0, cv::INTER_NEAREST);
            full *= 1.0 / scale;
            const auto s = score_disparity(full, *gt, static_cast<int>(p.num_disparities / scale));
            fmt::print("| {} | {} | {}x{} | {} | {:.1f}% | {:.1f}% | {:.1f}% | {:.2f} | {:.1f}% | {:.1f} |\n",
                       m == Matcher::kSgbm ? "sgbm" : "bm", scale, ls.cols, ls.rows, p.num_disparities,
                       100 * s.bad1, 100 * s.bad2, 100 * s.bad4, s.mean_abs, 100 * s.density, ms);
        }
    }
    return 0;
}

int pipeline(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: %s pipeline LEFT RIGHT [--runs N]\n", argv[0]);
        return 2;
    }
    const int runs = std::atoi(arg(argc, argv, "--runs", "20"));
    cv::Mat l = cv::imread(argv[2]), r = cv::imread(argv[3]);
    if (l.empty() || r.empty()) return 1;
    cv::resize(l, l, cv::Size(1280, 720), 0, 0, cv::INTER_AREA);
    cv::resize(r, r, cv::Size(1280, 720), 0, 0, cv::INTER_AREA);
    const StereoCalibration c = ideal_calibration(Resolution::kHD, 1280, 720, 533.0, 0.12);
    cv::Mat yuyv;
    {
        cv::Mat sbs;
        cv::hconcat(l, r, sbs);
        bgr_to_yuyv(sbs, yuyv);
    }
    cv::Mat bgr;
    const double cvt_ms = median_ms(runs, [&] { yuyv_to_bgr(yuyv, bgr); });
    fmt::print("HD side-by-side 2560x720 YUYV, {} frames per row; baseline cv::cvtColor YUYV->BGR {:.2f} ms\n",
               runs, cvt_ms);
    fmt::print("| matcher | depth_scale | output | num_disp | ms/frame (median) | frames/s |\n|---|---|---|---|---|---|\n");
    for (Matcher m : {Matcher::kSgbm, Matcher::kBm}) {
        for (double scale : {0.5, 0.25}) {
            Zed2BackendConfig cfg;
            cfg.depth_scale = scale;
            cfg.fps = 60;
            cfg.matcher.matcher = m;
            cfg.matcher.num_disparities = scale >= 0.5 ? 64 : 32;
            cfg.matcher.block_size = m == Matcher::kBm ? 9 : 5;
            std::vector<std::pair<cv::Mat, cv::Mat>> pairs{{l, r}};
            Zed2Backend b(cfg, c, [pairs] {
                return holo::Result<std::unique_ptr<StereoFrameSource>>(
                    std::unique_ptr<StereoFrameSource>(std::make_unique<FakeStereoSource>(pairs)));
            });
            if (auto o = b.open(); !o) {
                std::fprintf(stderr, "%s\n", o.error().message.c_str());
                return 1;
            }
            std::vector<std::byte> slot(b.frame_bytes());
            const double ms = median_ms(runs, [&] { (void)b.grab(slot, std::chrono::milliseconds(10)); });
            fmt::print("| {} | {} | {}x{} | {} | {:.1f} | {:.1f} |\n", m == Matcher::kSgbm ? "sgbm" : "bm",
                       scale, b.camera_info().width, b.camera_info().height, cfg.matcher.num_disparities,
                       ms, 1000.0 / ms);
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::string(argv[1]) == "eval") return eval(argc, argv);
    if (argc >= 2 && std::string(argv[1]) == "pipeline") return pipeline(argc, argv);
    std::fprintf(stderr, "usage: %s eval|pipeline ...\n", argv[0]);
    return 2;
}
