#pragma once

// A Duffing oscillator under multisine excitation: the nonlinear-feedback benchmark of NARX and
// nonlinear state-space identification (issue 17). The cubic spring acts on the oscillator's own
// deflection, inside its feedback loop, where no block-oriented model can put it:
//
//   m·ẍ + c·ẋ + k·x + k3·x³ = u(t),   y = x + v,
//
// integrated by derrick's RK4 (sim/rk4.h) with `substeps` steps per sample, the input held over
// each sample (zero-order hold), the output sampled and measurement noise v ~ N(0, noise²) added.
// The input is a random-phase multisine, flat in amplitude over [f_low, f_high], its RMS `rms`.

#include <vector>

namespace derrick::identification {

struct DuffingSpec {
  double mass = 1.0;           ///< kg
  double damping = 0.4;        ///< N·s/m
  double stiffness = 4.0;      ///< N/m (linear natural frequency √(k/m) = 2 rad/s)
  double cubic = 4.0;          ///< N/m³
  double sample_time = 0.1;    ///< s
  int substeps = 10;           ///< RK4 steps per sample
  int samples = 10000;
  double f_low = 0.01, f_high = 1.0;  ///< Hz, the multisine's band
  double rms = 2.0;            ///< N, the input's RMS
  double noise = 0.0;          ///< m, the output noise's standard deviation
  unsigned seed = 1;           ///< the multisine's phases and the noise
};

struct DuffingRecord {
  std::vector<double> u;       ///< N
  std::vector<double> y;       ///< m, with noise
  std::vector<double> y_clean; ///< m, without
};

/// Throws InputError for non-positive mass, sample time, samples, substeps, RMS, or a band outside
/// (0, Nyquist).
DuffingRecord SimulateDuffing(const DuffingSpec& spec);

}  // namespace derrick::identification
