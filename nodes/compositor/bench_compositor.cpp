// bench_compositor: CPU ms of one compose() of the default exhibit's four 512x512 views into the
// 1536x1536 cross canvas (the compositor's tone_map_layout step, background cleared once as the
// node does), the per-pixel reference compose() (tests/compose_reference.hpp), the current one with its
// tone-map rows on SSE2 only, and the current one (AVX2 rows where the CPU has them) in the same run, with a memcpy of the views' 12.6 MB as the baseline (docs/perf/graph.md). Fails (exit 1) when the two canvases differ in any byte.
//
//   bench_compositor [--size N] [--reps R]

#include <time.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "nodes/compositor/display_kernels.hpp"
#include "nodes/compositor/tests/compose_reference.hpp"

namespace {

double cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace holo::compositor;
    int size = 512, reps = 20;
    for (int i = 1; i + 1 < argc; i += 2) {
        std::string a = argv[i];
        if (a == "--size") size = std::stoi(argv[i + 1]);
        else if (a == "--reps") reps = std::stoi(argv[i + 1]);
    }
    // HDR radiance as the tracer writes it: mostly 0..1.5, some highlights, a few negatives.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.05f, 1.5f);
    std::vector<std::vector<glm::vec3>> views(4, std::vector<glm::vec3>(size_t(size) * size));
    for (auto& v : views)
        for (auto& p : v) p = glm::vec3(u(rng), u(rng), u(rng)) * (rng() % 50 == 0 ? 8.0f : 1.0f);
    const glm::vec3* ptrs[4] = {views[0].data(), views[1].data(), views[2].data(), views[3].data()};
    Layout l = cross_layout(size, size);
    const size_t stride = size_t(l.width) * 4;
    std::vector<uint8_t> a(stride * l.height), b(stride * l.height);
    std::printf("4 views of %dx%d into a %dx%d cross canvas, %d repetitions each, tone map aces\n\n", size, size,
                l.width, l.height, reps);
    std::printf("| what | CPU ms per frame |\n| --- | ---: |\n");
    for (int pass = 0; pass < 2; ++pass) {
        reference::compose(l, ptrs, 1.0f, ToneOperator::kAces, a.data(), stride, true);
        compose(l, ptrs, 1.0f, ToneOperator::kAces, b.data(), stride, true);
        double t0 = cpu_ms();
        for (int r = 0; r < reps; ++r) reference::compose(l, ptrs, 1.0f, ToneOperator::kAces, a.data(), stride, false);
        double t1 = cpu_ms();
        for (int r = 0; r < reps; ++r) compose(l, ptrs, 1.0f, ToneOperator::kAces, b.data(), stride, false);
        double t2 = cpu_ms();
        std::vector<uint8_t> c(stride * l.height);
        compose(l, ptrs, 1.0f, ToneOperator::kAces, c.data(), stride, true, false);
        const double t2s = cpu_ms();
        for (int r = 0; r < reps; ++r) compose(l, ptrs, 1.0f, ToneOperator::kAces, c.data(), stride, false, false);
        const double t2e = cpu_ms();
        std::vector<glm::vec3> copy(views[0].size());
        const double tm = cpu_ms();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < 4; ++k) std::memcpy(copy.data(), views[size_t(k)].data(), copy.size() * 12);
        double t3 = cpu_ms();
        if (std::memcmp(a.data(), b.data(), a.size()) != 0 || std::memcmp(a.data(), c.data(), a.size()) != 0) {
            std::fprintf(stderr, "the canvases differ\n");
            return 1;
        }
        std::printf("| pass %d: compose, per-pixel reference | %.2f |\n", pass, (t1 - t0) / reps);
        std::printf("| pass %d: compose, tone-map rows on SSE2 only | %.2f |\n", pass, (t2e - t2s) / reps);
        std::printf("| pass %d: compose, now (AVX2 rows where the CPU has them) | %.2f |\n", pass, (t2 - t1) / reps);
        std::printf("| pass %d: baseline memcpy of the four views (%.1f MB) | %.2f |\n", pass,
                    4.0 * double(copy.size()) * 12 / 1e6, (t3 - tm) / reps);
    }
    std::printf("\nthe canvases are equal byte for byte\n");
    return 0;
}
