#include "shared/eval/ground_truth.hpp"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "shared/core/atomic_file.hpp"
#include "shared/eval/io.hpp"
#include "shared/eval/metrics.hpp"
#include "shared/eval/logged_run.hpp"
#include "shared/eval/variants.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/frame_cache.hpp"

namespace holo::eval {
namespace fs = std::filesystem;

Result<GtFrame> load_gt(const fs::path& dir) {
    GtFrame g;
    std::string spp = yaml_scalar(dir / "gt.yaml", "spp");
    g.spp = spp.empty() ? 0 : std::atoi(spp.c_str());
    for (int k = 0; k < 4; ++k) {
        auto a = read_exr_rgb(dir / fmt::format("view{}.exr", k));
        if (!a) return a.error();
        auto b = read_exr_rgb(dir / fmt::format("view{}_static.exr", k));
        if (!b) return b.error();
        fs::path cov = dir / fmt::format("view{}_coverage.png", k);
        cv::Mat c = cv::imread(cov.string(), cv::IMREAD_GRAYSCALE);
        if (c.empty()) return make_error("{}: cannot read coverage PNG", cov.string());
        if (c.size() != a->size() || b->size() != a->size())
            return make_error("{}: view {} images differ in size", dir.string(), k);
        g.radiance[size_t(k)] = *a;
        g.radiance_static[size_t(k)] = *b;
        g.coverage[size_t(k)] = c;
        g.region[size_t(k)] = dynamic_region(to_display(*a), to_display(*b), c);
    }
    return g;
}

Result<void> prefill_camera_cache(const fs::path& holo_scene, const fs::path& exhibit, int start, int frames,
                                  const fs::path& log) {
    auto ex = scene::load_exhibit(exhibit);
    if (!ex) return ex.error();
    const fs::path dir = synth::default_frame_cache_dir(*ex);
    bool complete = true;
    for (int c = 0; c < 4; ++c) complete &= synth::cache_complete(dir, c, {start, frames});
    if (complete) return ok();
    return run({holo_scene.string(), "cache", exhibit.string(), "--frames", std::to_string(frames), "--start",
                std::to_string(start)},
               log, std::chrono::hours(2));
}

Result<GtFrame> ensure_gt(const fs::path& holo_scene, const GtRequest& r, const fs::path& dir,
                          const fs::path& log) {
    std::vector<std::string> argv = {holo_scene.string(), "gt", r.exhibit.string(),
                                     "--frame", std::to_string(r.frame),
                                     "--spp", std::to_string(r.spp),
                                     "--bounces", std::to_string(r.bounces),
                                     "--seed", std::to_string(r.seed),
                                     "-o", dir.string()};
    if (r.size > 0) argv.insert(argv.end(), {"--size", std::to_string(r.size)});
    if (r.threads > 0) argv.insert(argv.end(), {"--threads", std::to_string(r.threads)});
    if (auto ok = run(argv, log, std::chrono::hours(6)); !ok) return ok.error();
    return load_gt(dir);
}

}  // namespace holo::eval
