// holo-scene: the `holo scene` verb. Renders synthetic exhibits (RGBD sequences, the panorama theta,
// ground-truth views) and the documentation pictures.
//
//   holo scene render EXHIBIT --frames N -o DIR|FILE.mcap [--start K] [--ideal] [--threads T]
//   holo scene cache EXHIBIT [--frames N] [--start K] [--ideal] [--threads T] [--dir DIR]
//                 (the four synthetic drivers' frame caches, filled before a launch)
//   holo scene gt EXHIBIT --frame K --spp S -o DIR [--bounces B] [--seed X] [--size W]
//                 [--views 0,1,2,3] [--threads T] [--no-cache] [--progressive]
//   holo scene panorama EXHIBIT -o theta.exr [--width W] [--height H] [--ss N]
//   holo scene docs EXHIBIT... -o DIR [--spp S] [--frame K]
//   holo scene actors EXHIBIT... [--samples N] [--scale F] [--threads T]
//                                      (which camera sees which actor: a Markdown table)
//   holo scene check EXHIBIT...        (load and validate only)
// Exit codes: 0 ok, 1 runtime failure, 2 usage or bad exhibit.

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "shared/cli/common/args.hpp"
#include "shared/core/atomic_file.hpp"
#include "shared/pathtracer/pathtracer.hpp"
#include "shared/scene/scene.hpp"
#include "shared/synth/coverage.hpp"
#include "shared/synth/frame_cache.hpp"
#include "shared/synth/image_io.hpp"
#include "shared/synth/renderer.hpp"
#include "shared/synth/rgbd_pack.hpp"
#include "shared/synth/synthetic_camera.hpp"
#ifdef HOLO_HAVE_BAG
#include "shared/bag/bag.hpp"
#endif

namespace fs = std::filesystem;
using namespace holo;

namespace {

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> opts;
    bool has(const std::string& k) const { return opts.count(k) != 0; }
    std::string get(const std::string& k, const std::string& def = "") const {
        auto it = opts.find(k);
        return it == opts.end() ? def : it->second;
    }
    int get_int(const std::string& k, int def) const { return has(k) ? std::atoi(get(k).c_str()) : def; }
};

/// The verb's options fill `a` (a value as its text, a flag as "1"), checked by the parser. The
/// callbacks hold `a` (which outlives parsing), not this builder.
class Options {
public:
    Options(CLI::App* sub, Args& a) : sub_(sub), a_(a) {}
    Options& value(const std::string& flag, const std::string& what, const CLI::Validator& check = {}) {
        const std::string key = flag.substr(0, flag.find(','));
        auto* o = sub_->add_option_function<std::string>(flag, [&a = a_, key](const std::string& v) { a.opts[key] = v; },
                                                          what);
        if (check.get_name() != "") o->check(check);
        last_ = o;
        return *this;
    }
    Options& whole(const std::string& flag, const std::string& what, long long min) {
        return value(flag, what, holo::cli::whole_number(min));
    }
    Options& flag(const std::string& flag, const std::string& what) {
        sub_->add_flag_callback(flag, [&a = a_, flag] { a.opts[flag] = "1"; }, what);
        return *this;
    }
    Options& required() {
        last_->required();
        return *this;
    }
    /// --frames, --start, --ideal and --threads: the camera frames a verb renders.
    Options& camera_frames();
    /// EXHIBIT (one) or EXHIBIT... (several).
    Options& exhibits(bool several) {
        auto* o = sub_->add_option("EXHIBIT", a_.positional,
                                   several ? "exhibits: files, or names in configs/exhibits" : "an exhibit: a file, or a "
                                                                                            "name in configs/exhibits")
                      ->required()
                      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
        if (!several) o->expected(1);
        return *this;
    }

private:
    CLI::App* sub_;
    Args& a_;
    CLI::Option* last_ = nullptr;
};

int usage(FILE* to = stderr) {
    std::fprintf(to,
                 "usage:\n"
                 "  holo scene render EXHIBIT --frames N -o DIR|FILE.mcap [--start K] [--ideal] [--threads T]\n"
                 "                    [--no-ros-mirror]\n"
                 "  holo scene cache EXHIBIT [--frames N] [--start K] [--ideal] [--threads T] [--dir DIR]\n"
                 "  holo scene gt EXHIBIT --frame K --spp S -o DIR [--bounces B] [--seed X] [--size W]\n"
                 "                [--views 0,1,2,3] [--threads T] [--no-cache] [--progressive]\n"
                 "  holo scene panorama EXHIBIT -o theta.exr [--width W] [--height H] [--ss N]\n"
                 "  holo scene docs EXHIBIT... -o DIR [--spp S] [--frame K] [--threads T]\n"
                 "  holo scene actors EXHIBIT... [--samples N] [--scale F] [--threads T]\n"
                 "  holo scene check EXHIBIT...\n");
    return 2;
}

