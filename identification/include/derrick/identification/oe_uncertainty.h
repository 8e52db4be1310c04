#pragma once

// The uncertainty of a fitted output-error model and of its frequency response (MATLAB's getcov
// and bode with showConfidence): the linearised covariance s²(JᵀJ)⁻¹ of θ = [b…, f… (, offset)]
// at the optimum (parameter_uncertainty.h), J the Jacobian of the free-run residuals of every
// experiment (exact, by Jets through SimulateOe), each experiment's initial state a nuisance
// parameter estimated with it where one was; then the variance of the magnitude and phase of
// G(e^{jωT}) = B/F·e^{−jωT·nk} at each frequency by the delta method, gᵀΣg with g their
// gradients in θ.

#include <vector>

#include "derrick/identification/experiment.h"
#include "derrick/identification/oe_model.h"
#include "derrick/identification/parameter_uncertainty.h"

namespace derrick::identification {

/// initial_states: per experiment, the fitted injection (empty: from rest). fit_from: the first
/// fitted sample of each experiment (the fit's init_samples). The parameters are named b1…, f1…
/// (and "offset" when estimate_offset), then "state e.i". Empty when it cannot be formed (no
/// degree of freedom left).
ParameterUncertainty OeParameterUncertainty(const OeModel& model, const std::vector<Experiment>& experiments,
                                            const std::vector<std::vector<double>>& initial_states, int fit_from,
                                            bool estimate_offset);

struct FrequencyResponseBounds {
  std::vector<double> frequency_hz;
  std::vector<double> magnitude, magnitude_sigma;  ///< |G| in y's unit per u's, and its standard deviation
  std::vector<double> phase_deg, phase_sigma_deg;  ///< unwrapped phase, degrees
};

/// The response at `points` frequencies log-spaced from Nyquist/1000 to Nyquist, with the σ of
/// magnitude and phase from the covariance of θ = [b…, f…] (its leading nb + nf rows and columns).
FrequencyResponseBounds OeFrequencyResponse(const OeModel& model, const ParameterUncertainty& uncertainty,
                                            int points = 200);

}  // namespace derrick::identification
