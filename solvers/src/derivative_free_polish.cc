#include "derivative_free_polish.h"

#include <algorithm>
#include <exception>
#include <limits>
#include <vector>

#include <nlopt.hpp>

#include "nlopt_result.h"

namespace derrick::solvers {
namespace {

struct PolishState {
  ProblemEvaluator* evaluator;
  int n;
  Evaluation trial;
  PolishOutcome* out;
};

double Cost(unsigned n, const double* z, double*, void* data) {
  auto* s = static_cast<PolishState*>(data);
  const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(z, n);
  ++s->out->evaluations;
  if (!s->evaluator->Evaluate(point, false, &s->trial)) return std::numeric_limits<double>::infinity();
  const double cost = s->trial.cost;
  if (cost < s->out->best.cost) std::swap(s->out->best, s->trial);
  return cost;
}

}  // namespace

PolishOutcome PolishWithBobyqa(ProblemEvaluator& evaluator, const ProblemLayout& layout, const Evaluation& start,
                               int max_evaluations, double max_seconds) {
  const int n = layout.num_variables;
  PolishOutcome out;
  out.best = start;
  out.best.has_jacobian = false;  // what the caller needs next is the Jacobian at the point it keeps
  // BOBYQA needs room in every variable; a variable whose box is a point stays where it is.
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
  PolishState state{&evaluator, n, {}, &out};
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
    out.termination = std::string("BOBYQA: ") + e.what();
    return out;
  }
  out.termination = "BOBYQA: " + DescribeNloptResult(result);
  return out;
}

}  // namespace derrick::solvers
