#include "box_constrained_step.h"

#include <algorithm>
#include <cmath>

namespace derrick::solvers {

bool SolveBoxConstrainedStep(GaussNewtonModel& model, double mu, const Eigen::VectorXd& damping,
                             const Eigen::VectorXd& gradient, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                             Eigen::VectorXd& s, std::vector<StepBound>& bound) {
  const int n = static_cast<int>(gradient.size());
  s = Eigen::VectorXd::Zero(n);
  bound.assign(n, StepBound::kFree);
  // Start from the gradient: a variable on a bound that the gradient pushes outward is held.
  for (int i = 0; i < n; ++i) {
    if (lo[i] == hi[i] || (lo[i] == 0.0 && gradient[i] > 0.0)) {
      bound[i] = StepBound::kLower;
    } else if (hi[i] == 0.0 && gradient[i] < 0.0) {
      bound[i] = StepBound::kUpper;
    }
  }
  std::vector<bool> free(n);
  Eigen::VectorXd trial(n);
  for (int round = 0; round < 3 * n + 10; ++round) {
    for (int i = 0; i < n; ++i) {
      free[i] = bound[i] == StepBound::kFree;
      if (bound[i] == StepBound::kLower) s[i] = lo[i];
      if (bound[i] == StepBound::kUpper) s[i] = hi[i];
    }
    trial = s;
    if (!model.Solve(mu, damping, free, gradient, trial)) return false;
    // How far towards the solve the box lets the step go, and which variable stops it first.
    double alpha = 1.0;
    int blocking = -1;
    for (int i = 0; i < n; ++i) {
      if (!free[i] || trial[i] == s[i]) continue;
      const double limit = trial[i] < lo[i] ? lo[i] : trial[i] > hi[i] ? hi[i] : trial[i];
      if (limit == trial[i]) continue;
      const double a = (limit - s[i]) / (trial[i] - s[i]);
      if (a < alpha) alpha = std::max(a, 0.0), blocking = i;
    }
    if (blocking >= 0) {
      s += alpha * (trial - s);
      bound[blocking] = trial[blocking] < lo[blocking] ? StepBound::kLower : StepBound::kUpper;
      continue;
    }
    s = trial;
    // Multipliers of the held variables: q's gradient at s. One pushing inward is released (the
    // most negative, scaled by the damping's √D so the choice does not depend on units).
    const Eigen::VectorXd q = model.Product(s) + mu * damping.cwiseProduct(s) + gradient;
    int release = -1;
    double worst = 0.0;
    // Round-off in q must not release a variable the model holds: that would cycle.
    const double noise = 1e-12 * std::max(gradient.lpNorm<Eigen::Infinity>(), 1e-300);
    for (int i = 0; i < n; ++i) {
      if (bound[i] == StepBound::kFree || lo[i] == hi[i]) continue;
      const double wrong = bound[i] == StepBound::kLower ? -q[i] : q[i];
      const double scaled = wrong / std::sqrt(std::max(damping[i], 1e-300));
      if (wrong > noise && scaled > worst) worst = scaled, release = i;
    }
    if (release < 0) return true;
    bound[release] = StepBound::kFree;
  }
  return true;
}

}  // namespace derrick::solvers
