#include "derrick/estimators/drag_bit_string.h"

#include <cmath>

#include <ceres/jet.h>

#include "derrick/input_error.h"

namespace derrick::estimators {

DragBitLaw PlantBitLaw(const RockStiffnessParams& rock, const model::RigParams& p, const model::BitEndOptions& options) {
  DragBitLaw law(rock);
  law.form = DragBitLaw::Form::kPlantSlip;
  law.cutting_torque = options.cutting_torque;
  if (options.force_model == model::BitForceModel::kCuttingAndFriction) {
    law.wear_flat = p.blades * p.wear_flat;
    law.wear_flat_torque_arm = 0.5 * p.gamma_wear * p.mu_rock * p.bit_radius;
  }
  law.mu_static = p.mu_static_bit;
  law.mu_coulomb = p.mu_coulomb_bit;
  law.stribeck_decay = p.stribeck_decay;
  law.bit_damping = p.c_bit;
  if (options.absorber) {
    throw InputError("the estimators' plant bit law has no shock sub (its torque (5.80) is not in the law): use the "
                     "cutting law or a plant without the absorber");
  }
  if (!(rock.min_bit_speed > p.stick_band) || !(rock.min_bit_speed >= p.omega_guard)) {
    throw InputError("the estimators' plant bit law models the slip phase only: min_bit_speed must exceed the stick "
                     "band Dw and the guard eps0 of (3.32)");
  }
  return law;
}

void ValidateDragBitLaw(const DragBitLaw& law, double initial_stiffness) {
  static_cast<void>(RockStiffnessEstimator{law.bit, initial_stiffness});  // validates Rb, ξ, min_bit_speed
  if (law.form == DragBitLaw::Form::kCutting) return;
  const auto nonnegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonnegative(law.mu_static) || !nonnegative(law.mu_coulomb) || !nonnegative(law.stribeck_decay) ||
      !nonnegative(law.bit_damping) ||
      !nonnegative(law.wear_flat) || !nonnegative(law.wear_flat_torque_arm) || law.mu_coulomb > law.mu_static) {
    throw InputError("the estimators' plant bit law: friction coefficients, decay and wear-flat terms must be finite and "
                     ">= 0, with mu_coulomb_bit <= mu_static_bit (3.61)");
  }
  if (!(law.bit.min_bit_speed > 0.0)) {
    throw InputError("the estimators' plant bit law: min_bit_speed must be > 0 (the law divides by |bit speed|)");
  }
}

double DragBitTorque(const DragBitLaw& law, double wob, double rop, double bit_speed, double stiffness) {
  if (!DragBitCuts(law, rop, bit_speed)) return law.bit.bit_radius * wob / (2.0 * law.bit.xi);
  return DragBitLoad(law, rop, bit_speed, stiffness);
}

BitTermPartials DragBitLoadPartials(const DragBitLaw& law, double rop, double bit_speed, double stiffness) {
  using Jet = ceres::Jet<double, 2>;
  const Jet load = DragBitLoad(law, rop, Jet(bit_speed, 0), Jet(stiffness, 1));
  return {load.v[0], load.v[1]};
}

BitTermPartials DragBitWeightPartials(const DragBitLaw& law, double rop, double bit_speed, double stiffness) {
  using Jet = ceres::Jet<double, 2>;
  const Jet w = DragBitWeight(law, rop, Jet(bit_speed, 0), Jet(stiffness, 1));
  return {w.v[0], w.v[1]};
}

Eigen::MatrixXd DragBitJacobian(const DragBitString<double>& f, const Eigen::VectorXd& z, double rop) {
  const int ns = f.num_states() - 1;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(ns + 1, ns + 1);
  j.topLeftCorner(ns, ns) = Eigen::MatrixXd(f.a);
  const double wb = z(ns - 1);
  if (!DragBitCuts(f.bit, rop, wb)) {
    if (f.bit.form == DragBitLaw::Form::kPlantSlip) j.block(0, ns - 1, ns, 1) -= f.e_bit * f.bit.bit_damping;
    return j;
  }
  if (f.bit.form == DragBitLaw::Form::kCutting) {
    const double c = std::numbers::pi * f.bit.bit.bit_radius * f.bit.bit.bit_radius * rop;
    // −e_bit·c·ε/ωb: ∂/∂ωb = +e_bit·c·ε/ωb², ∂/∂ε = −e_bit·c/ωb.
    j.block(0, ns - 1, ns, 1) += f.e_bit * (c * z(ns) / (wb * wb));
    j.block(0, ns, ns, 1) = -f.e_bit * (c / wb);
    return j;
  }
  const BitTermPartials d = DragBitLoadPartials(f.bit, rop, wb, z(ns));
  j.block(0, ns - 1, ns, 1) -= f.e_bit * d.bit_speed;
  j.block(0, ns, ns, 1) = -f.e_bit * d.stiffness;
  return j;
}

}  // namespace derrick::estimators
