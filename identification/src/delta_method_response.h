#pragma once

// The frequency response of a fitted linear model with the standard deviations of its magnitude
// and phase by the delta method (MATLAB's bode with showConfidence): at each frequency the model
// gives G(e^{jωT}) and its gradient ∂G/∂θ over the covariance's parameters, and
//   ∂|G| = Re(conj(G)·∂G)/|G|,  ∂arg G = Im(conj(G)·∂G)/|G|²,  var = gᵀΣg.
// Shared by the OE and the state-space models, which differ only in how G and ∂G are formed.

#include <complex>
#include <functional>
#include <vector>

#include "derrick/identification/oe_uncertainty.h"

namespace derrick::identification::internal {

/// `response(w, g, dg)`: at the normalised frequency w = ωT (rad per sample), G and ∂G/∂θ_i for
/// every row i of `covariance` (dg is sized for it). Frequencies log-spaced from Nyquist/1000 to
/// Nyquist; the phase unwrapped from the lowest frequency.
FrequencyResponseBounds DeltaMethodResponse(
    double sample_time, int points, const std::vector<std::vector<double>>& covariance,
    const std::function<void(double, std::complex<double>&, std::vector<std::complex<double>>&)>& response);

}  // namespace derrick::identification::internal
