#pragma once

#include <cmath>
#include <vector>

#include "derrick/input_error.h"

namespace derrick::metrics {

/// Performance measures (5.83)–(5.87) of one error signal (and one control effort).
struct Performance {
  double ise = 0;   ///< (5.83) ∫ e² dt
  double iae = 0;   ///< (5.84) ∫ |e| dt
  double itae = 0;  ///< (5.85) ∫ t·|e| dt
  double rmse = 0;  ///< (5.86) sqrt(∫ e² dt / T): the RMS of e over the window T
  double rms_effort = 0;  ///< (5.87) sqrt(∫ τ² dt / T)
  double duration = 0;    ///< T, s
};

/// Accumulates (5.83)–(5.87) online, one sample at a time, by the rectangle rule with the sample
/// spacing h (the controller sample time in a simulation). This is the discretisation Simulink's
/// fixed-step integrator applies to the thesis's integrals. It allocates nothing.
///
/// (5.86) and (5.87) print ∫ e²/n dt with n the number of samples; read as the mean square over
/// the window that is ISE/T, which is what both compute (docs/models.md).
class PerformanceAccumulator final {
 public:
  void Add(double t, double error, double effort, double h) {
    ise_ += error * error * h;
    iae_ += std::abs(error) * h;
    itae_ += t * std::abs(error) * h;
    effort_sq_ += effort * effort * h;
    duration_ += h;
  }
  Performance Result() const {
    Performance p;
    p.ise = ise_;
    p.iae = iae_;
    p.itae = itae_;
    p.duration = duration_;
    p.rmse = duration_ > 0 ? std::sqrt(ise_ / duration_) : 0.0;
    p.rms_effort = duration_ > 0 ? std::sqrt(effort_sq_ / duration_) : 0.0;
    return p;
  }

 private:
  double ise_ = 0, iae_ = 0, itae_ = 0, effort_sq_ = 0, duration_ = 0;
};

/// (5.83)–(5.87) on logged, uniformly spaced samples t, e (and effort τ, may be empty), over
/// [t_from, t_to]. Sample k weighs h = t[1] − t[0] (rectangle rule, as the accumulator).
/// Throws InputError on mismatched lengths, fewer than 2 samples, or non-uniform time.
Performance ComputePerformance(const std::vector<double>& t, const std::vector<double>& error,
                               const std::vector<double>& effort, double t_from = -INFINITY,
                               double t_to = INFINITY);

}  // namespace derrick::metrics