Result<scene::Exhibit> load(const std::string& p) {
    fs::path path(p);
    if (!fs::exists(path) && fs::exists(fs::path(HOLO_SOURCE_DIR) / "configs/exhibits" / (p + ".yaml")))
        path = fs::path(HOLO_SOURCE_DIR) / "configs/exhibits" / (p + ".yaml");
    return scene::load_exhibit(path);
}

int fail(const Error& e) {
    std::fprintf(stderr, "holo scene: %s\n", e.message.c_str());
    return 1;
}

/// Writes the sequence as a holo bag: topic cam<k>/rgbd per camera, each starting with its
/// background frame (seq 0, kFlagBackground, log time 0) and then frame start+i at log time
/// (i + 1) / frame_rate, the stamps the camera_driver's bag backend replays.
int render_mcap(const scene::Exhibit& ex, const fs::path& out, int start, int frames, int threads, bool ros_mirror) {
#ifdef HOLO_HAVE_BAG
    bag::BagWriter::Options options;
    options.ros_mirror = ros_mirror;
    auto w = bag::BagWriter::create(out.string(), options);
    if (!w) return fail(w.error());
    std::vector<std::unique_ptr<synth::SyntheticCamera>> cams;
    std::vector<size_t> topics;
    const msgs::CameraInfo info0 = ex.camera_info(0);
    const size_t bytes = msgs::rgbd_frame_size(info0.width, info0.height);
    for (int c = 0; c < scene::kSideCount; ++c) {
        auto cam = synth::SyntheticCamera::create(ex, c, threads);
        if (!cam) return fail(cam.error());
        cams.push_back(std::move(cam.value()));
        auto t = (*w)->add_topic(fmt::format("cam{}/rgbd", c), bag::slot_type_of<msgs::RgbdFrame>(), bytes);
        if (!t) return fail(t.error());
        topics.push_back(*t);
    }
    if (!ex.source.empty()) (void)(*w)->attach_file(ex.source.string(), "exhibit.yaml");
    (void)(*w)->add_metadata("holo.scene", {{"exhibit", ex.name}, {"content_hash", ex.content_hash},
                                            {"start", std::to_string(start)}, {"frames", std::to_string(frames)},
                                            {"sensor", ex.sensor.enabled ? "zed2_model" : "ideal"}});
    std::vector<std::byte> slot(bytes);
    synth::CameraFrame f;
    const double period_ns = 1e9 / ex.timeline.frame_rate_hz;
    for (int i = -1; i < frames; ++i) {
        for (int c = 0; c < scene::kSideCount; ++c) {
            const bool bg = i < 0;
            if (bg)
                cams[c]->render_background(f);
            else
                cams[c]->render(static_cast<uint64_t>(start + i), f);
            const auto t_ns = static_cast<int64_t>(bg ? 0.0 : (i + 1) * period_ns);
            size_t n = synth::pack_rgbd_frame(slot, cams[c]->info(), f.rgb8, f.depth, static_cast<uint64_t>(i + 1), t_ns,
                                              static_cast<uint32_t>(c), bg ? msgs::kFlagBackground : 0u);
            auto span = bag::mcap::ByteSpan(reinterpret_cast<const uint8_t*>(slot.data()), n);
            if (auto r = (*w)->write_slot(topics[c], static_cast<uint64_t>(t_ns), span); !r) return fail(r.error());
        }
        if (i >= 0 && (i + 1) % 10 == 0) std::fprintf(stderr, "\rframes %d/%d", i + 1, frames);
    }
    if (auto r = (*w)->close(); !r) return fail(r.error());
    std::fprintf(stderr, "\n%d frames x 4 cameras -> %s\n", frames, out.c_str());
    return 0;
#else
    std::fprintf(stderr, "holo scene render: this build has no shared/bag; give a directory instead of %s\n",
                 out.c_str());
    return 2;
#endif
}

