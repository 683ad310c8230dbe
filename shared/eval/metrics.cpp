#include "shared/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "shared/core/check.hpp"

namespace holo::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

float srgb_encode(float x) {
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

bool inside(const cv::Mat& mask, int v, int u) { return mask.empty() || mask.at<uint8_t>(v, u) != 0; }

void check_same(const cv::Mat& a, const cv::Mat& b, int type, const char* what) {
    HOLO_CHECK(a.type() == type && b.type() == type, "%s: expected type %d, got %d and %d", what,
               type, a.type(), b.type());
    HOLO_CHECK(a.size() == b.size(), "%s: sizes differ (%dx%d vs %dx%d)", what, a.cols, a.rows,
               b.cols, b.rows);
}

void check_mask(const cv::Mat& mask, const cv::Mat& like, const char* what) {
    if (mask.empty()) return;
    HOLO_CHECK(mask.type() == CV_8UC1 && mask.size() == like.size(),
               "%s: mask must be CV_8UC1 %dx%d (got type %d, %dx%d)", what, like.cols, like.rows,
               mask.type(), mask.cols, mask.rows);
}

double ratio(size_t num, size_t den) { return den == 0 ? kNaN : double(num) / double(den); }

}  // namespace

cv::Mat to_display(const cv::Mat& linear, float exposure) {
    HOLO_CHECK(linear.type() == CV_32FC3, "to_display: expected CV_32FC3, got %d", linear.type());
    cv::Mat out(linear.size(), CV_32FC3);
    for (int v = 0; v < linear.rows; ++v) {
        const auto* src = linear.ptr<cv::Vec3f>(v);
        auto* dst = out.ptr<cv::Vec3f>(v);
        for (int u = 0; u < linear.cols; ++u) {
            for (int c = 0; c < 3; ++c) {
                float x = src[u][c] * exposure;
                x = std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f;
                dst[u][c] = srgb_encode(x);
            }
        }
    }
    return out;
}

cv::Mat to_8bit(const cv::Mat& display) {
    HOLO_CHECK(display.type() == CV_32FC3, "to_8bit: expected CV_32FC3, got %d", display.type());
    cv::Mat out;
    display.convertTo(out, CV_8UC3, 255.0);  // saturating, rounds to nearest
    return out;
}

cv::Mat view_sheet(const std::vector<std::vector<cv::Mat>>& rows, int scale) {
    std::vector<cv::Mat> lines;
    for (const auto& row : rows) {
        std::vector<cv::Mat> cells;
        for (const cv::Mat& c : row) {
            cv::Mat rgb;
            if (c.type() == CV_8UC1)
                cv::cvtColor(c, rgb, cv::COLOR_GRAY2RGB);
            else
                rgb = to_8bit(to_display(c));
            cells.push_back(rgb);
        }
        cv::Mat line;
        cv::hconcat(cells, line);
        lines.push_back(line);
    }
    cv::Mat all, bgr;
    cv::vconcat(lines, all);
    cv::cvtColor(all, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, bgr, {}, scale, scale, cv::INTER_NEAREST);
    return bgr;
}

cv::Mat dynamic_region(const cv::Mat& gt, const cv::Mat& gt_static, const cv::Mat& coverage,
                       float threshold) {
    check_same(gt, gt_static, CV_32FC3, "dynamic_region");
    check_mask(coverage, gt, "dynamic_region");
    cv::Mat out(gt.size(), CV_8UC1, cv::Scalar(0));
    const float t2 = threshold * threshold;
    for (int v = 0; v < gt.rows; ++v) {
        const auto* a = gt.ptr<cv::Vec3f>(v);
        const auto* b = gt_static.ptr<cv::Vec3f>(v);
        auto* m = out.ptr<uint8_t>(v);
        for (int u = 0; u < gt.cols; ++u) {
            if (!inside(coverage, v, u)) continue;
            cv::Vec3f d = a[u] - b[u];
            if (d.dot(d) >= t2) m[u] = 255;
        }
    }
    return out;
}

RegionError mse_in_region(const cv::Mat& image, const cv::Mat& reference, const cv::Mat& mask) {
    check_same(image, reference, CV_32FC3, "mse_in_region");
    check_mask(mask, image, "mse_in_region");
    RegionError r;
    for (int v = 0; v < image.rows; ++v) {
        const auto* a = image.ptr<cv::Vec3f>(v);
        const auto* b = reference.ptr<cv::Vec3f>(v);
        for (int u = 0; u < image.cols; ++u) {
            if (!inside(mask, v, u)) continue;
            cv::Vec3d d = cv::Vec3d(a[u]) - cv::Vec3d(b[u]);
            r.sum_sq += d.dot(d);
            ++r.pixels;
        }
    }
    r.mse = r.pixels ? r.sum_sq / double(r.pixels) : kNaN;
    return r;
}

