#pragma once

// Internal to derrick::solvers: the two minimisers behind SolveLeastSquares. Both take a validated
// problem and return a LeastSquaresResult with the optimality measure of least_squares.h.

#include "derrick/solvers/least_squares.h"

namespace derrick::solvers {

/// Projected Levenberg–Marquardt with active-set identification (the default method).
///
/// Each iteration, at z with residuals r, Jacobian J and gradient g = Jᵀr (z = p/scale):
/// 1. Active set: a variable on a bound whose gradient pushes it outward starts held there.
/// 2. The step: min ½‖J s + r‖² + ½μ Σ D_i s_i² over the box l − z ≤ s ≤ u − z, solved exactly by
///    an active-set method (box_constrained_step.h); D = the running maximum of diag(JᵀJ)
///    (Marquardt's scaling, so the step does not depend on the parameters' units). The Newton step
///    is taken in the face the optimum lies on, not clipped into it, and a held variable is
///    released as soon as the model puts the optimum inside.
/// 3. The trial point z + s lies in the box; its reduction is compared with the model's
///    prediction, ρ = actual/predicted, and μ follows Nielsen's rule (×max(1/10, 1 − (2ρ − 1)³) on
///    success, ×2, 4, 8 … on failure; the 1/10 is Marquardt's factor, see the .cc).
///    A trial that cannot be simulated is a failure like a rise in the cost.
/// 4. After a successful step the Jacobian is needed at the new point; when the previous step
///    succeeded the trial is evaluated with its Jacobian at once (one Jet pass gives both), so a
///    successful step costs one simulation pass instead of two.
/// Converged only when the optimality measure ≤ options.optimality_tolerance. A trust region that
/// collapses (μ > 1e30) or three accepted steps in a row that lower the cost by less than the
/// function tolerance or move z by less than the parameter tolerance end the run as kStalled.
LeastSquaresResult SolveWithBoundedLevenbergMarquardt(const LeastSquaresProblem& problem,
                                                      const LeastSquaresOptions& options);

/// Ceres's Levenberg–Marquardt with box bounds (steps projected), for comparison and unbounded fits.
/// The end point's optimality is measured like the bounded method's; Ceres's own "converged" is
/// reported as converged only when that measure meets the tolerance, as kStalled otherwise.
LeastSquaresResult SolveWithCeresLevenbergMarquardt(const LeastSquaresProblem& problem,
                                                    const LeastSquaresOptions& options);

}  // namespace derrick::solvers
