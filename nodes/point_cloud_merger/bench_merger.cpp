// bench_merger: the merger's kernels against the code they replace, in the same run.
//   outliers: the grid k-nearest search (statistical_inliers: the points of a cell together from
//     the block of cells around it; grid_per_point: each point's search on its own) against PCL's
//     StatisticalOutlierRemoval over its FLANN k-d tree (statistical_inliers_pcl), on the seeded
//     figure cloud of the tests (1 cm spacing, 2 % flying pixels) and on the four figure cameras
//     lifted and voxel-thinned as merge() does before the filter;
//   expand: expand_border (the mask's box, reused buffers) against the whole-image expansion of
//     tests/expand_reference.hpp and the previous expand_border (tests/expand_previous.hpp: the
//     float mask converted over every pixel), four 640x360 figure cameras, default options.
//
//   build/bin/bench_merger [--benchmark_repetitions=5]

#include <benchmark/benchmark.h>

#include "nodes/point_cloud_merger/cloud_merge.hpp"
#include "nodes/point_cloud_merger/tests/expand_previous.hpp"
#include "nodes/point_cloud_merger/tests/expand_reference.hpp"
#include "nodes/point_cloud_merger/tests/synthetic_cloud.hpp"

namespace {

using namespace holo::merger;
using Filter = void (*)(std::span<const holo::msgs::CloudPoint>, int, float, std::vector<uint32_t>&);

const testing::FigureCameras& cameras() {
    static const testing::FigureCameras c(3);
    return c;
}

const std::vector<holo::msgs::CloudPoint>& cloud(int which) {
    static const auto figure = testing::figure_cloud(1, 0.01f);
    static const auto merged = [] {
        MergeOptions o;
        o.outlier = OutlierFilter::kNone;
        o.expand = false;
        o.max_points = 0;
        std::vector<holo::msgs::CloudPoint> pts;
        MergeStats st;
        merge(cameras().frames, o, pts, st);
        return pts;
    }();
    return which == 0 ? figure : merged;
}

void per_point_grid(std::span<const holo::msgs::CloudPoint> pts, int k, float mul, std::vector<uint32_t>& keep) {
    statistical_inliers(pts, k, mul, keep, true);
}

template <Filter F>
void BM_Outliers(benchmark::State& state) {
    const auto& pts = cloud(int(state.range(0)));
    std::vector<uint32_t> keep;
    for (auto _ : state) {
        F(pts, 8, 1.5f, keep);
        benchmark::DoNotOptimize(keep.data());
    }
    state.counters["points"] = double(pts.size());
    state.counters["kept"] = double(keep.size());
}

using Expand = void (*)(std::span<const CameraFrame>, const MergeOptions&, std::vector<holo::msgs::CloudPoint>&,
                        float*);
template <Expand F>
void BM_Expand(benchmark::State& state) {
    MergeOptions o;
    std::vector<holo::msgs::CloudPoint> extra;
    float d_bor[4];
    for (auto _ : state) {
        F(cameras().frames, o, extra, d_bor);
        benchmark::DoNotOptimize(extra.data());
    }
    state.counters["points"] = double(extra.size());
}

// Arg 0: the figure cloud; 1: the four cameras' merged cloud.
BENCHMARK(BM_Outliers<statistical_inliers_pcl>)->Name("outliers/pcl_kdtree_reference")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Outliers<per_point_grid>)->Name("outliers/grid_per_point")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Outliers<statistical_inliers>)->Name("outliers/grid")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Expand<reference::expand_border>)->Name("expand/whole_image_reference")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Expand<previous::expand_border>)->Name("expand/mask_box_previous")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Expand<expand_border>)->Name("expand/mask_box")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