cv::Mat squared_error_image(const cv::Mat& image, const cv::Mat& reference) {
    check_same(image, reference, CV_32FC3, "squared_error_image");
    cv::Mat out(image.size(), CV_32FC1);
    for (int v = 0; v < image.rows; ++v) {
        const auto* a = image.ptr<cv::Vec3f>(v);
        const auto* b = reference.ptr<cv::Vec3f>(v);
        auto* o = out.ptr<float>(v);
        for (int u = 0; u < image.cols; ++u) {
            cv::Vec3f d = a[u] - b[u];
            o[u] = d.dot(d);
        }
    }
    return out;
}

RegionError pool(std::span<const RegionError> parts) {
    RegionError r;
    for (const auto& p : parts) {
        r.sum_sq += p.sum_sq;
        r.pixels += p.pixels;
    }
    r.mse = r.pixels ? r.sum_sq / double(r.pixels) : kNaN;
    return r;
}

void TemporalMse::add(const cv::Mat& depth_m, const cv::Mat& mask) {
    HOLO_CHECK(depth_m.type() == CV_32FC1, "TemporalMse: depth must be CV_32FC1, got %d",
               depth_m.type());
    check_mask(mask, depth_m, "TemporalMse");
    if (!prev_depth_.empty()) {
        HOLO_CHECK(prev_depth_.size() == depth_m.size(), "TemporalMse: frame size changed");
        double sum = 0.0;
        size_t n = 0;
        for (int v = 0; v < depth_m.rows; ++v) {
            const float* a = depth_m.ptr<float>(v);
            const float* b = prev_depth_.ptr<float>(v);
            for (int u = 0; u < depth_m.cols; ++u) {
                if (!(a[u] > 0.0f) || !(b[u] > 0.0f)) continue;
                if (!inside(mask, v, u) || !inside(prev_mask_, v, u)) continue;
                double d_cm = (double(a[u]) - double(b[u])) * 100.0;
                sum += d_cm * d_cm;
                ++n;
            }
        }
        if (n == 0) {
            ++skipped_;
            last_ = kNaN;
        } else {
            last_ = sum / double(n);
            sum_ += last_;
            ++pairs_;
        }
    }
    depth_m.copyTo(prev_depth_);
    if (mask.empty()) prev_mask_.release(); else mask.copyTo(prev_mask_);
}

void TemporalMse::break_sequence() {
    prev_depth_.release();
    prev_mask_.release();
}

double TemporalMse::mse_prime_cm2() const { return pairs_ ? sum_ / double(pairs_) : kNaN; }

double DepthAccuracy::rmse_m() const {
    return filled_pixels ? std::sqrt(sum_sq_m2 / double(filled_pixels)) : kNaN;
}
double DepthAccuracy::fill_rate() const { return ratio(filled_pixels, reference_pixels); }
double DepthAccuracy::frac_within_1cm() const { return ratio(within_1cm, filled_pixels); }
double DepthAccuracy::frac_within_2cm() const { return ratio(within_2cm, filled_pixels); }
double DepthAccuracy::frac_within_5cm() const { return ratio(within_5cm, filled_pixels); }

DepthAccuracy& DepthAccuracy::operator+=(const DepthAccuracy& o) {
    reference_pixels += o.reference_pixels;
    filled_pixels += o.filled_pixels;
    sum_sq_m2 += o.sum_sq_m2;
    within_1cm += o.within_1cm;
    within_2cm += o.within_2cm;
    within_5cm += o.within_5cm;
    return *this;
}

DepthAccuracy depth_accuracy(const cv::Mat& estimate_m, const cv::Mat& gt_m, const cv::Mat& mask) {
    check_same(estimate_m, gt_m, CV_32FC1, "depth_accuracy");
    check_mask(mask, gt_m, "depth_accuracy");
    DepthAccuracy r;
    for (int v = 0; v < gt_m.rows; ++v) {
        const float* e = estimate_m.ptr<float>(v);
        const float* g = gt_m.ptr<float>(v);
        for (int u = 0; u < gt_m.cols; ++u) {
            if (!inside(mask, v, u) || !(g[u] > 0.0f)) continue;
            ++r.reference_pixels;
            if (!(e[u] > 0.0f)) continue;
            ++r.filled_pixels;
            double err = std::abs(double(e[u]) - double(g[u]));
            r.sum_sq_m2 += err * err;
            // Tolerances inclusive, with a float-representation margin so 0.01 m counts as 1 cm.
            r.within_1cm += err <= 0.01 + 1e-7;
            r.within_2cm += err <= 0.02 + 1e-7;
            r.within_5cm += err <= 0.05 + 1e-7;
        }
    }
    return r;
}

TimingStats timing_stats(std::span<const double> ms) {
    TimingStats s;
    std::vector<double> v;
    for (double x : ms)
        if (std::isfinite(x)) v.push_back(x);
    s.count = v.size();
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    auto quantile = [&](double q) {
        double pos = q * double(v.size() - 1);
        size_t lo = size_t(std::floor(pos));
        size_t hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (v[hi] - v[lo]) * (pos - double(lo));
    };
    s.median_ms = quantile(0.5);
    s.p95_ms = quantile(0.95);
    s.max_ms = v.back();
    return s;
}

