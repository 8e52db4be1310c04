#pragma once

#include <functional>
#include <string>
#include <vector>

#include "derrick/solvers/residual_model.h"
#include "derrick/solvers/solver_status.h"
#include "derrick/solvers/bounded_parameter.h"

namespace derrick::solvers {

/// A bound-constrained nonlinear least-squares problem, in the form the thesis's lsqnonlin runs had,
/// generalised to many scenarios and many parameter sets (tuning, identification and the ROP fits all use it):
///
///   min over z   Σ_b w_b·‖r_b(p_{g(b)})‖²  +  Σ_l w_l·‖z_{a(l)} − z_{c(l)}‖²,   p = scale ⊙ z,
///   subject to   lower ≤ p ≤ upper,
///
/// - parameter sets: one parameter vector each (a controller's gains). Nominal and robust tuning have
///   one; gain scheduling has one per operating point;
/// - residual blocks: one per scenario (a closed-loop simulation), each reading one parameter set;
/// - smoothness links: a penalty between two parameter sets of the same layout (neighbouring operating
///   points of a schedule), on the scaled variables, so that "a step of one scale" costs the same
///   for every gain.
/// The cost reported is Σ w·r² (the weighted ISE when the residuals are √dt·e), twice Ceres's ½Σr².
struct ParameterSet {
  std::string name;
  std::vector<BoundedParameter> parameters;
};

struct ResidualBlock {
  std::string name;
  const ResidualModel* model = nullptr;  ///< not owned; num_parameters() == the parameter set's size
  int parameter_set = 0;
  double weight = 1.0;
};

struct SmoothnessLink {
  int first = 0, second = 1;  ///< parameter sets with the same parameter names and scales
  double weight = 1.0;
};

struct LeastSquaresProblem {
  std::vector<ParameterSet> parameter_sets;
  std::vector<ResidualBlock> blocks;
  std::vector<SmoothnessLink> links;
};

enum class Derivatives { kAutomatic, kCentralDifferences };
enum class LinearSolver { kDenseQr, kDenseNormalCholesky, kSparseNormalCholesky };

/// The minimiser.
/// - kBoundedLevenbergMarquardt (the default): derrick's own projected Levenberg–Marquardt with
///   active-set identification (bounded_levenberg_marquardt.h). Variables on a bound whose gradient
///   pushes outward are held there and the Gauss–Newton step is taken on the free ones, so an
///   optimum on the bounds is reached in a few iterations instead of being crept up to.
/// - kCeresLevenbergMarquardt: Ceres's LM, which handles bounds only by projecting its steps. Kept
///   for unbounded fits and as the comparison; its end point is checked with the same optimality
///   measure, so a creep that Ceres calls "function tolerance reached" is reported as stalled.
enum class LeastSquaresMethod { kBoundedLevenbergMarquardt, kCeresLevenbergMarquardt };

struct IterationReport {
  int iteration = 0;
  double cost = 0.0;          ///< Σ w·r²
  double elapsed_s = 0.0;
  bool step_accepted = true;  ///< false when the trial step diverged or raised the cost
  double optimality = -1.0;   ///< the optimality measure at this iterate (< 0: not computed)
};

struct LeastSquaresOptions {
  LeastSquaresMethod method = LeastSquaresMethod::kBoundedLevenbergMarquardt;
  Derivatives derivatives = Derivatives::kAutomatic;
  LinearSolver linear_solver = LinearSolver::kDenseQr;
  int threads = 1;  ///< residual blocks in parallel, and Jet passes within a block when blocks < threads
  int max_iterations = 50;
  /// The convergence test: the first-order optimality measure (LeastSquaresResult's optimality)
  /// at most this. The only way a run is "converged".
  double optimality_tolerance = 1e-8;
  /// Stall detection: a run whose accepted steps lower the cost by less than this fraction three
  /// times in a row (or move less than parameter_tolerance), without halving the best optimality
  /// measure so far, while that measure is still above its tolerance, stops as kStalled.
  /// (Ceres's method stops on one such step, and that is then reported as kStalled too.)
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;  ///< Ceres's method only: its own gradient test, relative to the initial cost
  double parameter_tolerance = 1e-6;  ///< a step ‖Δz‖∞ below this (in scale units) is no progress
  double max_seconds = 1e6;
  /// bounded_lm only: when the run ends short of the optimality tolerance (stalled or at its
  /// iteration limit; not after the time limit), continue from its end point with a derivative-free method (BOBYQA) within the
  /// same bounds, for at most this many simulations (0: no polish, the default). For costs that are
  /// not smooth at the scale of a step (derivative_free_polish.h); the end point's optimality is
  /// measured again and reported as for the gradient method.
  int polish_evaluations = 0;
  /// Under an MPI launch (distributed.h): share this solve's residual blocks over the ranks. Every
  /// rank must then make the same call; it returns the same result everywhere. Off: the solve runs
  /// on each rank by itself (the same answer, computed on each).
  bool distribute = false;
  /// Called after every iteration (progress printing); may be empty.
  std::function<void(const IterationReport&)> on_iteration;
};

/// A variable that ends on one of its bounds.
struct ActiveBound {
  int parameter_set = 0, index = 0;  ///< which parameter
  std::string name;
  bool upper = false;           ///< on the upper bound (else the lower)
  /// The bound's Lagrange multiplier, scaled like the optimality measure: |∂f/∂z_i| / f. Its sign
  /// is consistent (the bound holds the optimum back) when the gradient points out of the box;
  /// `consistent` false means the variable would rather move inward (not a stationary point).
  double multiplier = 0.0;
  bool consistent = true;
};

/// The outcome of a run, a value (DESIGN.md §5): a run that does not converge is a status here, not
/// an exception. Only malformed problems throw (InputError).
///
/// From SolverOutcome: iterations are the minimiser's iterations (accepted or not), final_cost is
/// Σ w·r² at the end point, and the optimality measure is the scaled projected gradient of
/// f(z) = Σ w·r² there,
///   optimality = max_i |P_i(∂f/∂z_i)| / max(f, √ε·max(f_0, ‖∂f/∂z‖∞ at the start)),
/// with P_i zeroing a component that pushes a variable out through the bound it sits on, z = p/scale
/// (so it reads "the relative change of the cost for a step of one scale unit in the best free
/// direction"), and the floor (ε the machine epsilon) taking over only when a fit reaches zero
/// residual, where the gradient cannot fall below the round-off of its start. kConverged means
/// optimality ≤ optimality_tolerance (optimality < 0: it could not be computed); `termination`
/// states both.
struct LeastSquaresResult : SolverOutcome {
  std::string method;  ///< "bounded_lm" or "ceres_lm"
  double initial_cost = 0.0;
  int successful_steps = 0, unsuccessful_steps = 0;
  int extrapolations = 0;  ///< bounded_lm: accepted steps doubled along their path (model curvature too high)
  /// The derivative-free polish (LeastSquaresOptions::polish_evaluations), when it ran: the cost it
  /// started from (the gradient method's end) and the simulations it made.
  bool polished = false;
  double polish_initial_cost = 0.0;
  int polish_evaluations = 0;
  int jacobian_evaluations = 0, residual_evaluations = 0;
  double wall_s = 0.0, linear_solver_s = 0.0, evaluation_s = 0.0;
  std::vector<std::vector<double>> parameters;  ///< per parameter set, in p units
  std::vector<ActiveBound> active_bounds;       ///< the variables that end on a bound
  /// Iteration 0 is the initial point; a polish that lowered the cost adds one entry at
  /// iterations + 1 (its end point; `iterations` counts the gradient method's only).
  std::vector<IterationReport> history;
  std::vector<double> block_costs_initial, block_costs_final;  ///< w·‖r‖² per residual block
};

/// Solves the problem with the method of `options` (the bounded LM by default). Throws InputError
/// for an inconsistent problem (sizes, bounds, a start outside the bounds, links between unlike gain
/// sets, or a start at which a scenario cannot be simulated).
LeastSquaresResult SolveLeastSquares(const LeastSquaresProblem& problem, const LeastSquaresOptions& options);

std::string ToString(LinearSolver solver);
std::string ToString(Derivatives derivatives);
std::string ToString(LeastSquaresMethod method);

}  // namespace derrick::solvers
