#pragma once

#include <string>
#include <vector>

#include "derrick/identification/nonlinear_fit.h"
#include "derrick/identification/nonlinear_state_space.h"
#include "derrick/identification/parameter_uncertainty.h"
#include "derrick/solvers/solver_status.h"

namespace derrick::identification {

/// What to fit: the state dimension and the polynomial degrees (nonlinear_state_space.h).
struct NonlinearStateSpaceSpec {
  int states = 2;          ///< a multiple of the outputs (the linear start gives each output states/outputs)
  int state_degree = 3;    ///< ≤ 1: linear state equation
  int output_degree = 3;   ///< ≤ 1: linear output equation
  bool feedthrough = false;  ///< D free (u(t) acts on y(t) at once)
  /// The constant terms a and c free (else zero): for records far from their means' operating
  /// point or a nonlinearity that shifts the mean; on zero-mean data they only add a DC path.
  bool offsets = false;
  double sample_time = 1.0;  ///< s
};

/// The outcome of FitNonlinearStateSpace (DESIGN.md §5: only malformed input throws). From
/// solvers::SolverOutcome: the nonlinear stage's status, iterations and final_cost Σ (y − ŷ)² over
/// every output and fitted sample, in the outputs' units.
struct NonlinearStateSpaceFit : solvers::SolverOutcome {
  NonlinearStateSpaceModel model;
  NonlinearStateSpaceModel linear;   ///< the linear stage's model (E = F = 0)
  double linear_cost = 0.0;          ///< its Σ (y − ŷ)²
  double start_cost = 0.0;           ///< the least-squares (ARX) start's, before any refinement
  solvers::SolverStatus linear_status = solvers::SolverStatus::kFailed;
  int linear_iterations = 0;
  std::vector<std::vector<double>> initial_states;  ///< per record (empty without estimate_initial_state)
  std::vector<std::vector<double>> fit_percent;     ///< per record, per output (free run, after init_samples)
  ParameterUncertainty uncertainty;  ///< of θ and the states at the optimum; named A[i,j], B[i,j], …
  double wall_s = 0.0;
};

/// PNLSS identification (Paduart et al. 2010), in three stages, each on the simulation error
/// (free run from rest, or from states fitted jointly with options.estimate_initial_state):
/// 1. the start: per output, a MISO ARX(n, n, 1) regression on the normalised data (n = states /
///    outputs), realised in observable canonical form and stacked block-diagonally; its poles scaled
///    into the unit circle where the regression gave unstable ones;
/// 2. the affine model [A B C (D) a c] refined by the least-squares engine with exact Jacobians (Jets);
/// 3. the polynomial terms E, F added at zero and everything refined together.
/// Stability of the linear part is kept: a step whose A has a spectral radius ≥ 1, or whose free
/// run diverges, is rejected. options.starts and seed are not used (one start). Throws InputError
/// for malformed records or spec.
NonlinearStateSpaceFit FitNonlinearStateSpace(const NonlinearStateSpaceSpec& spec, const std::vector<MimoRecord>& records,
                                              const NonlinearFitOptions& options);

/// The initial state (normalised coordinates) that makes the model's free run match the first
/// `window` samples of `record` best in least squares, the model fixed (initial_state.h's rule for
/// the other models). Throws InputError when window < states or the record is shorter.
std::vector<double> EstimateInitialState(const NonlinearStateSpaceModel& model, const MimoRecord& record, int window);

/// The name of every entry of θ, as the fit's uncertainty names them: "A[i,j]", "B[i,j]", "C[i,j]",
/// "D[i,j]", "a[i,0]" (state bias), "c[i,0]" (output bias), "E[i,k]", "F[i,k]".
std::vector<std::string> StateSpaceParameterNames(const NonlinearStateSpaceModel& model);

}  // namespace derrick::identification
