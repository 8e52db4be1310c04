#pragma once

// The uncertainty of least-squares estimates from the Jacobian at the optimum, as MATLAB's
// getcov/present and SciPy's curve_fit report it, with the identifiability checks a grey-box fit
// needs (on the UFRJ rig the inertia and the stiffness trade off):
//
//   Σ = s²·(JᵀJ)⁻¹,  s² = Σr²/(m − p),
//
// J the m × p Jacobian of the weighted residuals with respect to the parameters p (in their SI
// units). Computed through the SVD of J with its columns scaled to unit norm, so that parameters of
// very different magnitudes (an inertia of 1e-2 kg·m², a stiffness of 1 N·m/rad) do not spoil the
// conditioning: a singular value below `rank_tolerance` times the largest is a direction the data
// do not determine. Then Σ is the pseudo-inverse's, restricted to the determined directions, and
// the warnings name the parameters of the undetermined one.

#include <string>
#include <vector>

namespace derrick::identification {

struct ParameterUncertainty {
  std::vector<std::string> names;
  std::vector<double> values;
  std::vector<std::vector<double>> covariance;   ///< p × p, in the parameters' units squared
  std::vector<double> standard_deviations;       ///< √Σ_ii
  std::vector<double> lower95, upper95;          ///< value ∓ 1.96·σ (linearised)
  std::vector<std::vector<double>> correlation;  ///< Σ_ij/(σ_i·σ_j)
  std::vector<double> singular_values;           ///< of the column-scaled J, largest first
  int rank = 0;
  double condition = 0.0;       ///< largest / smallest singular value of the scaled J
  double residual_variance = 0; ///< s²
  int residuals = 0;            ///< m
  std::vector<std::string> warnings;  ///< rank deficiency, near-collinear pairs, intervals across a bound
  bool trustworthy() const { return warnings.empty(); }
};

struct UncertaintyOptions {
  double rank_tolerance = 1e-8;        ///< relative singular value below which a direction is undetermined
  double collinear_correlation = 0.95; ///< |ρ| above which a pair is reported as nearly collinear
};

/// `jacobian` is row-major m × p, `residuals` the m weighted residuals at the optimum. Throws
/// InputError when m ≤ p (no degree of freedom left for s²) or for non-finite entries.
ParameterUncertainty EstimateUncertainty(const std::vector<std::string>& names, const std::vector<double>& values,
                                         const std::vector<double>& jacobian, const std::vector<double>& residuals,
                                         const UncertaintyOptions& options = {});

}  // namespace derrick::identification
