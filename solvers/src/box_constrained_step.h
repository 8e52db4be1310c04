#pragma once

// Internal to derrick::solvers: the Levenberg–Marquardt step inside the box.

#include <vector>

#include <Eigen/Core>

#include "gauss_newton_model.h"

namespace derrick::solvers {

/// Where a variable ends in a box-constrained step.
enum class StepBound { kFree, kLower, kUpper };

/// Minimises the damped Gauss–Newton model
///   q(s) = gᵀs + ½ sᵀ(JᵀJ + μ·diag(D)) s   subject to   lo ≤ s ≤ hi   (lo ≤ 0 ≤ hi),
/// by a primal active-set method (bounded-variable least squares, Stark & Parker 1995): solve on
/// the free variables with the others on their bounds; if that leaves the box, go as far as it
/// allows and hold the variable that blocked; when it stays inside, release the held variable whose
/// multiplier has the wrong sign, until none has. Each round is one damped solve of `model` in its
/// own linear algebra (QR, LDLᵀ or CHOLMOD). The result is the exact minimiser of the model in the
/// box, so a step never has to be clipped onto a bound (clipping a Newton step is what makes a
/// projected method creep along a face), and a variable held at the start is released as soon as
/// the model says the optimum lies inside.
///
/// Returns false when a solve fails (the caller raises μ). `bound` gives, per variable, the bound
/// it ends on, so the caller can put it there exactly. At most 3n + 10 rounds; q never rises from
/// one round to the next, so stopping at the cap still gives a descent step.
bool SolveBoxConstrainedStep(GaussNewtonModel& model, double mu, const Eigen::VectorXd& damping,
                             const Eigen::VectorXd& gradient, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                             Eigen::VectorXd& s, std::vector<StepBound>& bound);

}  // namespace derrick::solvers
