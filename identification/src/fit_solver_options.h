#pragma once

// The least-squares settings of the simulation-error fits (multi_start.h, the state-space fit):
// the job's method, iterations and optimality tolerance, tolerances tighter than the tuner's, and
// the linear solver by the Jacobian's size.

#include "derrick/identification/nonlinear_fit.h"
#include "derrick/solvers/least_squares.h"

namespace derrick::identification::internal {

inline solvers::LeastSquaresOptions FitSolverOptions(const NonlinearFitOptions& options, int threads, double jacobian_entries) {
  solvers::LeastSquaresOptions o;
  o.threads = threads;
  o.max_iterations = options.max_iterations;
  o.method = options.method;
  o.optimality_tolerance = options.optimality_tolerance;
  // Tighter than the tuner's defaults: the cost of a fit sits on a noise floor, and the last
  // relative decreases of 1e-6 … 1e-8 still move weakly identified parameters (offsets) visibly.
  o.function_tolerance = 1e-8;
  o.parameter_tolerance = 1e-8;
  o.gradient_tolerance = 1e-12;
  // Above 2e5 Jacobian entries the normal equations replace the dense QR: at 100 000 × 22 the QR
  // took 4× as long per iteration (41 ms against 10 ms), and with the engine's scaling the normal
  // equations are accurate enough for the few tens of parameters these models have.
  // Under mpirun the experiments are shared over the ranks (a fit's solves are made by every rank
  // alike; inside a start shared out by ForEachItem a solve stays local).
  o.distribute = true;
  o.linear_solver = jacobian_entries > 2e5 ? solvers::LinearSolver::kDenseNormalCholesky : solvers::LinearSolver::kDenseQr;
  return o;
}

}  // namespace derrick::identification::internal