int cmd_render(const Args& a) {
    if (a.positional.size() != 1 || !a.has("-o")) return usage();
    auto ex = load(a.positional[0]);
    if (!ex) return std::fprintf(stderr, "%s\n", ex.error().message.c_str()), 2;
    if (a.has("--ideal")) ex->sensor.enabled = false;
    fs::path out = a.get("-o");
    int frames = a.get_int("--frames", ex->timeline.frame_count());
    int start = a.get_int("--start", 0);
    int threads = a.get_int("--threads", 0);
    if (out.extension() == ".mcap") return render_mcap(*ex, out, start, frames, threads, !a.has("--no-ros-mirror"));
    for (int c = 0; c < scene::kSideCount; ++c) {
        auto cam = synth::SyntheticCamera::create(*ex, c, threads);
        if (!cam) return fail(cam.error());
        synth::CameraFrame f;
        (*cam)->render_background(f);
        if (auto r = synth::write_cached_frame(out, c, synth::kBackgroundIndex, f.rgb8, f.depth); !r) return fail(r.error());
        for (int k = start; k < start + frames; ++k) {
            (*cam)->render(static_cast<uint64_t>(k), f);
            if (auto r = synth::write_cached_frame(out, c, k, f.rgb8, f.depth); !r) return fail(r.error());
            auto gt = synth::write_exr(out / fmt::format("cam{}", c) / fmt::format("gt_depth_{:05d}.exr", k), f.gt_depth);
            if (!gt) return fail(gt.error());
        }
        std::fprintf(stderr, "cam%d: %d frames -> %s\n", c, frames, (out / fmt::format("cam{}", c)).c_str());
    }
    FILE* meta = std::fopen((out / "frames.yaml").c_str(), "w");
    if (meta) {
        std::fprintf(meta, "exhibit: %s\nsource: %s\ncontent_hash: %s\nstart: %d\nframes: %d\nframe_rate_hz: %g\n"
                           "sensor: %s\n",
                     ex->name.c_str(), ex->source.c_str(), ex->content_hash.c_str(), start, frames,
                     ex->timeline.frame_rate_hz, ex->sensor.enabled ? "zed2_model" : "ideal");
        std::fclose(meta);
    }
    return 0;
}

/// Progress of a long render on stderr: frames done / total, elapsed time and an estimate of the
/// time left, redrawn in place on a terminal and as a line every 5 s otherwise (so a log is never
/// silent for long).
class FrameProgress {
public:
    FrameProgress(const char* what, int total) : what_(what), total_(total), tty_(::isatty(2) != 0) {}
    void frame_done() {
        ++done_;
        const double t = seconds();
        if (done_ < total_ && t - drawn_ < (tty_ ? 0.25 : 5.0)) return;
        drawn_ = t;
        const double left = done_ > 0 ? t / done_ * (total_ - done_) : 0.0;
        std::fprintf(stderr, "%s%s: %d/%d frames (%.0f %%), %.0f s, about %.0f s left%s", tty_ ? "\r" : "", what_,
                     done_, total_, 100.0 * done_ / total_, t, left, tty_ && done_ < total_ ? "   " : "\n");
        std::fflush(stderr);
    }
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }

private:
    const char* what_;
    int total_, done_ = 0;
    bool tty_;
    double drawn_ = -1e9;
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// The cameras render one after another, each on every core (SyntheticCamera's own threads).
int cmd_cache(const Args& a) {
    if (a.positional.size() != 1) return usage();
    auto ex = load(a.positional[0]);
    if (!ex) return std::fprintf(stderr, "%s\n", ex.error().message.c_str()), 2;
    if (a.has("--ideal")) ex->sensor.enabled = false;
    const synth::CacheRange range{a.get_int("--start", 0), a.get_int("--frames", ex->timeline.frame_count())};
    if (range.frames <= 0 || range.start < 0)
        return std::fprintf(stderr, "holo scene cache: --frames must be > 0 and --start >= 0\n"), 2;
    const fs::path dir = a.has("--dir") ? fs::path(a.get("--dir")) : synth::default_frame_cache_dir(*ex);
    int missing = 0;
    for (int c = 0; c < scene::kSideCount; ++c) missing += synth::cache_complete(dir, c, range) ? 0 : 1;
    if (missing == 0) {
        std::fprintf(stderr, "frame cache complete: %s\n", dir.c_str());
        return 0;
    }
    std::fprintf(stderr, "rendering %d camera(s) x %d frames into %s (once per exhibit)\n", missing,
                 range.frames + 1, dir.c_str());
    FrameProgress progress("frame cache", missing * (range.frames + 1));
    for (int c = 0; c < scene::kSideCount; ++c) {
        if (synth::cache_complete(dir, c, range)) continue;
        auto cam = synth::SyntheticCamera::create(*ex, c, a.get_int("--threads", 0));
        if (!cam) return fail(cam.error());
        uint64_t raw_failures = 0;
        if (auto r = synth::fill_camera_cache(**cam, dir, range, {.frame_done = [&] { progress.frame_done(); }},
                                              &raw_failures);
            !r)
            return fail(r.error());
        if (raw_failures > 0) std::fprintf(stderr, "cam%d: %llu frames without a raw copy\n", c,
                                           static_cast<unsigned long long>(raw_failures));
    }
    std::fprintf(stderr, "frame cache filled in %.1f s: %s\n", progress.seconds(), dir.c_str());
    return 0;
}

