#include "derrick/sim/rk4_stability.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace derrick::sim {

Rk4ModeLimit Rk4LimitOfJacobian(const Eigen::MatrixXd& jacobian, double h_max) {
  Rk4ModeLimit limit{h_max, 0.0};
  if (jacobian.size() == 0 || !jacobian.allFinite()) return limit;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(jacobian, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) return limit;
  for (const std::complex<double>& lambda : solver.eigenvalues()) {
    // An oscillation with (next to) no damping, whose real part is the difference quotient's
    // round-off of either sign: RK4 keeps it for |λ|·h ≤ 2√2 (|R(iy)|² = 1 − y⁶/72 + y⁸/576).
    // Scanning the ray instead would see |R| > 1 by rounding at its first point and report 0.
    if (std::abs(lambda.real()) <= 1e-9 * std::abs(lambda) && lambda.imag() != 0.0) {
      const double step = std::min(h_max, 2.0 * std::sqrt(2.0) / std::abs(lambda));
      if (step < limit.largest_step) limit = {step, lambda};
      continue;
    }
    if (!(lambda.real() < 0.0)) continue;
    const double step = Rk4LargestStableStep(lambda, h_max);
    if (step < limit.largest_step) limit = {step, lambda};
  }
  return limit;
}

}  // namespace derrick::sim
