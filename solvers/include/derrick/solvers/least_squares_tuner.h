#pragma once

#include <functional>
#include <string>
#include <vector>

#include "derrick/solvers/residual_model.h"
#include "derrick/solvers/tuning_parameter.h"

namespace derrick::solvers {

/// A tuning problem for Levenberg–Marquardt (Ceres), in the form the thesis's lsqnonlin runs had,
/// generalised to many scenarios and many gain sets:
///
///   min over z   Σ_b w_b·‖r_b(p_{g(b)})‖²  +  Σ_l w_l·‖z_{a(l)} − z_{c(l)}‖²,   p = scale ⊙ z,
///   subject to   lower ≤ p ≤ upper,
///
/// - gain sets: one parameter vector each (a controller's gains). Nominal and robust tuning have
///   one; gain scheduling has one per operating point;
/// - residual blocks: one per scenario (a closed-loop simulation), each reading one gain set;
/// - smoothness links: a penalty between two gain sets of the same layout (neighbouring operating
///   points of a schedule), on the scaled variables, so that "a step of one scale" costs the same
///   for every gain.
/// The cost reported is Σ w·r² (the weighted ISE when the residuals are √dt·e), twice Ceres's ½Σr².
struct GainSet {
  std::string name;
  std::vector<TuningParameter> parameters;
};

struct ResidualBlock {
  std::string name;
  const ResidualModel* model = nullptr;  ///< not owned; num_parameters() == the gain set's size
  int gain_set = 0;
  double weight = 1.0;
};

struct SmoothnessLink {
  int first = 0, second = 1;  ///< gain sets with the same parameter names and scales
  double weight = 1.0;
};

struct LeastSquaresProblem {
  std::vector<GainSet> gain_sets;
  std::vector<ResidualBlock> blocks;
  std::vector<SmoothnessLink> links;
};

enum class Derivatives { kAutomatic, kCentralDifferences };
enum class LinearSolver { kDenseQr, kDenseNormalCholesky, kSparseNormalCholesky };

struct IterationReport {
  int iteration = 0;
  double cost = 0.0;          ///< Σ w·r²
  double elapsed_s = 0.0;
  bool step_accepted = true;  ///< false when the trial step diverged or raised the cost
};

struct LeastSquaresOptions {
  Derivatives derivatives = Derivatives::kAutomatic;
  LinearSolver linear_solver = LinearSolver::kDenseQr;
  int threads = 1;  ///< residual blocks in parallel, and Jet passes within a block when blocks < threads
  int max_iterations = 50;
  double function_tolerance = 1e-6;   ///< relative change of the cost that ends the run
  double gradient_tolerance = 1e-10;  ///< on the projected gradient, relative to the initial cost
  double parameter_tolerance = 1e-6;  ///< a step ‖Δz‖ below this (in scale units) ends the run
  double max_seconds = 1e6;
  /// Called after every iteration (progress printing); may be empty.
  std::function<void(const IterationReport&)> on_iteration;
};

enum class TuningStatus { kConverged, kIterationLimit, kFailed };

/// The outcome of a run, a value (DESIGN.md §5): a run that does not converge is a status here, not
/// an exception. Only malformed problems throw (InputError).
struct LeastSquaresResult {
  TuningStatus status = TuningStatus::kFailed;
  std::string termination;  ///< Ceres's termination message
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0, successful_steps = 0, unsuccessful_steps = 0;
  int jacobian_evaluations = 0, residual_evaluations = 0;
  double wall_s = 0.0, linear_solver_s = 0.0, evaluation_s = 0.0;
  std::vector<std::vector<double>> parameters;  ///< per gain set, in p units
  std::vector<IterationReport> history;         ///< iteration 0 is the initial point
  std::vector<double> block_costs_initial, block_costs_final;  ///< w·‖r‖² per residual block
};

/// Solves the problem with Ceres's Levenberg–Marquardt trust region, bounds as box constraints.
/// Throws InputError for an inconsistent problem (sizes, bounds, links between unlike gain sets, or
/// a start at which a scenario cannot be simulated).
LeastSquaresResult SolveLeastSquares(const LeastSquaresProblem& problem, const LeastSquaresOptions& options);

std::string ToString(TuningStatus status);
std::string ToString(LinearSolver solver);
std::string ToString(Derivatives derivatives);

}  // namespace derrick::solvers
