#include "derrick/solvers/least_squares.h"

#include <atomic>
#include <cmath>
#include <stdexcept>

#include "bounded_levenberg_marquardt.h"
#include "derrick/input_error.h"
#include "distributed_protocol.h"

namespace derrick::solvers {
namespace {

void Validate(const LeastSquaresProblem& problem) {
  if (problem.parameter_sets.empty()) throw InputError("least-squares problem: no parameter set");
  if (problem.blocks.empty()) throw InputError("least-squares problem: no scenario");
  for (const ParameterSet& g : problem.parameter_sets) ValidateBoundedParameters(g.parameters, "parameter set '" + g.name + "'");
  for (const ResidualBlock& b : problem.blocks) {
    const std::string where = "scenario '" + b.name + "'";
    if (!b.model) throw InputError(where + ": no residual model");
    if (b.parameter_set < 0 || b.parameter_set >= static_cast<int>(problem.parameter_sets.size())) {
      throw InputError(where + ": refers to a parameter set that does not exist");
    }
    if (b.model->num_parameters() != static_cast<int>(problem.parameter_sets[b.parameter_set].parameters.size())) {
      throw InputError(where + ": its model takes a different number of parameters than its parameter set");
    }
    if (b.model->num_residuals() <= 0) throw InputError(where + ": no residuals");
    if (!(b.weight > 0.0) || !std::isfinite(b.weight)) throw InputError(where + ": the weight must be > 0");
  }
  const int sets = static_cast<int>(problem.parameter_sets.size());
  for (const SmoothnessLink& l : problem.links) {
    if (l.first < 0 || l.second < 0 || l.first >= sets || l.second >= sets || l.first == l.second) {
      throw InputError("least-squares problem: a smoothness link joins parameter sets that do not exist");
    }
    const auto& a = problem.parameter_sets[l.first].parameters;
    const auto& b = problem.parameter_sets[l.second].parameters;
    bool alike = a.size() == b.size();
    for (size_t i = 0; alike && i < a.size(); ++i) alike = a[i].name == b[i].name && a[i].scale == b[i].scale;
    if (!alike) throw InputError("least-squares problem: a smoothness link joins parameter sets of different layouts");
    if (!(l.weight >= 0.0)) throw InputError("least-squares problem: smoothness weights must be >= 0");
  }
}

}  // namespace

LeastSquaresResult SolveLeastSquares(const LeastSquaresProblem& problem, const LeastSquaresOptions& options) {
  Validate(problem);
  if (options.threads < 1) throw InputError("least squares: threads must be >= 1");
  if (options.max_iterations < 1) throw InputError("least squares: max_iterations must be >= 1");
  if (!(options.optimality_tolerance > 0.0)) throw InputError("least squares: optimality_tolerance must be > 0");
  const auto solve = [&] {
    return options.method == LeastSquaresMethod::kCeresLevenbergMarquardt ? SolveWithCeresLevenbergMarquardt(problem, options)
                                                                           : SolveWithBoundedLevenbergMarquardt(problem, options);
  };
  if (!options.distribute || !distributed::Active() || distributed::InsideItems()) return solve();
  // Every rank is here, with the same problem (distributed.h). Two distributed solves at once would
  // mix their messages: a caller that solves on several threads must not ask for distribution.
  static std::atomic<bool> running{false};
  if (running.exchange(true)) throw std::logic_error("distributed least squares: two distributed solves at once");
  struct Release {
    ~Release() { running = false; }
  } release;
  return distributed::Rank() == 0 ? distributed::LeadSolve(solve) : distributed::ServeSolve(problem, options);
}

std::string ToString(LinearSolver solver) {
  switch (solver) {
    case LinearSolver::kDenseQr: return "dense_qr";
    case LinearSolver::kDenseNormalCholesky: return "dense_normal_cholesky";
    case LinearSolver::kSparseNormalCholesky: return "sparse_normal_cholesky";
  }
  return "dense_qr";
}

std::string ToString(Derivatives d) { return d == Derivatives::kAutomatic ? "autodiff" : "central_differences"; }

std::string ToString(LeastSquaresMethod method) {
  return method == LeastSquaresMethod::kCeresLevenbergMarquardt ? "ceres_lm" : "bounded_lm";
}

}  // namespace derrick::solvers
