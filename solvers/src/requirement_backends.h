#pragma once

// The optimisers of requirement tuning (requirement_tuner.h), each driving the one formulation of
// requirement_evaluator.h: NLopt's derivative-free and global methods (requirement_nlopt.cc) and
// Ipopt on the smooth envelope (requirement_ipopt.cc). Every point they evaluate goes through the
// evaluator, which keeps the best; their own answer only matters through that record.
//
// Each returns how the optimiser itself ended (status, termination, iterations; final_cost is the
// front door's): kFailed only when it failed as software (bad arguments, out of memory, an
// exception), as opposed to stopping without meeting the requirements, which the front door judges.

#include "derrick/solvers/requirement_tuner.h"
#include "derrick/solvers/solver_status.h"
#include "requirement_evaluator.h"

namespace derrick::solvers {

/// kCobyla, kBobyqa, kIsres or kCrs2Local from the evaluator's start, within its remaining
/// evaluation and time budget (seeded from options.seed for the global methods).
/// NLopt's own stopping tests are kConverged (NloptStatus); iterations count the method's evaluations.
SolverOutcome RunRequirementNlopt(RequirementMethod method, RequirementEvaluator& evaluator,
                                  const RequirementOptions& options);

/// kIpoptEnvelope from the evaluator's start; Ipopt's final iterate is evaluated and recorded. Ipopt's
/// Solve_Succeeded is kConverged (its KKT error in `optimality`), its stop on the evaluation budget or
/// the time limit kIterationLimit or kTimeLimit, its software failures kFailed, every other end
/// (an acceptable level, local infeasibility of the envelope, a restoration failure) kStalled.
SolverOutcome RunRequirementIpopt(RequirementEvaluator& evaluator, const RequirementOptions& options);

}  // namespace derrick::solvers
