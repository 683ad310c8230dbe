// bench_compositor: CPU time of one compose() of the default exhibit's four 512x512 views into the
// 1536x1536 cross canvas (the compositor's tone_map_layout step, background cleared once as the
// node does), against the kernels it is measured beside in the same run: the per-pixel reference
// (tests/compose_reference.hpp), the previous band kernel (tests/compose_previous.hpp: sRGB bytes
// written one by one behind a bounds check per pixel), the current one with its tone-map rows on
// SSE2 only, and a memcpy of the views' 12.6 MB (what reading them out of the ring slot cost).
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

namespace {

using namespace holo::compositor;

constexpr int kSize = 512;

struct Scene {
    std::vector<std::vector<glm::vec3>> views;
    const glm::vec3* ptrs[4];
    Layout layout = cross_layout(kSize, kSize);
    size_t stride = size_t(layout.width) * 4;
    Scene() {
        // HDR radiance as the tracer writes it: mostly 0..1.5, some highlights, a few negatives.
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(-0.05f, 1.5f);
        views.assign(4, std::vector<glm::vec3>(size_t(kSize) * kSize));
        for (auto& v : views)
            for (auto& p : v) p = glm::vec3(u(rng), u(rng), u(rng)) * (rng() % 50 == 0 ? 8.0f : 1.0f);
        for (int k = 0; k < 4; ++k) ptrs[k] = views[size_t(k)].data();
    }
    std::vector<uint8_t> canvas() const { return std::vector<uint8_t>(stride * size_t(layout.height)); }
};

const Scene& scene() {
    static const Scene s;
    return s;
}

enum Kernel { kReference, kPrevious, kNowSse2, kNowAvx2 };

void run(Kernel k, uint8_t* canvas, bool clear) {
    const Scene& s = scene();
    switch (k) {
        case kReference: reference::compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear); break;
        case kPrevious: previous::compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear); break;
        case kNowSse2: compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear, false); break;
        case kNowAvx2: compose(s.layout, s.ptrs, 1.0f, ToneOperator::kAces, canvas, s.stride, clear, true); break;
    }
}

void BM_Compose(benchmark::State& state) {
    const Kernel k = Kernel(state.range(0));
    std::vector<uint8_t> canvas = scene().canvas();
    run(k, canvas.data(), true);  // the node clears the background once per layout
    for (auto _ : state) {
        run(k, canvas.data(), false);
        benchmark::DoNotOptimize(canvas.data());
        benchmark::ClobberMemory();
    }
}

void BM_MemcpyViews(benchmark::State& state) {
    std::vector<glm::vec3> copy(scene().views[0].size());
    for (auto _ : state) {
        for (int k = 0; k < 4; ++k) std::memcpy(copy.data(), scene().ptrs[k], copy.size() * sizeof(glm::vec3));
        benchmark::DoNotOptimize(copy.data());
        benchmark::ClobberMemory();
    }
}

BENCHMARK(BM_Compose)->Name("compose/per_pixel_reference")->Arg(kReference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/previous_band_kernel")->Arg(kPrevious)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now_sse2_rows")->Arg(kNowSse2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Compose)->Name("compose/now")->Arg(kNowAvx2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemcpyViews)->Name("memcpy_four_views_12.6MB")->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
    std::vector<uint8_t> want = scene().canvas();
    run(kReference, want.data(), true);
    for (Kernel k : {kPrevious, kNowSse2, kNowAvx2}) {
        std::vector<uint8_t> got = scene().canvas();
        run(k, got.data(), true);
        if (got != want) {
            std::fprintf(stderr, "bench_compositor: kernel %d's canvas differs from the reference\n", int(k));
            return 1;
        }
    }
    std::printf("the four kernels' canvases are equal byte for byte\n");
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
