#pragma once

// Gain and phase margins of an open loop L (MATLAB `margin` semantics), for a negative-feedback
// loop 1/(1 + L):
//
//   phase crossover ωpc: ∠L(jωpc) = −180° (mod 360°);  gain margin GM = −20·log10|L(jωpc)| dB,
//   gain crossover ωgc:  |L(jωgc)| = 1;                 phase margin PM = 180° + ∠L(jωgc), in (−180°, 180°].
//
// When L crosses several times, the margins reported are the smallest ones: the gain margin
// nearest 0 dB and the phase margin nearest 0°, each with its own crossover frequency, as
// `margin` does. No phase crossover gives GM = +inf; no gain crossover gives PM = +inf; the
// crossover frequency is then NaN.
//
//   const StabilityMargins m = Margins(k * g);
//   if (m.gain_margin_db < 6.0 || m.phase_margin_deg < 45.0) { ... }
//
// Method: L is evaluated on a dense logarithmic grid (MarginOptions), every sign change of log|L|
// (gain) and of Im L with Re L < 0 (phase, so no unwrapping is involved) between neighbouring points
// is located, and each is refined by bisection in log ω to a relative width of 1e-12. A crossing
// that enters and leaves between two grid points is missed, so the grid must resolve the
// sharpest resonance of L; 200 points per decade resolves damping ratios down to about 0.01.
//
// Margins say nothing about closed-loop stability when L itself is unstable (Nyquist's criterion
// then needs encirclements); check the closed-loop poles as well (Feedback(L).Poles()).

#include <complex>
#include <functional>
#include <limits>
#include <utility>

#include "derrick/lti/transfer_function.h"

namespace derrick::lti {

struct StabilityMargins {
  double gain_margin_db = std::numeric_limits<double>::infinity();
  double phase_crossover = std::numeric_limits<double>::quiet_NaN();  ///< ωpc, rad/s
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double gain_crossover = std::numeric_limits<double>::quiet_NaN();  ///< ωgc, rad/s
};

struct MarginOptions {
  /// Grid limits, rad/s. 0 means automatic: two decades beyond the smallest and largest nonzero
  /// pole and zero magnitudes and beyond the frequencies where the low- and high-frequency
  /// asymptotes of |L| reach 1, capped at the Nyquist frequency for a discrete L.
  double min_frequency = 0.0;
  double max_frequency = 0.0;
  int points_per_decade = 200;
};

/// Margins of a transfer function L (continuous, or discrete with ω up to π/h).
StabilityMargins Margins(const TransferFunction& loop, const MarginOptions& options = {});

/// Margins of a loop given as its frequency response ω ↦ L(jω), for loops better evaluated as a
/// product of factors than expanded into one polynomial ratio. The grid limits are required here
/// (options.min_frequency > 0, options.max_frequency above it); InputError otherwise.
StabilityMargins Margins(const std::function<std::complex<double>(double)>& loop_at, const MarginOptions& options);

/// The automatic grid limits of MarginOptions for L, as {min, max} in rad/s.
std::pair<double, double> AutomaticFrequencyRange(const TransferFunction& loop);

}  // namespace derrick::lti
