#include "shared/eval/progress.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <unistd.h>

namespace holo::eval {

std::string format_duration(double s) {
    if (!std::isfinite(s) || s < 0) return "?";
    long t = std::lround(s);
    if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
    if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
    return fmt::format("{}s", t);
}

void Progress::add_job(const std::string& kind, double units, double prior_units_per_s) {
    Kind& k = kinds_[kind];
    k.pending_units += units;
    k.prior_rate = prior_units_per_s;
    ++total_jobs_;
}

void Progress::start(const std::string& kind, double units, const std::string& label) {
    kind_ = kind;
    units_ = units;
    label_ = label;
    fraction_ = 0.0;
    job_t0_ = std::chrono::steady_clock::now();
    draw(false);
}

void Progress::update(double fraction) {
    fraction_ = std::clamp(fraction, 0.0, 1.0);
    draw(false);
}

void Progress::finish() {
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - job_t0_).count();
    Kind& k = kinds_[kind_];
    k.pending_units = std::max(0.0, k.pending_units - units_);
    k.done_units += units_;
    k.done_s += s;
    ++done_jobs_;
    fraction_ = 0.0;
    units_ = 0.0;
    draw(true);
}

double Progress::elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

double Progress::eta_s() const {
    double s = 0.0;
    for (const auto& [name, k] : kinds_) {
        double pending = k.pending_units;
        if (name == kind_) pending -= units_ * fraction_;
        s += std::max(0.0, pending) / std::max(1e-9, k.rate());
    }
    return s;
}

void Progress::draw(bool final_line) {
    if (!tty_checked_) {
        tty_ = ::isatty(STDERR_FILENO);
        tty_checked_ = true;
    }
    if (!tty_ && !final_line) return;
    const int width = 30;
    double frac = total_jobs_ ? (done_jobs_ + fraction_) / double(total_jobs_) : 1.0;
    int filled = int(std::lround(frac * width));
    std::string bar(size_t(filled), '#');
    bar.resize(size_t(width), '.');
    std::string line = fmt::format("eval [{}] {}/{} jobs  {}  elapsed {}  left ~{}", bar, done_jobs_,
                                   total_jobs_, label_, format_duration(elapsed_s()),
                                   format_duration(eta_s()));
    if (tty_)
        std::fprintf(stderr, "\r%-110s%s", line.c_str(), final_line && done_jobs_ == total_jobs_ ? "\n" : "");
    else
        std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
}

}  // namespace holo::eval
