#include "nodes/reflection_tracer/governor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "shared/params/params.hpp"

namespace holo::rt {

namespace {

Result<Front> parse(Result<Params> loaded) {
    if (!loaded) return loaded.error();
    Params& p = loaded.value();
    Front f;
    f.exhibit = p.get<std::string>("exhibit", "");
    f.method = p.get_choice("method", "ours", {"ours", "ibl", "ssrt", "mcpt"});
    f.source = p.get<std::string>("source", "");
    if (!p.has("levels")) p.add_error("levels", "required: a list of levels, cheapest first, found nothing");
    std::vector<Params> items = p.sub_list("levels");
    if (p.has("levels") && items.empty()) p.add_error("levels", "expected at least one level, found an empty list");
    for (size_t i = 0; i < items.size(); ++i) {
        Params& l = items[i];
        FrontLevel v;
        v.name = l.get<std::string>("name", "");
        v.knobs.render_scale = l.get("render_scale", 1.0f, Range<float>{0.05f, 1.0f});
        v.knobs.supersample = l.get("supersample", 1, Range<int>{1, 4});
        if (!l.has("cpu_ms")) l.add_error("cpu_ms", "required: the level's measured CPU ms per frame");
        v.cpu_ms = l.get("cpu_ms", 0.0, Range<double>{1e-6, 1e6});
        v.frame_ms = l.get("frame_ms", 0.0, Range<double>{0.0, 1e6});
        if (!l.has("error")) l.add_error("error", "required: the level's measured error (MSE)");
        v.error = l.get("error", 0.0, Range<double>{0.0, 1e6});
        if (i > 0) {
            const FrontLevel& prev = f.levels.back();
            if (!(v.cpu_ms > prev.cpu_ms))
                l.add_error("cpu_ms", fmt::format("expected more than the level before ({} ms): levels go "
                                                  "cheapest first, found {}", prev.cpu_ms, v.cpu_ms));
            if (!(v.error < prev.error))
                l.add_error("error", fmt::format("expected less than the level before ({}): a front level "
                                                 "is more accurate than every cheaper one, found {}",
                                                 prev.error, v.error));
        }
        f.levels.push_back(v);
    }
    return p.result(f);
}

}  // namespace

Result<Front> load_front(const std::string& path) { return parse(Params::from_file(path)); }

Result<Front> parse_front(std::string_view yaml, const std::string& source_name) {
    return parse(Params::from_string(yaml, source_name));
}

std::string level_label(const FrontLevel& l) {
    if (!l.name.empty()) return l.name;
    return fmt::format("scale {:g} ss {}", l.knobs.render_scale, l.knobs.supersample);
}

Governor::Governor(Front front, GovernorOptions opt, int start_level)
    : front_(std::move(front)), opt_(opt) {
    const int n = std::max<int>(1, int(front_.levels.size()));
    if (front_.levels.empty()) front_.levels.push_back(FrontLevel{"", {}, 0.0, 1.0, 0.0});
    level_ = std::clamp(start_level, 0, n - 1);
    barred_until_.assign(size_t(n), 0);
    failures_.assign(size_t(n), 0);
    for (int i = 0; i + 1 < n; ++i)
        step_ratio_.push_back(front_.levels[size_t(i + 1)].cpu_ms / front_.levels[size_t(i)].cpu_ms);
}

double Governor::predict(int to) const {
    double r = 1.0;
    for (int i = level_; i < to; ++i) r *= step_ratio_[size_t(i)];
    for (int i = to; i < level_; ++i) r /= step_ratio_[size_t(i)];
    return smoothed_ms_ * r;
}

void Governor::learn_step_ratio(double upper_ms) {
    // An up-step is taken only after a steady stretch, so the level below (just before) and this
    // one (its first judged frames) are measured under about the same load: their ratio is this
    // machine's, not the front's. Down-steps teach nothing: they come with a change of load, which
    // would be read as the levels' ratio. The measured ratio stays within 2x of the front's either
    // way (the front orders and spaces the levels; a load change inside the window cannot undo it).
    if (from_level_ < 0) return;
    const size_t lo = size_t(from_level_);
    if (from_ms_ > 0 && upper_ms > 0) {
        const double front = front_.levels[lo + 1].cpu_ms / front_.levels[lo].cpu_ms;
        step_ratio_[lo] = std::clamp(upper_ms / from_ms_, std::max(1.0, 0.5 * front), 2.0 * front);
    }
    from_level_ = -1;
}

void Governor::set_level(int to, Change c, double left_ms) {
    from_level_ = c == Change::kUp && to == level_ + 1 ? level_ : -1;
    from_ms_ = left_ms;
    level_ = to;
    last_change_ = c;
    since_change_ = 0;
    judged_ = 0;
    over_run_ = 0;
}

Governor::Decision Governor::update(double frame_ms) {
    ++frame_;
    ++since_change_;
    last_ms_ = frame_ms;
    Decision d;
    d.level = level_;
    if (!std::isfinite(frame_ms) || frame_ms < 0) return d;
    if (since_change_ <= opt_.settle) return d;  // the change's own re-trace
    smoothed_ms_ = judged_ == 0 ? frame_ms : (1.0 - opt_.smoothing) * smoothed_ms_ + opt_.smoothing * frame_ms;
    ++judged_;
    if (judged_ == opt_.learn_after) learn_step_ratio(smoothed_ms_);
    if (frame_ms > opt_.budget_ms) {
        run_min_ms_ = over_run_ == 0 ? frame_ms : std::min(run_min_ms_, frame_ms);
        ++over_run_;
    } else {
        over_run_ = 0;
    }
    const double budget = opt_.budget_ms;

    if (over_run_ >= opt_.down_after && level_ > 0) {
        // The smoothed time lags a sudden load; the fastest of the frames over budget in a row is
        // the better estimate of the level's present cost then.
        const double now_ms = std::max(smoothed_ms_, run_min_ms_);
        const double scale = smoothed_ms_ > 0 ? now_ms / smoothed_ms_ : 1.0;
        // An up-step that does not fit is measured by the frames that show it (fewer than learn_after).
        learn_step_ratio(now_ms);
        int to = 0;
        for (int j = level_ - 1; j >= 0; --j)
            if (predict(j) * scale <= opt_.down_target * budget) {
                to = j;
                break;
            }
        // An up-step that did not hold: bar the level it went to for a while (longer each time).
        if (last_change_ == Change::kUp && judged_ <= opt_.up_after) {
            int& fails = failures_[size_t(level_)];
            fails = std::min(fails + 1, 5);
            barred_until_[size_t(level_)] = frame_ + int64_t(opt_.retry_after) * (int64_t(1) << (fails - 1));
        }
        d.why = fmt::format("{} frames over the {:.1f} ms budget (smoothed {:.1f} ms at level {}); level {} "
                            "predicted {:.1f} ms", over_run_, budget, smoothed_ms_, level_, to,
                            predict(to) * scale);
        set_level(to, Change::kDown, now_ms);
        d.level = to;
        d.change = Change::kDown;
        return d;
    }
    if (level_ < top() && judged_ >= opt_.up_after && frame_ >= barred_until_[size_t(level_ + 1)]) {
        const double next = predict(level_ + 1);
        if (next <= opt_.up_margin * budget) {
            // The level held long enough since the last up-step into it: forgive its failures.
            if (last_change_ == Change::kUp) failures_[size_t(level_)] = 0;
            d.why = fmt::format("smoothed {:.1f} ms at level {} over {} frames; level {} predicted {:.1f} ms, under "
                                "{:.0f} % of the {:.1f} ms budget", smoothed_ms_, level_, judged_, level_ + 1, next,
                                100.0 * opt_.up_margin, budget);
            set_level(level_ + 1, Change::kUp, smoothed_ms_);
            d.level = level_;
            d.change = Change::kUp;
            return d;
        }
    }
    return d;
}

std::string Governor::status() const {
    return fmt::format("quality {}/{} ({}): {:.1f} ms of {:.1f} (last {:.1f})", level_, top(),
                       level_label(front_.levels[size_t(level_)]), smoothed_ms_, opt_.budget_ms, last_ms_);
}

ViewCamera resized_view(const ViewCamera& v, int width, int height) {
    ViewCamera c = v;
    const float sx = float(width) / float(v.width), sy = float(height) / float(v.height);
    c.width = width;
    c.height = height;
    c.fx = v.fx * sx;
    c.cx = v.cx * sx;
    c.fy = v.fy * sy;
    c.cy = v.cy * sy;
    return c;
}

int render_size(int size, float scale) {
    if (scale >= 1.0f) return size;
    return std::clamp(int(std::lround(float(size) * scale)), std::min(size, 8), size);
}

void resample_view(const Image3& radiance, const std::vector<uint8_t>& coverage, int width, int height,
                   Image3& out_radiance, std::vector<uint8_t>& out_coverage) {
    if (out_radiance.width != width || out_radiance.height != height) out_radiance = Image3(width, height);
    out_coverage.assign(size_t(width) * size_t(height), 0);
    ImageF cov(radiance.width, radiance.height);
    for (size_t i = 0; i < cov.px.size(); ++i) cov.px[i] = float(coverage[i]);
    const float sx = float(radiance.width) / float(width), sy = float(radiance.height) / float(height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float u = (float(x) + 0.5f) * sx, v = (float(y) + 0.5f) * sy;
            out_radiance.at(x, y) = sample_bilinear(radiance, u, v);
            out_coverage[size_t(y) * size_t(width) + size_t(x)] =
                uint8_t(std::clamp(std::lround(sample_bilinear(cov, u, v)), 0L, 255L));
        }
}

}  // namespace holo::rt
