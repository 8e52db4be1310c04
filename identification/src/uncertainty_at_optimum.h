#pragma once

// The linearised covariance of a simulation-error fit at its optimum (parameter_uncertainty.h),
// from the residual blocks the fit minimised: their residuals and Jacobians through the
// least-squares engine's own Jet passes (unit scales), stacked row-major.

#include <string>
#include <vector>

#include "derrick/identification/parameter_uncertainty.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification::internal {

/// Empty (no names) where it cannot be formed: a block that cannot be simulated at z again, or no
/// degree of freedom left (residuals ≤ parameters).
ParameterUncertainty UncertaintyAtOptimum(const std::vector<std::string>& names, const std::vector<double>& z,
                                          const std::vector<const solvers::ResidualModel*>& blocks, int threads);

}  // namespace derrick::identification::internal
