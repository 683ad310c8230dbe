// bench_kawase: the Kawase pyramids of one 640x360 camera (6 layers, as the tracer and the
// merger's expansion build them), the support-box build against the whole-image reference
// (shared/image/tests/kawase_reference.hpp) in the same run. The mask is an upright ellipse
// covering about the share of the frame a visitor does in the exhibit's cameras (arg: its width in
// per cent of the frame's; 100 = the full frame, the worst case of the box build).
//
//   build/bin/bench_kawase [--benchmark_repetitions=5]

#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "shared/image/kawase.hpp"
#include "shared/image/tests/kawase_reference.hpp"

namespace {

using namespace holo::image;

struct Input {
    Image3 color{640, 360};
    ImageF mask{640, 360, 0.0f};
    double share = 0;
};

const Input& input(int width_percent) {
    static std::vector<std::unique_ptr<Input>> cache(101);
    auto& slot = cache[size_t(width_percent)];
    if (!slot) {
        slot = std::make_unique<Input>();
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        for (auto& c : slot->color.px) c = glm::vec3(u(rng), u(rng), u(rng));
        const float rx = 0.5f * float(width_percent) / 100.0f * 640.0f, ry = 0.42f * 360.0f;
        size_t on = 0;
        for (int y = 0; y < 360; ++y)
            for (int x = 0; x < 640; ++x) {
                const float dx = (x + 0.5f - 300.0f) / rx, dy = (y + 0.5f - 190.0f) / ry;
                const bool in = width_percent >= 100 || dx * dx + dy * dy < 1.0f;
                slot->mask.at(x, y) = in ? 1.0f : 0.0f;
                on += in;
            }
        slot->share = double(on) / (640.0 * 360.0);
    }
    return *slot;
}

void BM_ForegroundReference(benchmark::State& state) {
    const Input& in = input(int(state.range(0)));
    for (auto _ : state) {
        ForegroundPyramid p;  // the reference allocates its layers anew each time
        reference::build_foreground_pyramid(in.color, in.mask, 6, p);
        benchmark::DoNotOptimize(p.weight.back().px.data());
    }
    state.counters["mask_share"] = in.share;
}

void BM_ForegroundBox(benchmark::State& state) {
    const Input& in = input(int(state.range(0)));
    ForegroundPyramid p;  // reused, as the tracer's per-frame pyramid is
    for (auto _ : state) {
        build_foreground_pyramid(in.color, in.mask, 6, p);
        benchmark::DoNotOptimize(p.weight.back().px.data());
    }
    state.counters["mask_share"] = in.share;
}

void BM_WeightReference(benchmark::State& state) {
    const Input& in = input(int(state.range(0)));
    for (auto _ : state) {
        std::vector<ImageF> layers = reference::build_weight_pyramid(in.mask, 6);
        benchmark::DoNotOptimize(layers.back().px.data());
    }
}

void BM_WeightBox(benchmark::State& state) {
    const Input& in = input(int(state.range(0)));
    std::vector<ImageF> layers;
    for (auto _ : state) {
        build_weight_pyramid(in.mask, 6, layers);
        benchmark::DoNotOptimize(layers.back().px.data());
    }
}

BENCHMARK(BM_ForegroundReference)->Name("pyramid/rho_gamma+rho_g/reference")->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ForegroundBox)->Name("pyramid/rho_gamma+rho_g/box")->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WeightReference)->Name("pyramid/rho_g/reference")->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WeightBox)->Name("pyramid/rho_g/box")->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
