#include "bounded_levenberg_marquardt.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "box_constrained_step.h"
#include "derivative_free_polish.h"
#include "gauss_newton_model.h"
#include "least_squares_evaluator.h"

namespace derrick::solvers {
namespace {

constexpr double kInitialMu = 1e-4;    // relative to diag(JᵀJ): a Gauss–Newton step, barely damped
constexpr double kMaxMu = 1e30;        // beyond this the step is below round-off: the region collapsed
constexpr double kAcceptRatio = 1e-4;  // of the predicted reduction
// Nielsen's rule lowers μ by at most 3× per step; a model that predicts well (ρ ≈ 1) along a flat,
// ill-conditioned valley (gains whose effects nearly cancel) then needs many steps of growing
// length to cross it. Marquardt's own factor of 10 lets a good model take its full Newton step soon.
constexpr double kMinDecrease = 0.1;
// Ceres's min_lm_diagonal (1e-6 on unit-scaled columns), made relative to the largest column.
constexpr double kMinRelativeDamping = 1e-6;
constexpr int kStallSteps = 3;         // accepted steps without progress in a row before stopping
// ρ well above 1 means the cost fell much more than the model said: along this step JᵀJ overstates
// the true curvature (large residuals, or residual curvature cancelling JᵀJ, as in a
// Hammerstein–Wiener fit or a robust tuning whose disturbances the loop cannot reject), and the
// step is too short by about the same factor; Gauss–Newton then converges linearly with rate
// 1 − 1/factor. Doubling the step along its projected path while the cost keeps falling recovers
// the length at one residual evaluation per doubling.
constexpr double kExtrapolateAbove = 1.5;
constexpr int kMaxDoublings = 3;
// Near a minimum with non-zero residuals the cost falls by far less than function_tolerance per
// step while Gauss–Newton still converges (linearly): the optimality measure keeps shrinking. Only
// a step that also fails to halve the best optimality so far counts as no progress: a creep.
constexpr double kProgressFactor = 0.5;
// A step whose predicted fall of the cost is below the round-off of the cost itself cannot be
// judged by comparing costs: ρ is noise. Such a step is taken if the cost does not rise by more
// than that round-off; the optimality measure at the new point then says whether it helped.
constexpr double kRoundOffFactor = 100.0 * std::numeric_limits<double>::epsilon();

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string Format(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

LeastSquaresResult SolveWithBoundedLevenbergMarquardt(const LeastSquaresProblem& problem,
                                                      const LeastSquaresOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const ProblemLayout layout(problem);
  ProblemEvaluator evaluator(problem, layout, options);
  auto model = MakeGaussNewtonModel(options.linear_solver, problem, layout);
  const int n = layout.num_variables;

  LeastSquaresResult result;
  result.method = ToString(LeastSquaresMethod::kBoundedLevenbergMarquardt);
  result.optimality_tolerance = options.optimality_tolerance;
  Evaluation current, trial;
  // The start is simulated once: its Jacobian pass gives the residuals too.
  if (!evaluator.Evaluate(layout.initial, true, &current)) {
    const int failed = evaluator.failed_block();
    if (!evaluator.Evaluate(layout.initial, false, &current)) {
      if (evaluator.failed_block() < 0) {
        // Every block simulated, and their weighted sum overflowed (a weight of 1e308): indexing
        // the blocks by -1 here ended in std::bad_alloc.
        throw InputError("the cost at the start is not finite (" + FormatNumber(current.cost, 6) +
                         "): the weighted squared errors overflow at the start; check the starting values (a huge initial state or "
                         "gain) and the weights (a tune scenario's weight, an identification's noise levels: a tiny noise is a huge weight)");
      }
      const ResidualBlock& b = problem.blocks[evaluator.failed_block()];
      throw InputError("scenario '" + b.name + "' cannot be simulated with the initial values of '" +
                       problem.parameter_sets[b.parameter_set].name + "' (it diverges); start from a stabilising set");
    }
    result.status = SolverStatus::kFailed;
    result.termination = "the derivatives of '" + problem.blocks[failed].name + "' are not finite at the start";
    result.initial_cost = result.final_cost = current.cost;
    result.block_costs_initial = result.block_costs_final = current.block_costs;
    result.parameters = layout.ToParameters(current.z);
    result.wall_s = Seconds(start);
    return result;
  }
  result.initial_cost = current.cost;
  result.block_costs_initial = current.block_costs;
  const double f0 = current.cost;

  double linear_s = 0.0;
  auto timed = [&](auto&& f) {
    const auto t = std::chrono::steady_clock::now();
    f();
    linear_s += Seconds(t);
  };
  Eigen::VectorXd gradient = Gradient(problem, layout, current);
  const double cost_floor = CostFloor(f0, gradient);
  timed([&] { model->Build(current); });
  Eigen::VectorXd damping = model->diagonal();
  double mu = kInitialMu, nu = 2.0;
  bool speculate = true;
  int no_progress = 0;
  bool failed = false;
  double best_optimality = 0.0;

  auto report = [&](int iteration, bool accepted, double optimality) {
    IterationReport r{iteration, current.cost, Seconds(start), accepted, optimality};
    result.history.push_back(r);
    if (options.on_iteration) options.on_iteration(r);
  };
  double optimality = Optimality(layout, current.z, gradient, current.cost, cost_floor);
  best_optimality = optimality;
  report(0, true, optimality);

  int iteration = 0;
  for (;;) {
    if (optimality <= options.optimality_tolerance) {
      result.status = SolverStatus::kConverged;
      result.termination = "optimality " + Format(optimality) + " <= " + Format(options.optimality_tolerance);
      break;
    }
    if (iteration >= options.max_iterations) {
      result.status = SolverStatus::kIterationLimit;
      result.termination = "iteration limit (" + std::to_string(options.max_iterations) + ") with optimality " +
                           Format(optimality) + " > " + Format(options.optimality_tolerance);
      break;
    }
    if (Seconds(start) > options.max_seconds) {
      result.status = SolverStatus::kTimeLimit;
      result.termination = "time limit with optimality " + Format(optimality);
      break;
    }
    ++iteration;
    // Marquardt's scaling, kept at its running maximum (Moré 1978) so the region cannot grow back
    // in a direction whose curvature vanished once. A column with (almost) no curvature, such as a
    // saturation limit the data never reach, is damped as if it had kMinRelativeDamping of the
    // largest: otherwise its step, gradient over nothing, throws it to a bound at any μ.
    const double largest = std::max(damping.maxCoeff(), model->diagonal().maxCoeff());
    const double floor = largest > 0.0 ? kMinRelativeDamping * largest : 1.0;
    for (int i = 0; i < n; ++i) damping[i] = std::max({damping[i], model->diagonal()[i], floor});

    const Eigen::VectorXd lo = layout.lower - current.z, hi = layout.upper - current.z;
    bool accepted = false;
    while (!accepted) {
      if (mu > kMaxMu) break;
      Eigen::VectorXd s;
      std::vector<StepBound> bound;
      bool solved = false;
      timed([&] { solved = SolveBoxConstrainedStep(*model, mu, damping, gradient, lo, hi, s, bound); });
      if (!solved) {
        mu *= nu, nu *= 2.0;
        ++result.unsuccessful_steps;
        continue;
      }
      // On the bound exactly (z + (l − z) need not round to l), inside the box always.
      Eigen::VectorXd z = current.z + s;
      for (int i = 0; i < n; ++i) {
        z[i] = bound[i] == StepBound::kLower   ? layout.lower[i]
               : bound[i] == StepBound::kUpper ? layout.upper[i]
                                               : std::clamp(z[i], layout.lower[i], layout.upper[i]);
      }
      const Eigen::VectorXd step = z - current.z;
      // Predicted fall of Σr² = 2·(½‖r‖² − ½‖r + J·step‖²) for the step actually taken.
      const double predicted = -(2.0 * gradient.dot(step) + model->Curvature(step));
      if (!(predicted > 0.0) || step.lpNorm<Eigen::Infinity>() == 0.0) {
        mu *= nu, nu *= 2.0;
        ++result.unsuccessful_steps;
        continue;
      }
      const bool ok = evaluator.Evaluate(z, speculate, &trial);
      const double rho = ok ? (current.cost - trial.cost) / predicted : -1.0;
      const double round_off = kRoundOffFactor * current.cost;
      const bool below_round_off = ok && predicted <= round_off && trial.cost <= current.cost + round_off;
      if (!ok || !(rho > kAcceptRatio || below_round_off)) {
        mu *= nu, nu *= 2.0;
        speculate = false;
        ++result.unsuccessful_steps;
        result.history.push_back({iteration, ok ? trial.cost : current.cost, Seconds(start), false, -1.0});
        continue;
      }
      accepted = true;
      ++result.successful_steps;
      const double mu_tried = mu, nu_tried = nu;  // the region this step was taken in
      if (rho > kExtrapolateAbove) {
        Evaluation longer;
        double t = 1.0;
        for (int d = 0; d < kMaxDoublings; ++d) {
          t *= 2.0;
          const Eigen::VectorXd zz = (current.z + t * step).cwiseMax(layout.lower).cwiseMin(layout.upper);
          if (!evaluator.Evaluate(zz, false, &longer) || !(longer.cost < trial.cost)) break;
          std::swap(trial, longer);
          ++result.extrapolations;
        }
      }
      if (rho > kAcceptRatio) mu *= std::max(kMinDecrease, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      const double fall = (current.cost - trial.cost) / std::max(current.cost, 1e-300);
      const bool small = fall < options.function_tolerance ||
                         (trial.z - current.z).lpNorm<Eigen::Infinity>() < options.parameter_tolerance;
      if (!trial.has_jacobian && !evaluator.Evaluate(trial.z, true, &trial)) {
        result.status = SolverStatus::kFailed;
        result.termination = "the derivatives are not finite at an accepted point";
        failed = true;
        break;
      }
      // The derivative pass computes the cost again, compiled apart from the value-only pass; on
      // a cost that is not smooth at round-off (a sliding-mode controller's sign switching, a
      // saturated actuator) the two can differ by far more than round-off, and a step accepted on
      // the one was a rise on the other: the tune "stalled" 0.6 % above its start at the same
      // gain. Such a step is no descent, and is refused like any other.
      if (trial.cost > current.cost + round_off) {
        accepted = false;
        mu = mu_tried * nu_tried, nu = nu_tried * 2.0;  // shrunk from where it was tried, not where acceptance moved it
        speculate = false;
        --result.successful_steps;
        ++result.unsuccessful_steps;
        result.history.push_back({iteration, trial.cost, Seconds(start), false, -1.0});
        continue;
      }
      std::swap(current, trial);
      speculate = true;
      gradient = Gradient(problem, layout, current);
      timed([&] { model->Build(current); });
      optimality = Optimality(layout, current.z, gradient, current.cost, cost_floor);
      const bool converging = optimality < kProgressFactor * best_optimality;
      best_optimality = std::min(best_optimality, optimality);
      no_progress = small && !converging ? no_progress + 1 : 0;
      report(iteration, true, optimality);
    }
    if (failed) break;
    if (!accepted) {
      result.status = SolverStatus::kStalled;
      result.termination = "no step lowers the cost (trust region collapsed) with optimality " + Format(optimality) +
                           " > " + Format(options.optimality_tolerance);
      break;
    }
    if (no_progress >= kStallSteps && optimality > options.optimality_tolerance) {
      result.status = SolverStatus::kStalled;
      result.termination = std::to_string(kStallSteps) +
                           " steps in a row below the function or parameter tolerance with optimality " +
                           Format(optimality) + " > " + Format(options.optimality_tolerance);
      break;
    }
  }

  // Not after the time limit: the polish would spend time the job no longer has.
  if (options.polish_evaluations > 0 && !failed && result.status != SolverStatus::kConverged &&
      result.status != SolverStatus::kTimeLimit) {
    result.polished = true;
    result.polish_initial_cost = current.cost;
    const std::string before = result.termination;
    PolishOutcome polish =
        PolishWithBobyqa(evaluator, layout, current, options.polish_evaluations, options.max_seconds - Seconds(start));
    result.polish_evaluations = polish.evaluations;
    // The optimality measure at the point kept needs its gradient: one Jacobian pass. A lower point
    // whose derivatives are not finite cannot be measured, so it is not kept (and the report says so).
    std::string dropped;
    if (polish.best.cost < current.cost) {
      if (evaluator.Evaluate(polish.best.z, true, &polish.best)) {
        std::swap(current, polish.best);
        gradient = Gradient(problem, layout, current);
        optimality = Optimality(layout, current.z, gradient, current.cost, cost_floor);
        // One entry after the gradient method's last, so that a plot shows the polish as a step of its own.
        report(iteration + 1, true, optimality);
      } else {
        dropped = " (its lowest point, cost " + Format(polish.best.cost) +
                  ", was not kept: the derivatives are not finite there)";
      }
    }
    const bool converged = optimality <= options.optimality_tolerance;
    if (converged) result.status = SolverStatus::kConverged;
    result.termination = before + "; then " + polish.termination + " after " + std::to_string(polish.evaluations) +
                         " simulations" + dropped + ", cost " + Format(result.polish_initial_cost) + " -> " +
                         Format(current.cost) + ", optimality " + Format(optimality) +
                         (converged ? " <= " : " > ") + Format(options.optimality_tolerance);
  }

  result.final_cost = current.cost;
  result.block_costs_final = current.block_costs;
  result.optimality = optimality;
  result.iterations = iteration;
  result.parameters = layout.ToParameters(current.z);
  result.active_bounds = ActiveBounds(layout, current.z, gradient, current.cost, cost_floor);
  result.jacobian_evaluations = evaluator.jacobian_evaluations();
  result.residual_evaluations = evaluator.residual_evaluations();
  result.evaluation_s = evaluator.seconds();
  result.linear_solver_s = linear_s;
  result.wall_s = Seconds(start);
  return result;
}

}  // namespace derrick::solvers
