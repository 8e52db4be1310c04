#include "derrick/estimators/rock_stiffness_estimator.h"

#include <cmath>
#include <numbers>

#include "derrick/input_error.h"

namespace derrick::estimators {

RockStiffnessEstimator::RockStiffnessEstimator(const RockStiffnessParams& p, double initial) : p_(p), estimate_(initial) {
  if (!(p.gamma > 0.0) || !(p.bit_radius > 0.0) || !(p.xi > 0.0) || !(p.min_bit_speed >= 0.0) ||
      !std::isfinite(p.gamma) || !std::isfinite(initial)) {
    throw InputError("rock-stiffness estimator (7.13): gamma, bit radius and xi must be positive, min_bit_speed >= 0, "
                     "and the initial estimate finite");
  }
}

void RockStiffnessEstimator::Step(double dt, double wob, double rop, double wb) {
  if (std::abs(wb) < p_.min_bit_speed) return;
  const double d = 2.0 * std::numbers::pi * rop / wb;     // depth of cut per revolution
  const double h = 0.5 * p_.bit_radius * p_.bit_radius * d;  // T = h·ε
  if (h == 0.0) return;                                      // no cut: nothing to learn from
  const double torque = p_.bit_radius * wob / (2.0 * p_.xi);
  const double target = torque / h;
  estimate_ = target + (estimate_ - target) * std::exp(-p_.gamma * h * h * dt);
}

double RockStiffnessEstimator::TorqueOnBit(double wob, double rop, double wb) const {
  if (std::abs(wb) < p_.min_bit_speed) return p_.bit_radius * wob / (2.0 * p_.xi);
  return std::numbers::pi * p_.bit_radius * p_.bit_radius * rop * estimate_ / wb;
}

}  // namespace derrick::estimators
