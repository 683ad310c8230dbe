// bench_foreground: per-frame wall times of the foreground stage's kernels, per step, at
// 640x360 and 1280x720, with 1 and 2 OpenCV threads (cv::setNumThreads), on the synthetic moving
// sequence. Baselines measured in the same run: a memcpy of one RGBD frame and OpenCV's 5x5
// GaussianBlur of its colour image. The budget line: four cameras at 30 fps through both nodes in
// under half of a 2-core machine = at most 1 core-second per 120 frames = 8.33 ms of one core
// per frame.
//
//   bench_foreground [--frames 60] [--sizes 640x360,1280x720] [--threads 1,2]

#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "nodes/background_subtractor/mask_kernel.hpp"
#include "shared/core/strings.hpp"
#include "nodes/temporal_depth_filter/depth_filter.hpp"
#include "tests/foreground/synthetic_sequence.hpp"

namespace {

using holo::tdf::Method;

double now_ms() { return double(cv::getTickCount()) * 1000.0 / cv::getTickFrequency(); }

// CPU time of the whole process (all threads): what a frame costs the machine, and much less
// sensitive than wall time to other processes competing for the cores.
double cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

struct Mean {
    double sum = 0;
    int n = 0;
    void add(double v) { sum += v, ++n; }
    double get() const { return n ? sum / n : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
    int frames = 60;
    std::string sizes = "640x360,1280x720", thread_list = "1,2";
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--sizes")) sizes = argv[i + 1];
        else if (!std::strcmp(argv[i], "--threads")) thread_list = argv[i + 1];
        else {
            std::fprintf(stderr, "usage: %s [--frames N] [--sizes WxH,...] [--threads 1,2]\n", argv[0]);
            return 2;
        }
    }
    const int warmup = holo::tdf::PullPushParams{}.warmup_frames;
    std::printf("mean ms per frame over %d live frames (pull_push: the %d frames after its C = %d "
                "warm-up frames; PDF gather: mean over the warm-up frames)\n\n",
                frames, frames, warmup);
    for (const std::string& size : holo::strings::split(sizes)) {
        holo::fgeval::SequenceParams sp;
        if (std::sscanf(size.c_str(), "%dx%d", &sp.width, &sp.height) != 2) {
            std::fprintf(stderr, "bad size '%s'\n", size.c_str());
            return 2;
        }
        sp.motion = holo::fgeval::Motion::kMoving;
        sp.frames = warmup + 1 + frames;
        holo::fgeval::SyntheticSequence seq(sp);
        std::vector<holo::fgeval::Frame> all;
        for (int k = 0; k < seq.frame_count(); ++k) all.push_back(seq.frame(k));
        for (const std::string& th : holo::strings::split(thread_list)) {
            const int threads = std::atoi(th.c_str());
            cv::setNumThreads(threads);
            std::printf("### %s, %d thread%s\n\n", size.c_str(), threads, threads == 1 ? "" : "s");
            std::printf("| step | wall ms | CPU ms |\n|---|---:|---:|\n");
            // Baselines.
            Mean memcpy_ms, blur_ms, memcpy_cpu, blur_cpu;
            std::vector<uint8_t> dst(all[0].color.total() * 3 + all[0].depth.total() * 4);
            cv::Mat blurred;
            for (int k = 0; k < 30; ++k) {
                const holo::fgeval::Frame& f = all[size_t(sp.background_frames + k)];
                double t0 = now_ms(), c0 = cpu_ms();
                std::memcpy(dst.data(), f.color.data, f.color.total() * 3);
                std::memcpy(dst.data() + f.color.total() * 3, f.depth.data, f.depth.total() * 4);
                memcpy_ms.add(now_ms() - t0);
                memcpy_cpu.add(cpu_ms() - c0);
                t0 = now_ms(), c0 = cpu_ms();
                cv::GaussianBlur(f.color, blurred, cv::Size(5, 5), 0);
                blur_ms.add(now_ms() - t0);
                blur_cpu.add(cpu_ms() - c0);
            }
            std::printf("| baseline: memcpy of one RGBD frame | %.3f | %.3f |\n", memcpy_ms.get(), memcpy_cpu.get());
            std::printf("| baseline: cv::GaussianBlur 5x5 of the colour | %.3f | %.3f |\n", blur_ms.get(), blur_cpu.get());

            // background_subtractor.
            holo::bgs::BackgroundSubtractor bs;
            std::vector<cv::Mat> masks(all.size());
            Mean mog2, depth, morph, blobs, total_bs, cpu_bs;
            for (size_t k = 0; k < all.size(); ++k) {
                const holo::fgeval::Frame& f = all[k];
                const double t0 = now_ms(), c0 = cpu_ms();
                bs.process(f.color, f.depth, f.seq, f.background ? 1u : 0u, masks[k]);
                const double dt = now_ms() - t0, dc = cpu_ms() - c0;
                if (f.background || int(k) < sp.background_frames + warmup + 1) continue;
                const auto& t = bs.masker().last_times();
                mog2.add(t.mog2_ms), depth.add(t.depth_ms), morph.add(t.morph_ms), blobs.add(t.blobs_ms);
                total_bs.add(dt);
                cpu_bs.add(dc);
            }
            std::printf("| background_subtractor: MOG2 apply | %.3f | |\n", mog2.get());
            std::printf("| background_subtractor: depth cue | %.3f | |\n", depth.get());
            std::printf("| background_subtractor: open + close | %.3f | |\n", morph.get());
            std::printf("| background_subtractor: connected components + min blob | %.3f | |\n", blobs.get());
            std::printf("| **background_subtractor total** | **%.3f** | **%.3f** |\n", total_bs.get(), cpu_bs.get());

            // temporal_depth_filter, every method.
            double pull_push_total = 0, pull_push_cpu = 0;
            for (Method m : {Method::kPullPush, Method::kNone, Method::kMedian, Method::kTaa,
                             Method::kRealsenseTemporal}) {
                holo::tdf::DepthFilterParams fp;
                fp.method = m;
                holo::tdf::DepthFilter filter(fp);
                Mean flow, layer1, gather, pull, push, total, cpu;
                for (size_t k = size_t(sp.background_frames); k < all.size(); ++k) {
                    const holo::fgeval::Frame& f = all[k];
                    const double t0 = now_ms(), c0 = cpu_ms();
                    auto out = filter.process(f.color, f.depth, masks[k], f.seq, 0);
                    const double dt = now_ms() - t0, dc = cpu_ms() - c0;
                    const int live = int(k) - sp.background_frames;
                    const auto& t = filter.pull_push().last_times();
                    if (m == Method::kPullPush && live >= 1 && live <= warmup) gather.add(t.pdf_ms);
                    if (live <= warmup) continue;
                    flow.add(out.flow_ms);
                    total.add(dt);
                    cpu.add(dc);
                    if (m == Method::kPullPush) {
                        layer1.add(t.layer1_ms), pull.add(t.pull_ms), push.add(t.push_ms);
                    }
                }
                const std::string name(holo::tdf::method_name(m));
                if (m == Method::kPullPush) {
                    std::printf("| temporal_depth_filter: DIS flow (ultrafast) | %.3f | |\n", flow.get());
                    std::printf("| pull_push: layer 1 (precursor, Eq. 1, CDF lookups, line 17) | %.3f | |\n", layer1.get());
                    std::printf("| pull_push: PDF gather (warm-up frames only) | %.3f | |\n", gather.get());
                    std::printf("| pull_push: pull | %.3f | |\n", pull.get());
                    std::printf("| pull_push: push | %.3f | |\n", push.get());
                    pull_push_total = total.get();
                    pull_push_cpu = cpu.get();
                }
                std::printf("| **temporal_depth_filter total, method %s** | **%.3f** | **%.3f** |\n", name.c_str(),
                            total.get(), cpu.get());
            }
            // README R13: the warm-up frames publish the fill-only push beside the blend state;
            // its cost, against the same frames with the option off (the old reading).
            for (bool fill : {false, true}) {
                holo::tdf::DepthFilterParams fp;
                fp.pull_push.warmup_output_fill = fill;
                holo::tdf::DepthFilter filter(fp);
                Mean push, total;
                for (size_t k = size_t(sp.background_frames); k < all.size(); ++k) {
                    const holo::fgeval::Frame& f = all[k];
                    const double t0 = now_ms();
                    filter.process(f.color, f.depth, masks[k], f.seq, 0);
                    const double dt = now_ms() - t0;
                    const int live = int(k) - sp.background_frames;
                    if (live > warmup) break;
                    push.add(filter.pull_push().last_times().push_ms);
                    total.add(dt);
                }
                std::printf("| pull_push warm-up frames, warmup_output_fill %s: push / total | %.3f / %.3f | |\n",
                            fill ? "on " : "off", push.get(), total.get());
            }
            const double both = total_bs.get() + pull_push_total;
            const double both_cpu = cpu_bs.get() + pull_push_cpu;
            std::printf("| **both nodes, pull_push** | **%.3f** | **%.3f** |\n", both, both_cpu);
            std::printf("\nbudget: 8.33 CPU-ms per frame (4 cameras x 30 fps in half of 2 cores); both nodes "
                        "take %.2f CPU-ms per frame, so 4 x 30 fps needs %.0f%% of the 2 cores (wall %.2f ms "
                        "per frame with %d thread%s).\n\n",
                        both_cpu, 100.0 * both_cpu * 120.0 / 2000.0, both, threads, threads == 1 ? "" : "s");
        }
    }
    return 0;
}
