#pragma once

// The frequency response of a fitted linear state-space model (a NonlinearStateSpaceModel without
// ζ and η) with the standard deviations of its magnitude and phase (MATLAB's bode with
// showConfidence for an idss): G(z) = C(zI − A)⁻¹B + D from one input to one output, in the
// channels' units (the model's normalisation undone), its gradient in A, B, C, D exact,
//   ∂G/∂A_kl = (cᵀM)_k (M b)_l,  ∂G/∂B_kl = (cᵀM)_k [l = input],  ∂G/∂C_kl = (M b)_l [k = output],
// M = (zI − A)⁻¹, and the delta method over the fit's covariance. The full parameterisation of A
// is not identifiable (any similarity transform gives the same G): the covariance is then rank
// deficient, but G's gradient is orthogonal to those directions, so its variance is still right.

#include "derrick/identification/nonlinear_state_space.h"
#include "derrick/identification/oe_uncertainty.h"
#include "derrick/identification/parameter_uncertainty.h"

namespace derrick::identification {

/// Throws InputError for a model with polynomial terms, a channel out of range, or an uncertainty
/// that names none of A, B, C, D.
FrequencyResponseBounds StateSpaceFrequencyResponse(const NonlinearStateSpaceModel& model,
                                                    const ParameterUncertainty& uncertainty, int input, int output,
                                                    int points = 200);

}  // namespace derrick::identification
