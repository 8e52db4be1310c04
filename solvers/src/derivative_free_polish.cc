#include "derivative_free_polish.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

#include <nlopt.hpp>

#include "nlopt_result.h"

namespace derrick::solvers {
namespace {

struct PolishState {
  ProblemEvaluator* evaluator;
  Evaluation trial;
  PolishOutcome* out;
  double largest_cost;          // of the points evaluated so far: what a point that fails is charged
  std::exception_ptr error;     // an exception of the evaluation, rethrown after NLopt returns
};

// NLopt's C++ wrapper turns an exception thrown here into its own failure code, which would hide
// an InputError or a broken MPI exchange; it is kept and rethrown instead, after a forced stop.
double Cost(unsigned n, const double* z, double*, void* data) {
  auto* s = static_cast<PolishState*>(data);
  try {
    const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(z, n);
    ++s->out->evaluations;
    // A point that cannot be simulated is charged ten times the largest cost seen: BOBYQA builds a
    // quadratic model from the values it gets, and an infinite one would break the model.
    if (!s->evaluator->Evaluate(point, false, &s->trial)) return 10.0 * s->largest_cost;
    const double cost = s->trial.cost;
    s->largest_cost = std::max(s->largest_cost, cost);
    if (cost < s->out->best.cost) std::swap(s->out->best, s->trial);
    return cost;
  } catch (...) {
    s->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

}  // namespace

PolishOutcome PolishWithBobyqa(ProblemEvaluator& evaluator, const ProblemLayout& layout, const Evaluation& start,
                               int max_evaluations, double max_seconds) {
  const int n = layout.num_variables;
  PolishOutcome out;
  out.best = start;
  out.best.has_jacobian = false;  // what the caller needs next is the Jacobian at the point it keeps
  std::vector<double> lower(layout.lower.data(), layout.lower.data() + n);
  std::vector<double> upper(layout.upper.data(), layout.upper.data() + n);
  std::vector<double> z(start.z.data(), start.z.data() + n), step(n);
  for (int i = 0; i < n; ++i) {
    // A first step of at most one scale (what a scale means, BoundedParameter) and a quarter of the
    // box: the size of change the gradient method could not judge.
    const double range = upper[i] - lower[i];
    step[i] = range > 0.0 ? std::min(1.0, 0.25 * range) : 1.0;
  }
  nlopt::opt opt(nlopt::LN_BOBYQA, n);
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  PolishState state{&evaluator, {}, &out, std::max(start.cost, 1e-300), nullptr};
  opt.set_min_objective(Cost, &state);
  opt.set_initial_step(step);
  opt.set_maxeval(std::max(1, max_evaluations));
  opt.set_maxtime(std::max(1e-3, max_seconds));
  // A ten-thousandth of a scale is below anything a response resolves (as the requirement tuner).
  opt.set_xtol_abs(std::vector<double>(n, 1e-4));
  double f = 0.0;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(z, f);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;
  } catch (const nlopt::forced_stop&) {
    result = nlopt::FORCED_STOP;
  } catch (const std::exception& e) {
    if (state.error) std::rethrow_exception(state.error);
    out.termination = std::string("BOBYQA: ") + e.what();
    return out;
  }
  if (state.error) std::rethrow_exception(state.error);
  out.termination = "BOBYQA: " + DescribeNloptResult(result);
  return out;
}

}  // namespace derrick::solvers