std::vector<size_t> pareto_front(std::span<const TradeoffPoint> points) {
    std::vector<size_t> order;
    for (size_t i = 0; i < points.size(); ++i)
        if (std::isfinite(points[i].time_ms) && std::isfinite(points[i].error)) order.push_back(i);
    // By time, then error, then index: a sweep over this order keeps a point exactly when its
    // error is strictly below every earlier (not slower) point's.
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (points[a].time_ms != points[b].time_ms) return points[a].time_ms < points[b].time_ms;
        if (points[a].error != points[b].error) return points[a].error < points[b].error;
        return a < b;
    });
    std::vector<size_t> front;
    double best = std::numeric_limits<double>::infinity();
    for (size_t i : order) {
        if (points[i].error < best) {
            front.push_back(i);
            best = points[i].error;
        }
    }
    return front;
}

std::optional<double> interpolate_loglog(std::span<const double> xs, std::span<const double> ys,
                                         double x) {
    HOLO_CHECK(xs.size() == ys.size(), "interpolate_loglog: %zu xs vs %zu ys", xs.size(), ys.size());
    if (xs.empty() || !(x > 0.0) || x < xs.front() || x > xs.back()) return std::nullopt;
    for (size_t i = 0; i < xs.size(); ++i)
        if (!(xs[i] > 0.0) || !(ys[i] > 0.0)) return std::nullopt;
    if (xs.size() == 1) return ys[0];
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
        if (x > xs[i + 1]) continue;
        if (xs[i + 1] == xs[i]) return ys[i];
        double t = (std::log(x) - std::log(xs[i])) / (std::log(xs[i + 1]) - std::log(xs[i]));
        return std::exp(std::log(ys[i]) + t * (std::log(ys[i + 1]) - std::log(ys[i])));
    }
    return ys.back();
}

std::optional<double> McptComparison::speedup() const {
    if (!mcpt_time_at_our_mse_ms || !(our_time_ms > 0.0)) return std::nullopt;
    return *mcpt_time_at_our_mse_ms / our_time_ms;
}

std::optional<double> McptComparison::mse_ratio() const {
    if (!mcpt_mse_at_our_time || !(our_mse > 0.0)) return std::nullopt;
    return *mcpt_mse_at_our_time / our_mse;
}

McptComparison compare_to_mcpt(double our_time_ms, double our_mse,
                               std::span<const TradeoffPoint> mcpt) {
    McptComparison c;
    c.our_time_ms = our_time_ms;
    c.our_mse = our_mse;
    std::vector<TradeoffPoint> pts;
    for (const auto& p : mcpt)
        if (p.time_ms > 0.0 && p.error > 0.0 && std::isfinite(p.time_ms) && std::isfinite(p.error))
            pts.push_back(p);
    if (pts.empty()) return c;
    std::sort(pts.begin(), pts.end(),
              [](const TradeoffPoint& a, const TradeoffPoint& b) { return a.time_ms < b.time_ms; });
    std::vector<double> t, e;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : pts) {
        best = std::min(best, p.error);
        if (!t.empty() && p.time_ms == t.back()) {
            e.back() = best;
            continue;
        }
        t.push_back(p.time_ms);
        e.push_back(best);
    }
    c.mcpt_mse_at_our_time = interpolate_loglog(t, e, our_time_ms);
    // Invert the (non-increasing) error curve: the first segment that brackets our_mse.
    for (size_t i = 0; i + 1 < t.size(); ++i) {
        if (!(e[i] >= our_mse && e[i + 1] <= our_mse)) continue;
        if (e[i] == e[i + 1]) {
            c.mcpt_time_at_our_mse_ms = t[i];
        } else {
            double s = (std::log(our_mse) - std::log(e[i])) / (std::log(e[i + 1]) - std::log(e[i]));
            c.mcpt_time_at_our_mse_ms = std::exp(std::log(t[i]) + s * (std::log(t[i + 1]) - std::log(t[i])));
        }
        break;
    }
    if (!c.mcpt_time_at_our_mse_ms && t.size() == 1 && e[0] == our_mse) c.mcpt_time_at_our_mse_ms = t[0];
    return c;
}

SeriesSummary summarize(std::span<const double> series) {
    SeriesSummary s;
    double sum = 0.0;
    for (double x : series) {
        if (!std::isfinite(x)) continue;
        sum += x;
        s.max = s.finite ? std::max(s.max, x) : x;
        ++s.finite;
    }
    s.mean = s.finite ? sum / double(s.finite) : kNaN;
    if (!s.finite) s.max = kNaN;
    return s;
}

std::optional<size_t> frames_until_settled(std::span<const double> series, size_t from,
                                           double threshold, size_t hold) {
    HOLO_CHECK(hold > 0, "frames_until_settled: hold must be > 0");
    size_t run = 0;
    for (size_t i = from; i < series.size(); ++i) {
        if (std::isfinite(series[i]) && series[i] <= threshold) {
            if (++run == hold) return i + 1 - hold - from;
        } else {
            run = 0;
        }
    }
    return std::nullopt;
}

}  // namespace holo::eval
