#pragma once

// Internal to derrick::solvers: the derivative-free polish that may follow the bounded
// Levenberg–Marquardt method when it stops short of a stationary point
// (LeastSquaresOptions::polish).
//
// Why: a gradient method stalls with a large optimality measure when the cost is not smooth at the
// scale of its steps (a learning network inside the loop, a saturating controller): the Jet
// derivatives are exact for the smooth piece the point lies in, but that piece ends far below any
// step the method takes, so no step it predicts lowers the cost. BOBYQA (Powell 2009, NLopt's
// LN_BOBYQA) models the cost from its values alone, over steps of the size it samples, within the
// same box: what an engineer reaches for next in Simulink Design Optimization (pattern search) or
// SciPy (Powell's methods) on such a cost.

#include <string>

#include <Eigen/Core>

#include "least_squares_evaluator.h"

namespace derrick::solvers {

struct PolishOutcome {
  Evaluation best;           ///< the lowest-cost point found (the start when nothing was lower)
  int evaluations = 0;       ///< cost evaluations (simulations) the polish made
  std::string termination;   ///< NLopt's reason, in words
};

/// BOBYQA on f(z) = Σ w·‖r‖² from `start` within the layout's box, at most `max_evaluations`
/// simulations and `max_seconds`. A point that cannot be simulated counts as an infinite cost.
/// Never returns a point worse than the start.
PolishOutcome PolishWithBobyqa(ProblemEvaluator& evaluator, const ProblemLayout& layout, const Evaluation& start,
                               int max_evaluations, double max_seconds);

}  // namespace derrick::solvers