int cmd_panorama(const Args& a) {
    if (a.positional.size() != 1 || !a.has("-o")) return usage();
    auto ex = load(a.positional[0]);
    if (!ex) return std::fprintf(stderr, "%s\n", ex.error().message.c_str()), 2;
    auto rs = synth::background_scene(*ex);
    if (!rs) return fail(rs.error());
    int w = a.get_int("--width", static_cast<int>(ex->panorama.width));
    int h = a.get_int("--height", static_cast<int>(ex->panorama.height));
    cv::Mat pano = synth::render_panorama(**rs, ex->panorama.position, w, h, a.get_int("--ss", 2),
                                          a.get_int("--threads", 0));
    if (auto r = synth::write_exr(a.get("-o"), pano); !r) return fail(r.error());
    std::fprintf(stderr, "panorama %dx%d -> %s\n", w, h, a.get("-o").c_str());
    return 0;
}

uint64_t fnv(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (char c : s) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
    return h;
}


struct GtParams {
    int frame = 0, spp = 256, bounces = 5, size = 0, threads = 0;
    bool progressive = false;  ///< write <out>/view<k>_partial.exr after every pass
    uint64_t seed = 1;
    std::vector<int> views{0, 1, 2, 3};
};

/// Renders (or takes from the cache) the GT views of one frame into `dir`.
Result<void> render_gt(const scene::Exhibit& ex_in, const GtParams& p, const fs::path& dir, bool use_cache) {
    scene::Exhibit ex = ex_in;
    if (p.size > 0) ex.views.width = ex.views.height = static_cast<uint32_t>(p.size);
    // kGtCacheVersion: bump when the path tracer changes what it computes, so stale renders are not reused.
    constexpr int kGtCacheVersion = 5;
    std::string key = fmt::format("v{}:{}:{}:f{}:spp{}:b{}:s{}:{}x{}:v{}", kGtCacheVersion, ex.name, ex.content_hash, p.frame, p.spp,
                                  p.bounces, p.seed, ex.views.width, ex.views.height, fmt::join(p.views, ","));
    fs::path cached = files::cache_root() / "gt" / fmt::format("{}-{:016x}", ex.name, fnv(key));
    std::error_code ec;
    if (use_cache && fs::exists(cached / "gt.yaml")) {
        fs::create_directories(dir, ec);
        fs::copy(cached, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
        if (ec) return make_error("{}: cannot copy cached GT: {}", dir.string(), ec.message());
        std::fprintf(stderr, "gt: cached %s\n", cached.c_str());
        return ok();
    }
    fs::create_directories(cached, ec);
    if (ec) return make_error("{}: cannot create cache directory: {}", cached.string(), ec.message());
    auto full = scene::RayScene::build(ex, {});
    if (!full) return full.error();
    auto still = scene::RayScene::build(ex, {.background = true, .actors = false, .object = true});
    if (!still) return still.error();
    double t = ex.timeline.frame_time(p.frame);
    (*full)->set_time(t);
    (*still)->set_time(t);  // the room's lighting at t (lighting_steps): the two renders differ by actors only
    pathtracer::Options opt;
    opt.spp = p.spp;
    opt.max_bounces = p.bounces;
    opt.seed = p.seed;
    opt.threads = p.threads;
    opt.progress_bar = true;
    std::string meta = fmt::format("exhibit: {}\ncontent_hash: {}\nframe: {}\ntime_s: {}\nspp: {}\nbounces: {}\n"
                                   "seed: {}\nwidth: {}\nheight: {}\nregion_threshold: 0.2\nviews:\n",
                                   ex.name, ex.content_hash, p.frame, t, p.spp, p.bounces, p.seed, ex.views.width,
                                   ex.views.height);
    for (int k : p.views) {
        msgs::CameraInfo view = ex.view_info(k);
        std::string l1 = fmt::format("view{} gt    ", k), l2 = fmt::format("view{} static", k);
        opt.label = l1.c_str();
        pathtracer::PassCallback partial;
        if (p.progressive) {
            fs::create_directories(dir, ec);
            partial = [&](const pathtracer::ViewImage& img, int) {
                (void)synth::write_exr(dir / fmt::format("view{}_partial.exr", k), img.radiance);
            };
        }
        pathtracer::ViewImage a = pathtracer::render_view(**full, view, opt, partial);
        opt.label = l2.c_str();
        pathtracer::ViewImage b = pathtracer::render_view(**still, view, opt);
        cv::Mat region = pathtracer::foreground_region(a, b, 0.2f);
        fs::path base = cached / fmt::format("view{}", k);
        for (auto r : {synth::write_exr(base.string() + ".exr", a.radiance),
                       synth::write_exr(base.string() + "_static.exr", b.radiance),
                       synth::write_png(base.string() + "_coverage.png", a.coverage),
                       synth::write_png(base.string() + "_region.png", region),
                       synth::write_png(base.string() + ".png", synth::tonemap_srgb8(a.radiance)),
                       synth::write_png(base.string() + "_static.png", synth::tonemap_srgb8(b.radiance))})
            if (!r) return r.error();
        meta += fmt::format("  - {{view: {}, rays: {}, seconds: {:.2f}, rays_per_s: {:.0f}, covered_px: {}, "
                            "region_px: {}}}\n",
                            k, a.rays + b.rays, a.seconds + b.seconds, (a.rays + b.rays) / (a.seconds + b.seconds),
                            cv::countNonZero(a.coverage), cv::countNonZero(region));
    }
    // gt.yaml marks the cached render complete: written last, and atomically like every file above.
    if (auto w = files::write_file_atomic(cached / "gt.yaml", meta); !w) return w.error();
    fs::create_directories(dir, ec);
    fs::copy(cached, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
    if (ec) return make_error("{}: cannot copy GT: {}", dir.string(), ec.message());
    return ok();
}

GtParams gt_params(const Args& a) {
    GtParams p;
    p.frame = a.get_int("--frame", 0);
    p.spp = a.get_int("--spp", 256);
    p.bounces = a.get_int("--bounces", 5);
    p.seed = static_cast<uint64_t>(a.get_int("--seed", 1));
    p.size = a.get_int("--size", 0);
    p.threads = a.get_int("--threads", 0);
    p.progressive = a.has("--progressive");
    if (a.has("--views")) {
        p.views.clear();
        std::string s = a.get("--views");
        for (size_t i = 0; i < s.size(); ++i)
            if (s[i] >= '0' && s[i] <= '3') p.views.push_back(s[i] - '0');
    }
    return p;
}

int cmd_gt(const Args& a) {
    if (a.positional.size() != 1 || !a.has("-o")) return usage();
    auto ex = load(a.positional[0]);
    if (!ex) return std::fprintf(stderr, "%s\n", ex.error().message.c_str()), 2;
    GtParams p = gt_params(a);
    if (p.spp < 1 || p.bounces < 1 || p.views.empty()) return usage();
    if (auto r = render_gt(*ex, p, a.get("-o"), !a.has("--no-cache")); !r) return fail(r.error());
    return 0;
}

cv::Mat depth_colormap(const cv::Mat& depth, float max_m) {
    cv::Mat g(depth.size(), CV_8UC1);
    for (int v = 0; v < depth.rows; ++v)
        for (int u = 0; u < depth.cols; ++u) {
            float z = depth.at<float>(v, u);
            g.at<uint8_t>(v, u) = z > 0 ? static_cast<uint8_t>(std::clamp(255.0f * (1.0f - z / max_m), 1.0f, 255.0f)) : 0;
        }
    cv::Mat c;
    cv::applyColorMap(g, c, cv::COLORMAP_TURBO);
    cv::cvtColor(c, c, cv::COLOR_BGR2RGB);
    for (int v = 0; v < depth.rows; ++v)
        for (int u = 0; u < depth.cols; ++u)
            if (g.at<uint8_t>(v, u) == 0) c.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 0, 0);
    return c;
}

int cmd_docs(const Args& a) {
    if (a.positional.empty() || !a.has("-o")) return usage();
    fs::path out = a.get("-o");
    std::error_code ec;
    fs::create_directories(out, ec);
    for (const auto& name : a.positional) {
        auto ex = load(name);
        if (!ex) return std::fprintf(stderr, "%s\n", ex.error().message.c_str()), 2;
        int frame = a.get_int("--frame", ex->timeline.frame_count() / 2);
        int threads = a.get_int("--threads", 0);
        for (int c = 0; c < scene::kSideCount; ++c) {
            auto cam = synth::SyntheticCamera::create(*ex, c, threads);
            if (!cam) return fail(cam.error());
            synth::CameraFrame f;
            (*cam)->render(static_cast<uint64_t>(frame), f);
            cv::Mat small, dsmall;
            cv::resize(f.rgb8, small, cv::Size(320, 180), 0, 0, cv::INTER_AREA);
            cv::resize(depth_colormap(f.depth, 6.0f), dsmall, cv::Size(320, 180), 0, 0, cv::INTER_NEAREST);
            if (auto r = synth::write_png(out / fmt::format("{}_cam{}.png", ex->name, c), small); !r) return fail(r.error());
            if (auto r = synth::write_png(out / fmt::format("{}_cam{}_depth.png", ex->name, c), dsmall); !r)
                return fail(r.error());
        }
        auto rs = synth::background_scene(*ex);
        if (!rs) return fail(rs.error());
        cv::Mat pano = synth::render_panorama(**rs, ex->panorama.position, 512, 256, 2, threads);
        if (auto r = synth::write_png(out / fmt::format("{}_panorama.png", ex->name), synth::tonemap_srgb8(pano)); !r)
            return fail(r.error());
        GtParams p;
        p.frame = frame;
        p.spp = a.get_int("--spp", 64);
        p.size = 192;
        p.threads = threads;
        fs::path gt_dir = fs::path(HOLO_BINARY_DIR) / "docs_gt" / ex->name;
        if (auto r = render_gt(*ex, p, gt_dir, true); !r) return fail(r.error());
        for (int k = 0; k < scene::kSideCount; ++k) {
            for (const char* suffix : {"", "_region"}) {
                fs::path from = gt_dir / fmt::format("view{}{}.png", k, suffix);
                fs::copy_file(from, out / fmt::format("{}_view{}{}.png", ex->name, k, suffix),
                              fs::copy_options::overwrite_existing, ec);
                if (ec) return fail(make_error("{}: {}", from.string(), ec.message()));
            }
        }
        std::fprintf(stderr, "%s: pictures of frame %d -> %s\n", ex->name.c_str(), frame, out.c_str());
    }
    return 0;
}

/// Where a part's centre goes over the sampled times: distance from the z axis, height, sides.
struct PartTrack {
    float r_min = 1e9f, r_max = 0.0f, z_min = 1e9f, z_max = -1e9f;
    std::array<int, scene::kSideCount> side_count{};  ///< samples nearest to each side's direction
};

/// "0.58 to 0.73", or one value when the range is below the printed precision.
std::string span(float lo, float hi) {
    return hi - lo < 0.005f ? fmt::format("{:.2f}", lo) : fmt::format("{:.2f} to {:.2f}", lo, hi);
}

std::string side_list(const PartTrack& t, int samples) {
    std::string s;
    for (int k = 0; k < scene::kSideCount; ++k)
        if (t.side_count[k] > 0)
            s += fmt::format("{}{}{}", s.empty() ? "" : ", ", k,
                             t.side_count[k] == samples ? "" : fmt::format(" ({}/{})", t.side_count[k], samples));
    return s;
}

/// The actor table of docs/exhibits.md: per actor (and per part), where it moves and, per camera,
/// in how many of the sampled frames it covers at least one pixel and its mean share of the image.
int cmd_actors(const Args& a) {
    if (a.positional.empty()) return usage();
    const int samples = std::max(1, a.get_int("--samples", 16));
    const double scale = a.has("--scale") ? std::atof(a.get("--scale").c_str()) : 0.25;
    const int threads = a.get_int("--threads", 0);
    if (!(scale > 0.0 && scale <= 1.0)) return usage();
    std::printf("| exhibit | actor / part | distance from the z axis; height (m) | nearest side | cam0 | cam1 | cam2 | "
                "cam3 |\n|---|---|---|---|---|---|---|---|\n");
    for (const auto& name : a.positional) {
        auto ex = load(name);
        if (!ex) return std::fprintf(stderr, "%s\n", ex.error().message.c_str()), 2;
        auto rs = synth::camera_scene(*ex);
        if (!rs) return fail(rs.error());
        const size_t na = ex->actors.size();
        // seen[a][p][c]: samples with >= 1 pixel; share[a][p][c]: summed fraction of the image.
        std::vector<std::vector<std::array<int, 4>>> seen(na);
        std::vector<std::vector<std::array<double, 4>>> share(na);
        std::vector<std::vector<PartTrack>> track(na);
        for (size_t i = 0; i < na; ++i) {
            seen[i].assign(ex->actors[i].parts.size() + 1, {});  // last entry: the whole actor
            share[i].assign(ex->actors[i].parts.size() + 1, {});
            track[i].assign(ex->actors[i].parts.size() + 1, {});
        }
        const int frames = std::max(1, ex->timeline.frame_count());
        for (int s = 0; s < samples; ++s) {
            const int k = static_cast<int>(static_cast<long>(s) * frames / samples);
            const double t = ex->timeline.frame_time(k);
            (*rs)->set_time(t);
            for (int c = 0; c < scene::kSideCount; ++c) {
                synth::ActorCoverage cov = synth::actor_coverage(**rs, synth::scaled_camera(ex->camera_info(c), scale),
                                                                 threads);
                for (size_t i = 0; i < na; ++i) {
                    const size_t np = ex->actors[i].parts.size();
                    for (size_t p = 0; p <= np; ++p) {
                        const long px = p < np ? cov.pixels[i][p] : cov.actor_pixels(i);
                        seen[i][p][c] += px > 0;
                        share[i][p][c] += static_cast<double>(px) / cov.total;
                    }
                }
            }
            for (size_t i = 0; i < na; ++i) {
                const scene::Actor& actor = ex->actors[i];
                const glm::mat4 wfa = actor.world_from_actor(t);
                for (size_t p = 0; p <= actor.parts.size(); ++p) {
                    // A part: its bounding-box centre; the whole actor: its frame's origin (the path).
                    glm::vec3 centre(wfa[3]);
                    if (p < actor.parts.size()) {
                        glm::vec3 lo, hi;
                        if (!actor.parts[p].mesh.bounds(lo, hi)) lo = hi = glm::vec3(0.0f);
                        centre = glm::vec3(wfa * actor.parts[p].parent_from_local * glm::vec4(0.5f * (lo + hi), 1.0f));
                    }
                    PartTrack& tr = track[i][p];
                    const float r = glm::length(glm::vec2(centre));
                    tr.r_min = std::min(tr.r_min, r);
                    tr.r_max = std::max(tr.r_max, r);
                    tr.z_min = std::min(tr.z_min, centre.z);
                    tr.z_max = std::max(tr.z_max, centre.z);
                    int best = 0;
                    for (int side = 1; side < scene::kSideCount; ++side) {
                        const float ang = side * 1.5707963f, best_ang = best * 1.5707963f;
                        if (centre.x * std::cos(ang) + centre.y * std::sin(ang) >
                            centre.x * std::cos(best_ang) + centre.y * std::sin(best_ang))
                            best = side;
                    }
                    ++tr.side_count[best];
                }
            }
        }
        for (size_t i = 0; i < na; ++i) {
            const scene::Actor& actor = ex->actors[i];
            const size_t np = actor.parts.size();
            for (size_t p = np + 1; p-- > 0;) {  // the whole actor first, then its parts
                if (p < np && np == 1) continue;  // a one-part actor: the actor's row says it all
                const std::string label = p == np ? "**" + actor.name + "**" : actor.name + " / " + actor.parts[p].name;
                const PartTrack& tr = track[i][p];
                std::string cells;
                for (int c = 0; c < scene::kSideCount; ++c)
                    cells += seen[i][p][c] == 0
                                 ? " - |"
                                 : fmt::format(" {}/{}, {:.1f} % |", seen[i][p][c], samples,
                                               100.0 * share[i][p][c] / samples);
                std::printf("| %s | %s | %s; %s | %s |%s\n", ex->name.c_str(), label.c_str(),
                            span(tr.r_min, tr.r_max).c_str(), span(tr.z_min, tr.z_max).c_str(),
                            side_list(tr, samples).c_str(), cells.c_str());
            }
        }
    }
    std::printf("\nWhere: over the sampled frames, the actor frame's origin (its path, on the floor) in an actor's row, "
                "the bounding-box centre in a part's row. Nearest side: the side k whose direction the point is closest "
                "to (with the share of samples when it changes). Camera cells: sampled frames (%d, evenly over the "
                "timeline) in which the actor or part covers at least one pixel of the camera, and its mean share of "
                "the image over all sampled frames (nearest surface, one ray per pixel at %.2fx the camera "
                "resolution); - = never.\n", samples, scale);
    return 0;
}

int cmd_check(const Args& a) {
    if (a.positional.empty()) return usage();
    int rc = 0;
    for (const auto& name : a.positional) {
        auto ex = load(name);
        if (!ex) {
            std::fprintf(stderr, "%s\n", ex.error().message.c_str());
            rc = 2;
            continue;
        }
        size_t tris = 0;
        for (const auto& p : ex->object.parts) tris += p.mesh.triangle_count();
        std::printf("%s: ok (%s), object %s: %zu parts %zu triangles, %zu background surfaces, %zu actors, "
                    "hash %s\n",
                    name.c_str(), ex->name.c_str(), ex->object.name.c_str(), ex->object.parts.size(), tris,
                    ex->background.size(), ex->actors.size(), ex->content_hash.c_str());
        if (!ex->sensor.exposure_steps.empty())
            std::printf("  %zu exposure steps (sensor.exposure_steps)\n", ex->sensor.exposure_steps.size());
        if (!ex->lighting_steps.empty())
            std::printf("  %zu lighting steps (lighting_steps)\n", ex->lighting_steps.size());
    }
    return rc;
}

const char* const kThreads = "worker threads (0: one per core)";

Options& Options::camera_frames() {
    return whole("--frames", "frames to render (default: the timeline's)", 1)
        .whole("--start", "first frame", 0)
        .flag("--ideal", "no sensor model: exact depth, no noise")
        .whole("--threads", kThreads, 0);
}

void render_options(Options o) {
    o.exhibits(false)
        .value("-o", "output folder, or FILE.mcap")
        .required()
        .camera_frames()
        .flag("--no-ros-mirror", "bag: raw slots only, no ROS 2 copies");
}

void cache_options(Options o) {
    o.exhibits(false).camera_frames().value("--dir", "cache folder (default: the cache root's frames/<exhibit>-<hash>-...)");
}

void gt_options(Options o) {
    o.exhibits(false)
        .whole("--frame", "the frame", 0)
        .whole("--spp", "samples per pixel", 1)
        .value("-o", "output folder")
        .required()
        .whole("--bounces", "path length", 1)
        .whole("--seed", "random seed", 0)
        .whole("--size", "view size in pixels (0: the exhibit's)", 0)
        .value("--views", "the views to render, comma-separated (default 0,1,2,3)")
        .whole("--threads", kThreads, 0)
        .flag("--no-cache", "render even when the cache holds the result")
        .flag("--progressive", "write the views after every pass");
}

void panorama_options(Options o) {
    o.exhibits(false)
        .value("-o", "output file (theta.exr)")
        .required()
        .whole("--width", "pixels", 1)
        .whole("--height", "pixels", 1)
        .whole("--ss", "supersampling per axis", 1)
        .whole("--threads", kThreads, 0);
}

void docs_options(Options o) {
    o.exhibits(true)
        .value("-o", "output folder")
        .required()
        .whole("--spp", "samples per pixel of the ground-truth picture", 1)
        .whole("--frame", "the frame (default: the timeline's middle)", 0)
        .whole("--threads", kThreads, 0);
}

CLI::Validator unit_interval() {
    return CLI::Validator(
        [](std::string& v) {
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            return end != v.c_str() && !*end && x > 0 && x <= 1 ? std::string()
                                                                 : "expected a number in (0, 1], found '" + v + "'";
        },
        "(0,1]", "scale");
}

void actors_options(Options o) {
    o.exhibits(true)
        .whole("--samples", "frames sampled over the timeline", 1)
        .value("--scale", "image scale in (0, 1] (default 0.25)", unit_interval())
        .whole("--threads", kThreads, 0);
}

void check_options(Options o) { o.exhibits(true); }

// The verbs of `holo scene`: name, one line of help, options, what runs it.
struct Verb {
    const char* name;
    const char* help;
    void (*options)(Options);
    int (*run)(const Args&);
};

const Verb kVerbs[] = {
    {"render", "the four cameras' RGBD frames, into a folder or a bag", render_options, cmd_render},
    {"cache", "fill the four synthetic drivers' frame caches before a launch", cache_options, cmd_cache},
    {"gt", "path-traced ground-truth views of one frame", gt_options, cmd_gt},
    {"panorama", "the 360-degree panorama theta of the static room", panorama_options, cmd_panorama},
    {"docs", "the documentation pictures of exhibits", docs_options, cmd_docs},
    {"actors", "which camera sees which actor: a Markdown table", actors_options, cmd_actors},
    {"check", "load and validate exhibits only (errors name file:line)", check_options, cmd_check},
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Exhibits: check them, render camera frames, fill the frame cache, ground truth, the panorama and "
                 "the documentation pictures.",
                 "holo scene"};
    holo::cli::configure(app);
    app.require_subcommand(1);
    Args a;
    std::vector<std::pair<CLI::App*, const Verb*>> subs;
    for (const Verb& v : kVerbs) {
        CLI::App* sub = holo::cli::add_verb(app, v.name, v.help);
        v.options(Options(sub, a));
        subs.emplace_back(sub, &v);
    }
    if (auto code = holo::cli::parse(app, argc, argv)) return *code;
    for (const auto& [sub, v] : subs)
        if (*sub) return v->run(a);
    return usage();
}
