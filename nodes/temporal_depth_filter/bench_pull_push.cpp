// bench_pull_push: one camera's pull-push filter (PullPushFilter::process, default parameters)
// on the walking figure of the tests (640x360, tests/moving_figure.hpp), after its warm-up, the
// pull and push over the mask's box and its ancestors against every layer in full through
// cv::parallel_for_ (whole_layers, the reference) in the same run, and the output planes reused
// (the caller lets go of them, as the node does) against new ones every frame. CPU time counts
// both threads.
//
//   build/bin/bench_pull_push [--benchmark_repetitions=5]

#include <benchmark/benchmark.h>

#include <vector>

#include "nodes/temporal_depth_filter/pull_push_filter.hpp"
#include "nodes/temporal_depth_filter/tests/moving_figure.hpp"

namespace {

using namespace holo::tdf;

const std::vector<testing::FigureFrame>& frames() {
    static const auto f = [] {
        std::vector<testing::FigureFrame> v;
        for (int i = 0; i < 60; ++i) v.push_back(testing::figure_frame(i));
        return v;
    }();
    return f;
}

void BM_PullPush(benchmark::State& state) {
    PullPushParams p;
    p.whole_layers = state.range(0) != 0;
    PullPushFilter filter(p);
    cv::Mat depth, confidence;
    size_t i = 0;
    for (; i <= size_t(p.warmup_frames) + 1; ++i)  // frame 0 and the warm-up, untimed
        filter.process(frames()[i].color, frames()[i].depth, frames()[i].mask, i ? frames()[i].flow : cv::Mat(),
                       depth, confidence);
    const bool keep_last = state.range(1) != 0;
    cv::Mat kept_depth, kept_confidence;
    for (auto _ : state) {
        const testing::FigureFrame& f = frames()[i % frames().size()];
        // As the node: the output planes of a fresh Output per frame. keep_last holds on to the
        // previous frame's planes, so every frame gets newly allocated ones (what every frame
        // did before the filter reused its output planes).
        cv::Mat d, c;
        filter.process(f.color, f.depth, f.mask, f.flow, d, c);
        benchmark::DoNotOptimize(d.data);
        if (keep_last) {
            kept_depth = d;
            kept_confidence = c;
        }
        ++i;
    }
    state.counters["layer1_ms"] = filter.last_times().layer1_ms;
    state.counters["pull_ms"] = filter.last_times().pull_ms;
    state.counters["push_ms"] = filter.last_times().push_ms;
}

// Args: whole_layers, keep_last.
BENCHMARK(BM_PullPush)->Name("pull_push/whole_layers_reference")->Args({1, 1})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_PullPush)->Name("pull_push/mask_box_new_planes")->Args({0, 1})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_PullPush)->Name("pull_push/mask_box")->Args({0, 0})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
