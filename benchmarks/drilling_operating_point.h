#pragma once

// The drilling plant and operating point the benchmark programs time, shared so that they time
// the same thing: the field rig, 100 pipes, a 2-section string (one element) in the physical
// convention, stepped at dt = 1e-5 s.

#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"

namespace derrick::bench {

inline constexpr double kDt = 1e-5;

inline model::StringOptions TwoSections() {
  model::StringOptions o;
  o.pipes = 100;
  o.elements = 1;
  o.convention = model::StringConvention::kPhysical;
  return o;
}

// The operating point: the hoist holds the hook 1 m above x = 0 while it moves down at 3 ft/min,
// and the string turns at 6 rpm in the slip phase with the top drive balancing its friction. The
// inputs hold this point for the whole run, so the timing is of a realistic state (a hook that
// drifted kilometres away would time the drum-layer search instead).
inline constexpr double kHookSpeed = 3 * 0.3048 / 60;  // m/s, positive down
inline constexpr double kStringSpeed = 0.63;           // rad/s, 6 rpm
inline constexpr double kTopTorque = 0.65;  // N.m: cr·ω + Tcr + cb·ω + bit friction at 6 rpm
inline double HoldingTorque() {
  return model::MakeHoistPlant<double>(model::FieldRig(), 100).StaticMotorTorque(-1.0, 0.0);
}
template <class State>
void DrillingState(State& x) {
  x.setZero();
  x[0] = HoldingTorque();
  x[2] = -1.0;
  x[3] = kHookSpeed;
  x[4] = kTopTorque;
  x[7] = kStringSpeed;
  x[9] = kStringSpeed;
}

}  // namespace derrick::bench
