#include "derrick/control/reference_shaping.h"

#include <cmath>
#include <limits>
#include <string>

namespace derrick::control {

double NoPipeSubmergedWeight(const model::RigParams& p) {
  return NoPipeSubmergedWeight(model::MakeHookParams<double>(p, 0.0), p.m_cable0);
}

double DecelerationTimeConstant(double alpha) {
  if (!(alpha >= 0.0 && alpha <= 1.0)) {
    throw InputError("deceleration distance (Table 5.1): alpha must be in [0, 1], got " + std::to_string(alpha));
  }
  if (alpha == 0.0) return std::numeric_limits<double>::infinity();
  // (1 + x)·e^(−x) falls monotonically from 1 at x = 0 (its derivative is −x·e^(−x)), so the root is
  // unique; bracket it, then bisect to the last bit, which is robust for every α in (0, 1].
  auto f = [alpha](double x) { return (1.0 + x) * std::exp(-x) - alpha; };
  double lo = 0.0, hi = 1.0;
  while (f(hi) > 0.0) {
    lo = hi;
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double DecelerationDistanceCoefficientAt(double wn_ti) {
  if (!(wn_ti >= 0.0)) throw InputError("deceleration distance (5.72): wn*ti must be >= 0");
  if (std::isinf(wn_ti)) return 2.0;
  return 2.0 - (wn_ti + 2.0) * std::exp(-wn_ti);  // (5.72)
}

double DecelerationDistanceCoefficient(double alpha) {
  return DecelerationDistanceCoefficientAt(DecelerationTimeConstant(alpha));
}

double DecelerationDistanceCoefficient(double alpha, double zeta) {
  if (!(zeta > 0.0)) throw InputError("deceleration distance: zeta must be > 0, got " + std::to_string(zeta));
  DecelerationTimeConstant(alpha);  // validates α
  // Without overshoot (ξ ≥ 1) r stays positive and α = 0 is never reached: the whole ∫r = 2ξ/ωn.
  // With ξ < 1 the response crosses zero, and the cut (also at α = 0) happens at the first crossing.
  if (alpha == 0.0 && zeta >= 1.0) return 2.0 * zeta;
  // ωn = 1: the coefficient is the distance in units of VSL/ωn. An overdamped filter decays on the
  // slow time constant ≈ 2ξ/ωn, so the step grows with ξ to keep the number of steps bounded.
  const double h = 1e-3 * std::max(1.0, zeta);
  SecondOrderShaper<double> s(1.0, zeta, h);
  s.Reset(1.0, 0.0);
  const long max_steps = static_cast<long>(1e4 / h);
  for (long k = 0; k < max_steps; ++k) {
    const double r0 = s.speed(), d0 = s.distance();
    s.Update(0.0);
    if (s.speed() <= alpha) {
      const double frac = (r0 - alpha) / (r0 - s.speed());
      return d0 + frac * (s.distance() - d0);
    }
  }
  return 2.0 * zeta;
}

}  // namespace derrick::control
