// bench_pull_push: one camera's pull-push filter (default parameters) on the walking figure of the
// tests (640x360, tests/moving_figure.hpp), after its warm-up, as the node runs it: the output
// depth and confidence land in the planes of an output slot. `now` is PullPushFilter::process_into
// writing into the slot's planes; `previous` is the filter of tests/pull_push_previous.* (its own
// output planes, copied into the slot as the node did, the depth copied, resolved and sanitised
// in three passes, frame i-1's colour and depth kept whole); `whole_layers_reference` the current
// filter with every layer in full through cv::parallel_for_. The flow rows time
// FlowEstimator::compute (DIS ultrafast at half size, the node's default) against the same steps
// with the flow scaled after the upsampling. CPU time counts both threads.
//
//   build/bin/bench_pull_push [--benchmark_repetitions=5]

#include <benchmark/benchmark.h>

#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "nodes/temporal_depth_filter/depth_filter.hpp"
#include "nodes/temporal_depth_filter/pull_push_filter.hpp"
#include "nodes/temporal_depth_filter/tests/moving_figure.hpp"
#include "nodes/temporal_depth_filter/tests/pull_push_previous.hpp"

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

// The two float planes of an output slot.
struct Slot {
    cv::Mat depth = cv::Mat(360, 640, CV_32F), confidence = cv::Mat(360, 640, CV_32F);
};

template <typename Filter>
size_t warm_up(Filter& filter, int warmup_frames) {
    cv::Mat depth, confidence;
    size_t i = 0;
    for (; i <= size_t(warmup_frames) + 1; ++i)  // frame 0 and the warm-up, untimed
        filter.process(frames()[i].color, frames()[i].depth, frames()[i].mask, i ? frames()[i].flow : cv::Mat(),
                       depth, confidence);
    return i;
}

void BM_PullPushNow(benchmark::State& state) {
    PullPushParams p;
    p.whole_layers = state.range(0) != 0;
    PullPushFilter filter(p);
    size_t i = warm_up(filter, p.warmup_frames);
    Slot slot;
    for (auto _ : state) {
        const testing::FigureFrame& f = frames()[i % frames().size()];
        filter.process_into(f.color, f.depth, f.mask, f.flow, slot.depth, slot.confidence);
        benchmark::DoNotOptimize(slot.depth.data);
        ++i;
    }
    state.counters["layer1_ms"] = filter.last_times().layer1_ms;
    state.counters["pull_ms"] = filter.last_times().pull_ms;
    state.counters["push_ms"] = filter.last_times().push_ms;
}

void BM_PullPushPrevious(benchmark::State& state) {
    holo::tdf_previous::PullPushParams p;
    holo::tdf_previous::PullPushFilter filter(p);
    size_t i = warm_up(filter, p.warmup_frames);
    Slot slot;
    for (auto _ : state) {
        const testing::FigureFrame& f = frames()[i % frames().size()];
        cv::Mat d, c;  // as the node: a fresh Output per frame, its planes copied into the slot
        filter.process(f.color, f.depth, f.mask, f.flow, d, c);
        d.copyTo(slot.depth);
        c.copyTo(slot.confidence);
        benchmark::DoNotOptimize(slot.depth.data);
        ++i;
    }
    state.counters["layer1_ms"] = filter.last_times().layer1_ms;
    state.counters["pull_ms"] = filter.last_times().pull_ms;
    state.counters["push_ms"] = filter.last_times().push_ms;
}

// The flow as FlowEstimator computed it with the scaling after the upsampling.
void BM_FlowPrevious(benchmark::State& state) {
    cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST);
    cv::Mat full_gray, gray, prev_gray, small_flow, flow;
    size_t i = 0;
    for (auto _ : state) {
        const cv::Mat& color = frames()[i % frames().size()].color;
        cv::cvtColor(color, full_gray, cv::COLOR_RGB2GRAY);
        cv::resize(full_gray, gray, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
        if (!prev_gray.empty()) {
            dis->calc(gray, prev_gray, small_flow);
            cv::resize(small_flow, flow, color.size(), 0, 0, cv::INTER_LINEAR);
            flow *= 2.0;
        }
        std::swap(prev_gray, gray);
        benchmark::DoNotOptimize(flow.data);
        ++i;
    }
}

void BM_FlowNow(benchmark::State& state) {
    FlowEstimator est(cv::DISOpticalFlow::PRESET_ULTRAFAST, 0.5f);
    cv::Mat flow;
    size_t i = 0;
    for (auto _ : state) {
        est.compute(frames()[i % frames().size()].color, flow);
        benchmark::DoNotOptimize(flow.data);
        ++i;
    }
}

BENCHMARK(BM_PullPushNow)->Name("pull_push/whole_layers_reference")->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_PullPushPrevious)->Name("pull_push/previous")->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_PullPushNow)->Name("pull_push/now")->Arg(0)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_FlowPrevious)->Name("flow/previous")->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_FlowNow)->Name("flow/now")->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
