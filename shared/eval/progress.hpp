#pragma once
// The driver's progress bar with an estimate of the time left. Work is a list of jobs, each with
// an estimated cost in "units" of its kind (rays for the path tracer, frames x pixels for the
// graph); the rate of each kind is learned from the jobs of that kind that finished, so the
// estimate improves as the run goes. Draws one line on stderr (\r, no scrolling) when stderr is a
// terminal, otherwise one line per finished job.
//
// Thread-safety: one thread.

#include <chrono>
#include <cstdio>
#include <map>
#include <string>

namespace holo::eval {

class Progress {
public:
    /// `prior_units_per_s`: the rate assumed for a kind before one of its jobs finished.
    void add_job(const std::string& kind, double units, double prior_units_per_s);
    /// A job of `kind` starts (label shown on the bar).
    void start(const std::string& kind, double units, const std::string& label);
    /// Part of the running job is done (0..1), for long jobs.
    void update(double fraction);
    /// The running job finished.
    void finish();
    /// Seconds left by the current estimate.
    double eta_s() const;
    double elapsed_s() const;
    int done() const { return done_jobs_; }
    int total() const { return total_jobs_; }

private:
    struct Kind {
        double pending_units = 0.0;  ///< not yet finished
        double done_units = 0.0;
        double done_s = 0.0;
        double prior_rate = 1.0;
        double rate() const { return done_s > 0.5 ? done_units / done_s : prior_rate; }
    };
    void draw(bool final_line);
    std::map<std::string, Kind> kinds_;
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point job_t0_;
    std::string kind_, label_;
    double units_ = 0.0, fraction_ = 0.0;
    int done_jobs_ = 0, total_jobs_ = 0;
    bool tty_ = false, tty_checked_ = false;
};

/// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace holo::eval
