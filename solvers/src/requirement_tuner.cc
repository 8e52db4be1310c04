#include "derrick/solvers/requirement_tuner.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "derrick/input_error.h"
#include "requirement_backends.h"
#include "requirement_evaluator.h"

namespace derrick::solvers {
namespace {

constexpr double kNoBound = 1e300;  // BoundedParameter's "no bound"

void Validate(const RequirementProblem& problem, const RequirementOptions& options) {
  const std::string where = "requirement tuning";
  ValidateBoundedParameters(problem.parameters, where);
  if (!problem.response) throw InputError(where + ": no response model");
  if (problem.response->num_parameters() != static_cast<int>(problem.parameters.size())) {
    std::ostringstream os;
    os << where << ": the response model takes " << problem.response->num_parameters() << " parameters, "
       << problem.parameters.size() << " are tuned";
    throw InputError(os.str());
  }
  const int m = problem.response->num_residuals();
  if (m < 3) throw InputError(where + ": the response needs at least 3 samples");
  if (!(problem.sample_time > 0.0) || !std::isfinite(problem.sample_time)) {
    throw InputError(where + ": the sample time must be > 0");
  }
  if (!std::isfinite(problem.target) || problem.target == 0.0) {
    throw InputError(where + ": the target must be finite and non-zero");
  }
  if (!std::isfinite(problem.step_time) || problem.step_time > (m - 2) * problem.sample_time) {
    throw InputError(where + ": the step time must leave at least 2 samples of the response after it");
  }
  ValidateStepRequirements(problem.requirements, where);
  const StepRequirements& r = problem.requirements;
  if (!std::isfinite(r.rise_time) && !std::isfinite(r.settling_time) && !std::isfinite(r.overshoot) &&
      !std::isfinite(r.steady_state_error)) {
    throw InputError(where + ": no finite requirement to meet");
  }
  if (options.max_evaluations < 1) throw InputError(where + ": max_evaluations must be >= 1");
  if (!(options.max_seconds > 0.0)) throw InputError(where + ": max_seconds must be > 0");
  if (options.threads < 1) throw InputError(where + ": threads must be >= 1");
  if (options.method == RequirementMethod::kIsres || options.method == RequirementMethod::kCrs2Local) {
    for (const BoundedParameter& p : problem.parameters) {
      if (p.lower <= -kNoBound || p.upper >= kNoBound) {
        throw InputError(where + ": the global method " + ToString(options.method) + " needs finite bounds, and '" +
                         p.name + "' has none");
      }
    }
  }
}


}  // namespace

std::string ToString(RequirementMethod method) {
  switch (method) {
    case RequirementMethod::kCobyla: return "cobyla";
    case RequirementMethod::kBobyqa: return "bobyqa";
    case RequirementMethod::kIsres: return "isres";
    case RequirementMethod::kCrs2Local: return "crs2";
    case RequirementMethod::kIpoptEnvelope: return "ipopt";
  }
  return "unknown";
}

RequirementMethod ParseRequirementMethod(const std::string& name) {
  for (RequirementMethod m : {RequirementMethod::kCobyla, RequirementMethod::kBobyqa, RequirementMethod::kIsres,
                              RequirementMethod::kCrs2Local, RequirementMethod::kIpoptEnvelope}) {
    if (name == ToString(m)) return m;
  }
  throw InputError("unknown requirement method '" + name + "' (expected cobyla, bobyqa, isres, crs2 or ipopt)");
}

RequirementResult SolveRequirements(const RequirementProblem& problem, const RequirementOptions& options) {
  Validate(problem, options);
  RequirementEvaluator evaluator(problem, options);
  RequirementResult result;

  result.parameters = InitialValues(problem.parameters);
  result.final_cost = NAN;
  std::vector<double> y;
  if (!evaluator.Simulate(evaluator.z0().data(), y)) {
    result.status = SolverStatus::kFailed;
    result.termination = "the response cannot be simulated at the initial parameters";
    result.initial_cost = NAN;
    result.evaluations = evaluator.evaluations();
    result.wall_s = evaluator.elapsed();
    return result;
  }
  // J₀ first, so that every recorded point, the start included, carries the same objective.
  result.initial_cost = evaluator.Ise(y);
  evaluator.SetInitialIse(result.initial_cost);
  result.initial = evaluator.Record(evaluator.z0().data(), &y).info;

  // How the optimiser ended; the requirements, checked below, may overrule it.
  static_cast<SolverOutcome&>(result) = options.method == RequirementMethod::kIpoptEnvelope
                                            ? RunRequirementIpopt(evaluator, options)
                                            : RunRequirementNlopt(options.method, evaluator, options);
  result.final_cost = NAN;

  const RequirementPoint best = *evaluator.best();
  result.parameters = evaluator.ToParameters(best.z.data());
  // The report comes from a separate simulation at the returned parameters, not from the
  // optimiser's bookkeeping.
  const bool ok = best.ok && evaluator.Simulate(best.z.data(), y);
  if (ok) {
    result.final = ComputeStepInfo(evaluator.times(), y, problem.target, problem.step_time, problem.requirements.band);
    result.checks = CheckRequirements(result.final, problem.requirements);
    result.final_cost = evaluator.Ise(y);
    result.met =
        std::all_of(result.checks.begin(), result.checks.end(), [](const RequirementCheck& c) { return c.met; });
  }
  if (!ok) {
    result.met = false;
    result.status = SolverStatus::kFailed;
    result.termination += "; the response cannot be simulated again at the returned parameters";
  } else if (result.status == SolverStatus::kFailed) {
    result.met = false;
  } else if (!result.met) {
    result.status = SolverStatus::kInfeasible;
  }
  result.evaluations = evaluator.evaluations();
  result.wall_s = evaluator.elapsed();
  return result;
}

}  // namespace derrick::solvers
