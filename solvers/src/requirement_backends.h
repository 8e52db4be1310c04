#pragma once

// The optimisers of requirement tuning (requirement_tuner.h), each driving the one formulation of
// requirement_evaluator.h: NLopt's derivative-free and global methods (requirement_nlopt.cc) and
// Ipopt on the smooth envelope (requirement_ipopt.cc). Every point they evaluate goes through the
// evaluator, which keeps the best; their own answer only matters through that record.

#include <string>

#include "derrick/solvers/requirement_tuner.h"
#include "requirement_evaluator.h"

namespace derrick::solvers {

/// The outcome of one optimiser run: its termination in words, and whether it failed as software
/// (bad arguments, out of memory), as opposed to stopping without meeting the requirements.
struct RunOutcome {
  std::string message;
  bool failed = false;
};

/// kCobyla, kBobyqa, kIsres or kCrs2Local from the evaluator's start, within its remaining
/// evaluation and time budget (seeded from options.seed for the global methods).
RunOutcome RunRequirementNlopt(RequirementMethod method, RequirementEvaluator& evaluator,
                               const RequirementOptions& options);

/// kIpoptEnvelope from the evaluator's start; Ipopt's final iterate is evaluated and recorded.
RunOutcome RunRequirementIpopt(RequirementEvaluator& evaluator, const RequirementOptions& options);

}  // namespace derrick::solvers
