#pragma once
// The One-Euro filter (Casiez, Roussel, Vogel, CHI 2012): a first-order low-pass whose cutoff
// rises with speed, so a still head is smoothed hard (no jitter in the rendered reflections)
// while a moving head lags little. Pure; per axis of a 3-D point.

#include <array>
#include <cmath>

namespace holo::eye {

struct OneEuroParams {
    double min_cutoff_hz = 1.0;   ///< cutoff at rest: lower = smoother, more lag
    double beta = 4.0;            ///< cutoff growth (Hz) per m/s of speed
    double d_cutoff_hz = 1.0;     ///< cutoff of the speed estimate
};

class OneEuroFilter3 {
public:
    explicit OneEuroFilter3(OneEuroParams p = {}) : p_(p) {}

    /// Filters `x` observed at time `t_s` (seconds, increasing). The first sample passes through.
    std::array<double, 3> filter(const std::array<double, 3>& x, double t_s) {
        if (!init_ || t_s <= t_prev_) {
            // A non-increasing clock (replay restart) resets rather than dividing by zero.
            init_ = true;
            x_prev_ = x;
            dx_prev_ = {0, 0, 0};
            t_prev_ = t_s;
            return x;
        }
        const double dt = t_s - t_prev_;
        t_prev_ = t_s;
        const double ad = alpha(p_.d_cutoff_hz, dt);
        double speed2 = 0;
        for (int i = 0; i < 3; ++i) {
            const double dx = (x[i] - x_prev_[i]) / dt;
            dx_prev_[i] = ad * dx + (1 - ad) * dx_prev_[i];
            speed2 += dx_prev_[i] * dx_prev_[i];
        }
        const double a = alpha(p_.min_cutoff_hz + p_.beta * std::sqrt(speed2), dt);
        for (int i = 0; i < 3; ++i) x_prev_[i] = a * x[i] + (1 - a) * x_prev_[i];
        return x_prev_;
    }
    void reset() { init_ = false; }
    bool initialised() const { return init_; }

private:
    static double alpha(double cutoff_hz, double dt) {
        const double tau = 1.0 / (2 * M_PI * cutoff_hz);
        return 1.0 / (1.0 + tau / dt);
    }
    OneEuroParams p_;
    bool init_ = false;
    double t_prev_ = 0;
    std::array<double, 3> x_prev_{}, dx_prev_{};
};

}  // namespace holo::eye
