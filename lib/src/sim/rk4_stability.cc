#include "derrick/sim/rk4_stability.h"

#include <Eigen/Eigenvalues>

namespace derrick::sim {

Rk4ModeLimit Rk4LimitOfJacobian(const Eigen::MatrixXd& jacobian, double h_max) {
  Rk4ModeLimit limit{h_max, 0.0};
  if (jacobian.size() == 0 || !jacobian.allFinite()) return limit;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(jacobian, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) return limit;
  for (const std::complex<double>& lambda : solver.eigenvalues()) {
    if (!(lambda.real() < 0.0)) continue;
    const double step = Rk4LargestStableStep(lambda, h_max);
    if (step < limit.largest_step) limit = {step, lambda};
  }
  return limit;
}

}  // namespace derrick::sim
