#pragma once

// The bit law of the joint estimators of [string state, rock stiffness] (DragBitString, the joint
// EKF, the MHE): the weight on bit W and the torque on bit Tb while the bit cuts, both linear in
// the rock stiffness ε,
//
//   W = ε·w(v, ωb),   Tb = ε·t(v, ωb),
//
// in one of two forms:
// - the thesis's (Cutting, the default, and what (7.12)–(7.15) assume): the drag-bit cutting terms
//   (3.25) alone, w = Rb·ξ·d, t = ½·Rb²·d with d = 2π·v/ωb;
// - the plant's (PlantSlip, lib/model's BitEnd in its slip phase): W = Wc + Wf, the wear-flat term
//   (3.26) Wf = Rb·ε·nb·ln when the plant's force model has it; Tb = the dry friction of the slip
//   phase (3.60) Rb·W·μb(ωb)·sign(ωb), μb = μcb + (μsb − μcb)·exp(−γb·|ωb|) (3.61), plus, where the
//   plant adds its drag-bit torque to the load (cutting_torque), ½·Rb²·ε·d (3.34) and ½·γ·μ·Rb·Wf; the
//   depth of cut d = 2π·v/|ωb| (3.32), as the plant computes it; and the bit's viscous term cb·ωb
//   (3.56), which the observers' string (observer_model.h) leaves out and the plant applies
//   whether or not the bit cuts (DragBitString adds it then too). The stick phase (|ωb| < Dw) is
//   not modelled: there the bit does not cut for the estimators (PlantBitLaw requires
//   min_bit_speed > Dw and ≥ the guard ε0 of (3.32)). With the wear-flat term the plant's W is
//   Rb·ε·nb·ln even at v ≤ 0; the estimators drop W there, as they do with the thesis's law.
// While v ≤ 0 or |ωb| < min_bit_speed the bit does not cut (DragBitCuts): no bit term, no W.

#include <cmath>
#include <numbers>

#include "derrick/estimators/rock_stiffness_estimator.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/scalar.h"

namespace derrick::estimators {

struct DragBitLaw {
  enum class Form { kCutting, kPlantSlip };

  /// Rb, ξ and min_bit_speed (γ of (7.13) is not used by the joint estimators).
  RockStiffnessParams bit;
  Form form = Form::kCutting;
  // kPlantSlip only:
  bool cutting_torque = false;  ///< the plant adds the cutting torque (3.34) to the bit load
  double wear_flat = 0.0;       ///< nb·ln (m) when the plant's W has the wear-flat term (3.26), else 0
  double wear_flat_torque_arm = 0.0;  ///< ½·γ·μ·Rb (m): Tf = this·Wf (3.26), with cutting_torque
  double mu_static = 0.0, mu_coulomb = 0.0, stribeck_decay = 0.0;  ///< μsb, μcb, γb (3.59)–(3.62)
  double bit_damping = 0.0;  ///< cb (3.56), N·m·s/rad

  /// The thesis's law with these Rb, ξ, min_bit_speed (so a RockStiffnessParams is a law).
  DragBitLaw(const RockStiffnessParams& params) : bit(params) {}  // NOLINT(google-explicit-constructor)
  DragBitLaw() = default;
};

/// The plant's slip law of a rig with these bit options (lib/model's BitEnd), with Rb, ξ and
/// min_bit_speed from `rock`. Throws InputError for a shock sub (its torque is not in the law) or a
/// min_bit_speed within the stick band Dw or below the guard ε0.
DragBitLaw PlantBitLaw(const RockStiffnessParams& rock, const model::RigParams& p, const model::BitEndOptions& options);

/// Throws InputError unless Rb, ξ > 0, min_bit_speed ≥ 0 (RockStiffnessEstimator's checks), the
/// initial estimate is finite and, for the plant's form, the friction coefficients are ≥ 0 with
/// μcb ≤ μsb, nb·ln and the wear-flat arm ≥ 0, and min_bit_speed > 0 (the law divides by |ωb|).
void ValidateDragBitLaw(const DragBitLaw& law, double initial_stiffness);

/// Whether the drag bit cuts: v > 0 and |ωb| ≥ min_bit_speed (the branch is taken on the value of
/// ωb, so a Jet sees the cutting or the non-cutting model, not a blend).
template <typename T>
bool DragBitCuts(const DragBitLaw& law, double rop, const T& bit_speed) {
  return rop > 0.0 && std::abs(ValueOf(bit_speed)) >= law.bit.min_bit_speed;
}

/// W (N) while the bit cuts.
template <typename T>
T DragBitWeight(const DragBitLaw& law, double rop, const T& bit_speed, const T& stiffness) {
  const double rb = law.bit.bit_radius, c = 2.0 * std::numbers::pi * rb * law.bit.xi * rop;
  if (law.form == DragBitLaw::Form::kCutting) return T(c) * stiffness / bit_speed;  // (3.25)
  return (T(c) / Abs(bit_speed) + T(rb * law.wear_flat)) * stiffness;              // (3.25) + (3.26)
}

/// Tb (N·m) while the bit cuts.
template <typename T>
T DragBitLoad(const DragBitLaw& law, double rop, const T& bit_speed, const T& stiffness) {
  const double rb = law.bit.bit_radius, c = std::numbers::pi * rb * rb * rop;
  if (law.form == DragBitLaw::Form::kCutting) return T(c) * stiffness / bit_speed;  // (3.25)
  using std::exp;
  const T speed = Abs(bit_speed);
  const T mu = T(law.mu_coulomb) + T(law.mu_static - law.mu_coulomb) * exp(T(-law.stribeck_decay) * speed);  // (3.61)
  const T w = DragBitWeight(law, rop, bit_speed, stiffness);
  T load = T(law.bit_damping) * bit_speed + T(rb) * w * mu * T(ValueOf(bit_speed) < 0.0 ? -1.0 : 1.0);  // (3.56), slip
  if (law.cutting_torque) {  // the plant's bit load: Tc (3.34), and Tf (3.26) with the wear-flat term
    load += T(c) * stiffness / speed + T(law.wear_flat_torque_arm * rb * law.wear_flat) * stiffness;
  }
  return load;
}

}  // namespace derrick::estimators
