#pragma once

// The drawworks' friction brake (thesis 3.2: "the rotation of it is controlled by a power brake";
// 6.4's Cat 2 brake-only and Cat 0 stops set it). The thesis gives the brake no equations, so this is
// derrick's model: a dry-friction torque on the drum, of a capacity that the emergency-stop logic
// ramps up as the (spring-applied) brake sets, in Karnopp's form like the bit's friction (3.57):
//   slipping (|v| ≥ kBrakeStickSpeed): τbrake = capacity·sign(v), which hoists while the hook runs
//     down and lowers while it runs up (the drum torque is positive hoisting, v positive down);
//   sticking (|v| < kBrakeStickSpeed): the torque that holds the hook, M·v̇ = 0 in (3.19), plus the
//     torque that brings the residual speed to zero in kBrakeStickTime, both bounded by the capacity.
// The band is wide on purpose: one RK4 step changes the speed by about the braking deceleration
// times dt (10 m/s² × 1 ms = 10 mm/s), and a band narrower than that is jumped over every step, the
// brake slipping up and down and the hook creeping. 50 mm/s holds for steps up to kMaxBrakeStep
// (the simulate job refuses a longer one with [faults]); inside it the stick term brings the
// hook to rest smoothly (its 20 ms time constant is far above such steps, so RK4 is stable).

#include "derrick/model/hook.h"
#include "derrick/scalar.h"

namespace derrick::model {

inline constexpr double kBrakeStickSpeed = 0.05;  ///< m/s: below it the brake holds
inline constexpr double kBrakeStickTime = 0.02;   ///< s: the held hook's residual speed decays in this
/// s: the longest step the brake's band holds at a braking deceleration of up to 20 m/s²
/// (20 m/s² × 2.5 ms = 50 mm/s).
inline constexpr double kMaxBrakeStep = 2.5e-3;

/// The brake's drum torque (N·m, positive hoists) with the drum torque of the motors `drum_torque`
/// and everything else of (3.19) as given. `capacity` ≥ 0 is the torque the brake can carry now.
template <typename T>
T DrawworksBrakeTorque(const VerticalMotion<T>& motion, const HookLoad<T>& load, const T& v, const T& drum_torque,
                       const T& wob, const T& disturbance, double capacity) {
  if (!(capacity > 0.0)) return T(0.0);
  const T cap(capacity);
  if (ValueOf(Abs(v)) >= kBrakeStickSpeed) return cap * Sign(v);
  // (3.19) is linear in τD: v̇ = v̇0 − (n/r)·τ/M, so τ = (v̇0 + v/τs)·M·r/n gives v̇ = −v/τs.
  const T free_accel = motion.Acceleration(load, v, drum_torque, wob, disturbance);
  const T hold = (free_accel + v / T(kBrakeStickTime)) * load.equivalent_mass * load.drum.radius / motion.hook().lines;
  if (ValueOf(hold) > capacity) return cap;
  if (ValueOf(hold) < -capacity) return -cap;
  return hold;
}

}  // namespace derrick::model
