#include "requirement_backends.h"

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "derrick/check.h"
#include "nlopt_result.h"

namespace derrick::solvers {
namespace {

double Objective(unsigned, const double* z, double*, void* data) {
  return static_cast<RequirementEvaluator*>(data)->At(z).objective;
}

double PenalisedObjective(unsigned, const double* z, double*, void* data) {
  return static_cast<RequirementEvaluator*>(data)->At(z).penalised();
}

void Constraints(unsigned m, double* result, unsigned, const double* z, double*, void* data) {
  const RequirementPoint& point = static_cast<RequirementEvaluator*>(data)->At(z);
  for (unsigned i = 0; i < m; ++i) result[i] = point.g[i];
}

// One NLopt run from z (updated in place). Limits come from the evaluator's remaining budget, so
// that the runs of kCrs2Local share one.
SolverOutcome RunNlopt(nlopt::algorithm algorithm, bool constrained, bool penalised, int max_evaluations,
                       RequirementEvaluator& evaluator, std::vector<double>& z) {
  const int n = evaluator.num_parameters();
  nlopt::opt opt(algorithm, n);
  opt.set_lower_bounds(evaluator.lower());
  opt.set_upper_bounds(evaluator.upper());
  if (penalised) {
    opt.set_min_objective(PenalisedObjective, &evaluator);
  } else {
    opt.set_min_objective(Objective, &evaluator);
  }
  if (constrained) {
    opt.add_inequality_mconstraint(Constraints, &evaluator, std::vector<double>(evaluator.num_requirements(), 0.0));
  }
  // A first step of one scale (what a scale means, BoundedParameter), at most a quarter of the box.
  std::vector<double> step(n);
  for (int j = 0; j < n; ++j) {
    const double range = evaluator.upper()[j] - evaluator.lower()[j];
    step[j] = range > 0.0 ? std::min(1.0, 0.25 * range) : 1.0;
  }
  opt.set_initial_step(step);
  opt.set_maxeval(std::max(1, max_evaluations));
  opt.set_maxtime(std::max(1e-3, evaluator.remaining_seconds()));
  // A ten-thousandth of a scale is below anything a step response resolves.
  opt.set_xtol_abs(std::vector<double>(n, 1e-4));
  const std::string name = opt.get_algorithm_name();
  SolverOutcome out;
  const auto end = [&](nlopt::result r) {
    out.status = NloptStatus(r);
    out.termination = name + ": " + DescribeNloptResult(r);
  };
  double f = 0.0;
  try {
    end(opt.optimize(z, f));
  } catch (const nlopt::roundoff_limited&) {
    end(nlopt::ROUNDOFF_LIMITED);
  } catch (const nlopt::forced_stop&) {
    end(nlopt::FORCED_STOP);
  } catch (const std::exception& e) {
    out.status = SolverStatus::kFailed;
    out.termination = name + ": " + e.what();
  }
  out.iterations = opt.get_numevals();
  return out;
}

}  // namespace

SolverOutcome RunRequirementNlopt(RequirementMethod method, RequirementEvaluator& evaluator,
                                  const RequirementOptions& options) {
  DERRICK_CHECK(method != RequirementMethod::kIpoptEnvelope, "the Ipopt method dispatched to NLopt");
  std::vector<double> z = evaluator.z0();
  switch (method) {
    case RequirementMethod::kCobyla:
      return RunNlopt(nlopt::LN_COBYLA, true, false, evaluator.remaining_evaluations(), evaluator, z);
    case RequirementMethod::kBobyqa:
      return RunNlopt(nlopt::LN_BOBYQA, false, true, evaluator.remaining_evaluations(), evaluator, z);
    case RequirementMethod::kIsres:
      nlopt::srand(options.seed);
      return RunNlopt(nlopt::GN_ISRES, true, false, evaluator.remaining_evaluations(), evaluator, z);
    case RequirementMethod::kCrs2Local: {
      nlopt::srand(options.seed);
      const SolverOutcome global =
          RunNlopt(nlopt::GN_CRS2_LM, false, true, evaluator.remaining_evaluations() / 2, evaluator, z);
      if (global.status == SolverStatus::kFailed || evaluator.remaining_evaluations() <= 0 ||
          evaluator.remaining_seconds() <= 0.0) {
        return global;
      }
      // Refine from the best point of the global search, which may differ from CRS2's own
      // answer when the penalty hid a feasible point. The refinement's end is the run's.
      z = evaluator.best()->z;
      SolverOutcome local = RunNlopt(nlopt::LN_COBYLA, true, false, evaluator.remaining_evaluations(), evaluator, z);
      local.termination = global.termination + "; then " + local.termination;
      local.iterations += global.iterations;
      return local;
    }
    case RequirementMethod::kIpoptEnvelope: break;
  }
  return {};
}

}  // namespace derrick::solvers
