#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include <ceres/ceres.h>

#include "bounded_levenberg_marquardt.h"
#include "derrick/solvers/jet_cost_function.h"
#include "least_squares_evaluator.h"

namespace derrick::solvers {
namespace {

// √w·(z_a − z_b): the smoothness penalty between two parameter sets of a schedule, linear, so its
// Jacobian is ±√w·I.
class SmoothnessCost final : public ceres::CostFunction {
 public:
  SmoothnessCost(int size, double weight) : size_(size), sqrt_weight_(std::sqrt(weight)) {
    set_num_residuals(size);
    mutable_parameter_block_sizes()->push_back(size);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* z, double* residuals, double** jacobians) const override {
    for (int i = 0; i < size_; ++i) residuals[i] = sqrt_weight_ * (z[0][i] - z[1][i]);
    if (!jacobians) return true;
    for (int b = 0; b < 2; ++b) {
      if (!jacobians[b]) continue;
      std::fill(jacobians[b], jacobians[b] + size_ * size_, 0.0);
      for (int i = 0; i < size_; ++i) jacobians[b][i * size_ + i] = b == 0 ? sqrt_weight_ : -sqrt_weight_;
    }
    return true;
  }

 private:
  int size_;
  double sqrt_weight_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(const LeastSquaresOptions& options, std::vector<IterationReport>& history)
      : options_(options), history_(history), start_(std::chrono::steady_clock::now()) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    IterationReport r;
    r.iteration = s.iteration;
    r.cost = 2.0 * s.cost;
    r.step_accepted = s.iteration == 0 || s.step_is_successful;
    r.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    history_.push_back(r);
    if (options_.on_iteration) options_.on_iteration(r);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const LeastSquaresOptions& options_;
  std::vector<IterationReport>& history_;
  std::chrono::steady_clock::time_point start_;
};

std::vector<double> Scales(const ParameterSet& g) {
  std::vector<double> s;
  for (const BoundedParameter& p : g.parameters) s.push_back(p.scale);
  return s;
}

std::vector<double> ToParameters(const ParameterSet& g, const std::vector<double>& z) {
  std::vector<double> p(z.size());
  for (size_t i = 0; i < z.size(); ++i) {
    // Clamp the round-off of scale·(bound/scale) back onto the bound.
    p[i] = std::clamp(g.parameters[i].scale * z[i], g.parameters[i].lower, g.parameters[i].upper);
  }
  return p;
}

// w·‖r‖² of one block at p, or NaN when the simulation fails there.
double BlockCost(const ResidualBlock& b, const std::vector<double>& p) {
  std::vector<double> r(b.model->num_residuals());
  if (!b.model->Evaluate(p.data(), r.data())) return NAN;
  double sum = 0.0;
  for (double v : r) sum += v * v;
  return b.weight * sum;
}

ceres::LinearSolverType CeresSolver(LinearSolver s) {
  switch (s) {
    case LinearSolver::kDenseQr: return ceres::DENSE_QR;
    case LinearSolver::kDenseNormalCholesky: return ceres::DENSE_NORMAL_CHOLESKY;
    case LinearSolver::kSparseNormalCholesky: return ceres::SPARSE_NORMAL_CHOLESKY;
  }
  return ceres::DENSE_QR;
}

}  // namespace

LeastSquaresResult SolveWithCeresLevenbergMarquardt(const LeastSquaresProblem& problem,
                                                    const LeastSquaresOptions& options) {
  LeastSquaresResult result;
  result.method = ToString(LeastSquaresMethod::kCeresLevenbergMarquardt);
  result.optimality_tolerance = options.optimality_tolerance;
  // The start must simulate: a diverging initial parameter set is a bad job, not a solver outcome.
  for (const ResidualBlock& b : problem.blocks) {
    const double c = BlockCost(b, InitialValues(problem.parameter_sets[b.parameter_set].parameters));
    if (!std::isfinite(c)) {
      throw InputError("scenario '" + b.name + "' cannot be simulated with the initial gains of '" +
                       problem.parameter_sets[b.parameter_set].name + "' (it diverges); start from a stabilising parameter set");
    }
    result.block_costs_initial.push_back(c);
  }

  std::vector<std::vector<double>> z(problem.parameter_sets.size());
  for (size_t g = 0; g < z.size(); ++g) {
    for (const BoundedParameter& p : problem.parameter_sets[g].parameters) z[g].push_back(p.initial / p.scale);
  }
  ceres::Problem::Options problem_options;
  ceres::Problem ceres_problem(problem_options);
  const int blocks = static_cast<int>(problem.blocks.size());
  const int passes_threads = std::max(1, options.threads / blocks);
  for (const ResidualBlock& b : problem.blocks) {
    const ParameterSet& g = problem.parameter_sets[b.parameter_set];
    ceres::CostFunction* cost = options.derivatives == Derivatives::kAutomatic
                                    ? static_cast<ceres::CostFunction*>(
                                          new JetCostFunction(*b.model, Scales(g), b.weight, passes_threads))
                                    : NewCentralDifferenceCostFunction(*b.model, Scales(g), b.weight, passes_threads);
    ceres_problem.AddResidualBlock(cost, nullptr, z[b.parameter_set].data());
  }
  for (const SmoothnessLink& l : problem.links) {
    if (l.weight == 0.0) continue;
    ceres_problem.AddResidualBlock(new SmoothnessCost(static_cast<int>(z[l.first].size()), l.weight), nullptr,
                                   z[l.first].data(), z[l.second].data());
  }
  for (size_t g = 0; g < z.size(); ++g) {
    const auto& params = problem.parameter_sets[g].parameters;
    for (size_t i = 0; i < params.size(); ++i) {
      ceres_problem.SetParameterLowerBound(z[g].data(), static_cast<int>(i), params[i].lower / params[i].scale);
      ceres_problem.SetParameterUpperBound(z[g].data(), static_cast<int>(i), params[i].upper / params[i].scale);
    }
  }

  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = CeresSolver(options.linear_solver);
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.num_threads = std::min(options.threads, blocks);
  o.max_num_iterations = options.max_iterations;
  o.function_tolerance = options.function_tolerance;
  // Relative to the initial cost: the ISE of a well-tuned loop is tiny in SI ((m/s)²·s ~ 1e-9), and
  // an absolute tolerance would call the start converged.
  double initial_cost = 0.0;
  for (double c : result.block_costs_initial) initial_cost += c;
  o.gradient_tolerance = options.gradient_tolerance * std::max(initial_cost, 1e-300);
  // Ceres's test is relative, ‖Δz‖ ≤ tol·‖z‖, and ‖z‖ is huge for gains like Io = −85473222 at a
  // scale of 2; the option is absolute in scale units, so convert.
  double z_norm = 0.0;
  for (const auto& set : z) {
    for (double v : set) z_norm += v * v;
  }
  o.parameter_tolerance = options.parameter_tolerance / std::max(1.0, std::sqrt(z_norm));
  o.max_solver_time_in_seconds = options.max_seconds;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  ProgressCallback callback(options, result.history);
  o.callbacks.push_back(&callback);
  std::string why;
  if (!o.IsValid(&why)) throw InputError("tuning: invalid solver options: " + why);

  ceres::Solver::Summary summary;
  ceres::Solve(o, &ceres_problem, &summary);

  result.termination = summary.message;
  result.initial_cost = 2.0 * summary.initial_cost;
  result.final_cost = 2.0 * summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.successful_steps = summary.num_successful_steps;
  result.unsuccessful_steps = summary.num_unsuccessful_steps;
  result.jacobian_evaluations = summary.num_jacobian_evaluations;
  result.residual_evaluations = summary.num_residual_evaluations;
  result.wall_s = summary.total_time_in_seconds;
  result.linear_solver_s = summary.linear_solver_time_in_seconds;
  result.evaluation_s = summary.residual_evaluation_time_in_seconds + summary.jacobian_evaluation_time_in_seconds;
  for (size_t g = 0; g < z.size(); ++g) result.parameters.push_back(ToParameters(problem.parameter_sets[g], z[g]));
  for (const ResidualBlock& b : problem.blocks) result.block_costs_final.push_back(BlockCost(b, result.parameters[b.parameter_set]));
  if (summary.initial_cost < 0.0) {
    // Ceres failed before its first iterate (e.g. the Jacobian at the start is not finite): the
    // costs are those of the start, without the smoothness penalty (the parameter sets did not move).
    result.initial_cost = result.final_cost = initial_cost;
  }
  // Ceres's own tests (function, parameter, gradient tolerance) are not the optimality measure, so
  // its end point is measured here with the same one as the bounded method's, and only that decides
  // "converged". Two Jacobian evaluations more.
  const ProblemLayout layout(problem);
  ProblemEvaluator evaluator(problem, layout, options);
  Eigen::VectorXd end(layout.num_variables);
  for (size_t g = 0; g < z.size(); ++g) {
    for (size_t i = 0; i < z[g].size(); ++i) end[layout.offset[g] + static_cast<int>(i)] = z[g][i];
  }
  for (int i = 0; i < end.size(); ++i) end[i] = std::clamp(end[i], layout.lower[i], layout.upper[i]);
  // The measure's floor needs the start's gradient too: one Jacobian evaluation there.
  Evaluation s, e;
  const bool measured = evaluator.Evaluate(layout.initial, true, &s) && evaluator.Evaluate(end, true, &e);
  if (measured) {
    const double cost_floor = CostFloor(s.cost, Gradient(problem, layout, s));
    const Eigen::VectorXd g = Gradient(problem, layout, e);
    result.optimality = Optimality(layout, end, g, e.cost, cost_floor);
    result.active_bounds = ActiveBounds(layout, end, g, e.cost, cost_floor);
  }
  const bool optimal = measured && result.optimality <= options.optimality_tolerance;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS: result.status = optimal ? SolverStatus::kConverged : SolverStatus::kStalled; break;
    case ceres::NO_CONVERGENCE:
      result.status = optimal                                                ? SolverStatus::kConverged
                      : summary.message.find("time") != std::string::npos ? SolverStatus::kTimeLimit
                                                                            : SolverStatus::kIterationLimit;
      break;
    default: result.status = SolverStatus::kFailed; break;
  }
  if (measured && !optimal && result.status != SolverStatus::kFailed) {
    std::ostringstream os;
    os.precision(3);
    os << "; optimality " << result.optimality << " > " << options.optimality_tolerance;
    result.termination += os.str();
  }
  return result;
}


}  // namespace derrick::solvers
