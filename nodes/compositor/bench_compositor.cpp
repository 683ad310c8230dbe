// bench_compositor: CPU time of one compose() of the default exhibit's four 512x512 views into the
// 1536x1536 cross canvas (the compositor's tone_map_layout step, background cleared once as the
// node does), against the kernels it is measured beside in the same run: the per-pixel reference
// (tests/compose_reference.hpp), the previous band kernel (tests/compose_previous.hpp: sRGB bytes
// written one by one behind a bounds check per pixel), the current one with its tone-map rows on
// SSE2 only, and a memcpy of the views' 12.6 MB (what reading them out of the ring slot cost).
// Two sets of views: arg "/full" every pixel non-zero (random HDR radiance), arg "/object" the
// tracer's case, the object covering an ellipse of 20 % of each view and every other pixel 0,
// where the current kernel tone-maps only each row's non-zero span and `whole_rows`
// (tests/compose_whole_rows.hpp, the kernel it replaced) every pixel; `now_canvas_spans` is the
// current kernel as the node calls it, with the canvas's CanvasSpans of the previous frame (the
// same views), so that it writes only each row's span.
// Exits 1 before timing anything when any two canvases differ in a byte.
//
//   build/bin/bench_compositor [--benchmark_repetitions=6]

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "nodes/compositor/display_kernels.hpp"
#include "nodes/compositor/tests/compose_previous.hpp"
#include "nodes/compositor/tests/compose_reference.hpp"
#include "nodes/compositor/tests/compose_whole_rows.hpp"

namespace {

using namespace holo::compositor;

constexpr int kSize = 512;

struct Scene {
    std::vector<std::vector<glm::vec3>> views;
    const glm::vec3* ptrs[4];
    Layout layout = cross_layout(kSize, kSize);
    size_t stride = size_t(layout.width) * 4;
    explicit Scene(bool object) {
        // HDR radiance as the tracer writes it: mostly 0..1.5, some highlights, a few negatives;
        // with `object`, only inside an ellipse of 0.2 x 0.32 of the view's size (the rest 0).
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(-0.05f, 1.5f);
        views.assign(4, std::vector<glm::vec3>(size_t(kSize) * kSize));
        for (auto& v : views)
            for (int y = 0; y < kSize; ++y)
                for (int x = 0; x < kSize; ++x) {
                    const float ex = (float(x) + 0.5f - 0.5f * kSize) / (0.2f * kSize);
                    const float ey = (float(y) + 0.5f - 0.55f * kSize) / (0.32f * kSize);
                    glm::vec3 p = glm::vec3(u(rng), u(rng), u(rng)) * (rng() % 50 == 0 ? 8.0f : 1.0f);
                    v[size_t(y) * kSize + size_t(x)] = (!object || ex * ex + ey * ey <= 1.0f) ? p : glm::vec3(0.0f);
                }
        for (int k = 0; k < 4; ++k) ptrs[k] = views[size_t(k)].data();
    }
    std::vector<uint8_t> canvas() const { return std::vector<uint8_t>(stride * size_t(layout.height)); }
};

const Scene& scene(bool object) {
    static const Scene full(false), obj(true);
    return object ? obj : full;
}

enum Kernel { kReference, kPrevious, kWholeRows, kNowSse2, kNowAvx2, kNowSpans };

void run(Kernel k, const Scene& s, uint8_t* canvas, bool clear, CanvasSpans* spans = nullptr) {
    switch (k) {
        case kNowSpans: compose(s.layout, s.ptrs, 0, 1.0f, ToneOperator::kAces, canvas, s.stride, clear, spans); break;
        case kReference: reference::compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear); break;
        case kPrevious: previous::compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear); break;
        case kWholeRows: whole_rows::compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear); break;
        case kNowSse2: compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear, false); break;
        case kNowAvx2: compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear, true); break;
    }
}

// range(0): the kernel; range(1): 1 = the object scene, 0 = every pixel non-zero.
void BM_Compose(benchmark::State& state) {
    const Kernel k = Kernel(state.range(0));
    const Scene& s = scene(state.range(1) != 0);
    std::vector<uint8_t> canvas = s.canvas();
    CanvasSpans spans;  // kNowSpans: what the previous frame left in this canvas, as the node keeps it
    run(k, s, canvas.data(), true, &spans);  // the node clears the background once per layout
    for (auto _ : state) {
        run(k, s, canvas.data(), false, &spans);
        benchmark::DoNotOptimize(canvas.data());
        benchmark::ClobberMemory();
    }
}

void BM_MemcpyViews(benchmark::State& state) {
    const Scene& s = scene(false);
    std::vector<glm::vec3> copy(s.views[0].size());
    for (auto _ : state) {
        for (int k = 0; k < 4; ++k) std::memcpy(copy.data(), s.ptrs[k], copy.size() * sizeof(glm::vec3));
        benchmark::DoNotOptimize(copy.data());
        benchmark::ClobberMemory();
    }
}

BENCHMARK(BM_Compose)->Name("compose/per_pixel_reference/full")->Args({kReference, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/previous_band_kernel/full")->Args({kPrevious, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/whole_rows/full")->Args({kWholeRows, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now_sse2_rows/full")->Args({kNowSse2, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now/full")->Args({kNowAvx2, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/whole_rows/object")->Args({kWholeRows, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now_sse2_rows/object")->Args({kNowSse2, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now/object")->Args({kNowAvx2, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now_canvas_spans/object")->Args({kNowSpans, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now_canvas_spans/full")->Args({kNowSpans, 0})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemcpyViews)->Name("memcpy_four_views_12.6MB")->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
    for (bool object : {false, true}) {
        const Scene& s = scene(object);
        std::vector<uint8_t> want = s.canvas();
        run(kReference, s, want.data(), true);
        for (Kernel k : {kPrevious, kWholeRows, kNowSse2, kNowAvx2, kNowSpans}) {
            std::vector<uint8_t> got = s.canvas();
            CanvasSpans spans;
            run(k, s, got.data(), true, &spans);
            run(k, s, got.data(), false, &spans);  // kNowSpans: the second frame skips the unchanged pixels
            if (got != want) {
                std::fprintf(stderr, "bench_compositor: kernel %d's canvas differs from the reference (%s views)\n",
                             int(k), object ? "object" : "full");
                return 1;
            }
        }
    }
    std::printf("the six kernels' canvases are equal byte for byte, on both sets of views\n");
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
