#pragma once

// Bode data of a transfer function (MATLAB `bode`): magnitude in dB and unwrapped phase in degrees
// over a frequency grid, usually logarithmic.
//
//   const FrequencyResponse r = Bode(g, LogSpace(1e-2, 1e2, 401));
//   // r.magnitude_db[i] = 20·log10|G(jωi)|, r.phase_deg[i] = ∠G(jωi), continuous across the grid
//
// For a discrete function the response is G(e^{jωh}); frequencies above the Nyquist frequency π/h
// alias and are rejected (InputError).
//
// The phase is unwrapped: a jump of more than 180° between neighbouring points is taken as a
// wrap and undone, so the grid must be dense enough that the true phase moves less than 180° between
// points (lightly damped resonances need many points). The branch of the first point is the one
// closest to −90°·(poles − zeros at s = 0, or at z = 1), so 1/s³ starts at −270°, not +90°.

#include <complex>
#include <vector>

#include "derrick/lti/transfer_function.h"

namespace derrick::lti {

struct FrequencyResponse {
  std::vector<double> omega;         ///< rad/s
  std::vector<double> magnitude_db;  ///< 20·log10|G|
  std::vector<double> phase_deg;     ///< ∠G, unwrapped
  std::vector<std::complex<double>> value;  ///< G itself
};

/// `points` frequencies from `first` to `last` (both included), equally spaced in log ω. Throws
/// InputError unless 0 < first < last and points ≥ 2.
std::vector<double> LogSpace(double first, double last, int points);

/// The response of g at every ω of `omega` (ascending, positive). Throws InputError for a
/// non-positive or descending frequency, or one above the Nyquist frequency of a discrete g.
FrequencyResponse Bode(const TransferFunction& g, const std::vector<double>& omega);

/// Unwraps a sequence of phases in degrees in place: adds multiples of 360° so that neighbours
/// differ by at most 180°. The first value is left as it is.
void UnwrapDegrees(std::vector<double>& phase_deg);

}  // namespace derrick::lti
