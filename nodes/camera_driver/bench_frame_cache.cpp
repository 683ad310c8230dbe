// bench_frame_cache: what one synthetic camera frame costs the driver to load from its frame cache,
// PNG + EXR decoded (read_cached_frame, the cache format itself) against the raw copy
// (read_raw_frame), CPU and wall ms per frame over a camera's whole cache, and a memcpy of the same
// bytes as the baseline (docs/perf/graph.md); then the driver's grab of a raw copy into a ring
// slot both ways: read into frame planes and packed into the slot (a copy of the planes), against
// read into the slot's own planes and packed (the header only), as SyntheticBackend::grab does.
//
//   bench_frame_cache CACHE_DIR [--camera K] [--frames N]
// CACHE_DIR is a filled cache (<cache root>/frames/<exhibit>-<hash>-<sensor>); raw copies that are
// missing or stale are written first (and not timed). Every raw frame is compared with its decoded
// PNG + EXR byte for byte; a difference fails the run (exit 1).

#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "msgs/camera.hpp"
#include "msgs/plane_mat.hpp"
#include "shared/synth/raw_frame.hpp"
#include "shared/synth/rgbd_pack.hpp"
#include "shared/synth/synthetic_camera.hpp"

namespace {

double cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double wall_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One camera's frames of a cache, the last one decoded into c / d (PNG + EXR) and c2 / d2 (raw).
struct CameraCache {
    std::filesystem::path dir;
    int camera = 0;
    int frames = 0;
    size_t bytes = 0;  // one frame's colour and depth
    cv::Mat c, d, c2, d2;
};

// Plays the cache's frames once (writing missing or stale raw copies), then reads every frame both
// ways and checks they are equal byte for byte (which also warms the page cache for both formats).
bool open_cache(CameraCache& cc, int max_frames) {
    using namespace holo;
    synth::CachePlayStats stats;
    for (int k = 0; k < max_frames; ++k) {
        if (!std::filesystem::exists(synth::cache_color_path(cc.dir, cc.camera, k))) break;
        if (auto r = synth::play_cached_frame(cc.dir, cc.camera, k, cc.c, cc.d, stats); !r) {
            std::fprintf(stderr, "%s\n", r.error().message.c_str());
            return false;
        }
        ++cc.frames;
        cc.bytes = cc.c.total() * 3 + cc.d.total() * 4;
    }
    if (cc.frames == 0) {
        std::fprintf(stderr, "%s: no cam%d frames\n", cc.dir.c_str(), cc.camera);
        return false;
    }
    std::printf("cache %s cam%d: %d frames of %dx%d (%zu bytes raw); raw copies written first: %llu\n",
                cc.dir.c_str(), cc.camera, cc.frames, cc.c.cols, cc.c.rows, cc.bytes,
                static_cast<unsigned long long>(stats.decodes));
    for (int k = 0; k < cc.frames; ++k) {
        auto raw = synth::read_raw_frame(cc.dir, cc.camera, k, cc.c2, cc.d2);
        if (!synth::read_cached_frame(cc.dir, cc.camera, k, cc.c, cc.d) || !raw || !raw.value() ||
            std::memcmp(cc.c.data, cc.c2.data, cc.c.total() * 3) != 0 ||
            std::memcmp(cc.d.data, cc.d2.data, cc.d.total() * 4) != 0) {
            std::fprintf(stderr, "frame %d: the raw copy differs from the PNG + EXR\n", k);
            return false;
        }
    }
    std::printf("every raw frame equals its PNG + EXR byte for byte\n\n");
    return true;
}

// PNG + EXR decode against the raw copy against memcpy of the same bytes, two passes.
void time_loads(CameraCache& cc) {
    using namespace holo;
    const int n = cc.frames;
    std::printf("| load | CPU ms per frame | wall ms per frame |\n| --- | ---: | ---: |\n");
    for (int pass = 0; pass < 2; ++pass) {
        double c0 = cpu_ms(), w0 = wall_ms();
        for (int k = 0; k < n; ++k) (void)synth::read_cached_frame(cc.dir, cc.camera, k, cc.c, cc.d);
        double c1 = cpu_ms(), w1 = wall_ms();
        for (int k = 0; k < n; ++k) (void)synth::read_raw_frame(cc.dir, cc.camera, k, cc.c2, cc.d2);
        double c2 = cpu_ms(), w2 = wall_ms();
        std::vector<char> src(cc.bytes, 1), dst(cc.bytes);
        for (int k = 0; k < n; ++k) {
            src[size_t(k) % cc.bytes] = char(k);
            std::memcpy(dst.data(), src.data(), cc.bytes);
        }
        double c3 = cpu_ms(), w3 = wall_ms();
        std::printf("| pass %d: PNG + EXR decode (read_cached_frame) | %.2f | %.2f |\n", pass, (c1 - c0) / n, (w1 - w0) / n);
        std::printf("| pass %d: raw copy (read_raw_frame) | %.3f | %.3f |\n", pass, (c2 - c1) / n, (w2 - w1) / n);
        std::printf("| pass %d: baseline memcpy of %zu bytes | %.3f | %.3f |\n", pass, cc.bytes, (c3 - c2) / n,
                    (w3 - w2) / n);
    }
}

// The grab of a raw copy into a ring slot both ways, two passes; false when the slots differ.
bool time_grabs(CameraCache& cc) {
    using namespace holo;
    const int n = cc.frames;
    msgs::CameraInfo info{};
    info.width = uint32_t(cc.c2.cols);
    info.height = uint32_t(cc.c2.rows);
    msgs::RgbdFrame layout{};
    std::vector<std::byte> slot(msgs::rgbd_frame_size(info.width, info.height, &layout)), slot2(slot.size());
    cv::Mat in_rgb = msgs::plane_mat(slot2.data(), layout.color, CV_8UC3);
    cv::Mat in_depth = msgs::plane_mat(slot2.data(), layout.depth, CV_32FC1);
    std::printf("\n| grab of a raw copy into a ring slot | CPU ms per frame | wall ms per frame |\n| --- | ---: | ---: |\n");
    for (int pass = 0; pass < 2; ++pass) {
        double c0 = cpu_ms(), w0 = wall_ms();
        for (int k = 0; k < n; ++k) {
            (void)synth::read_raw_frame(cc.dir, cc.camera, k, cc.c2, cc.d2);
            synth::pack_rgbd_frame(slot, info, cc.c2, cc.d2, uint64_t(k), 0, uint32_t(cc.camera), 0);
        }
        double c1 = cpu_ms(), w1 = wall_ms();
        for (int k = 0; k < n; ++k) {
            (void)synth::read_raw_frame(cc.dir, cc.camera, k, in_rgb, in_depth);
            synth::pack_rgbd_frame(slot2, info, in_rgb, in_depth, uint64_t(k), 0, uint32_t(cc.camera), 0);
        }
        double c2 = cpu_ms(), w2 = wall_ms();
        if (in_rgb.data != reinterpret_cast<uchar*>(slot2.data() + layout.color.offset) ||
            std::memcmp(slot.data() + layout.color.offset, slot2.data() + layout.color.offset,
                        slot.size() - layout.color.offset) != 0) {
            std::fprintf(stderr, "the slot read in place differs from the packed one\n");
            return false;
        }
        std::printf("| pass %d: read into frame planes, packed into the slot | %.3f | %.3f |\n", pass, (c1 - c0) / n,
                    (w1 - w0) / n);
        std::printf("| pass %d: read into the slot's planes, packed in place | %.3f | %.3f |\n", pass, (c2 - c1) / n,
                    (w2 - w1) / n);
    }
    std::printf("\nthe slots are equal byte for byte\n");
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_frame_cache CACHE_DIR [--camera K] [--frames N]\n");
        return 2;
    }
    CameraCache cc;
    cc.dir = argv[1];
    int frames = 240;
    for (int i = 2; i + 1 < argc; i += 2) {
        std::string a = argv[i];
        if (a == "--camera") cc.camera = std::stoi(argv[i + 1]);
        else if (a == "--frames") frames = std::stoi(argv[i + 1]);
    }
    if (!open_cache(cc, frames)) return 1;
    time_loads(cc);
    return time_grabs(cc) ? 0 : 1;
}
