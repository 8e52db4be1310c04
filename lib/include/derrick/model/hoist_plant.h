#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "derrick/sim/plant_concept.h"

#include "derrick/model/actuator.h"
#include "derrick/model/drawworks_brake.h"
#include "derrick/model/gearbox.h"
#include "derrick/model/hook.h"
#include "derrick/model/rig_params.h"

namespace derrick::model {

/// Inputs of the hoist, held constant over one integration step.
template <typename T>
struct HoistInput {
  T motor_command;  ///< drawworks motor torque command uA, N·m (positive hoists)
  T wob;            ///< weight on bit W, N (0 off bottom)
  T disturbance;    ///< Dv, N (positive pushes down)
  /// What the drawworks brake can carry now, N·m at the drum (0 = released; drawworks_brake.h).
  double brake_capacity = 0.0;
};

/// The drawworks and hook: actuator (3.1) → gearbox (3.2) → drum (3.4)–(3.9) → hook (3.19).
///
/// State x = [τA, τ̇A, x, v]: actuator torque and its rate, hook position (m, positive down) and
/// hook speed (m/s). The field rig (chapters 3–9) and the prototype hoist (10.2)–(10.4) are this
/// class with their parameter sets. Logged signals: see kSignalNames.
template <typename T>
class HoistPlant final {
 public:
  using Scalar = T;
  static constexpr int kStateSize = 4;
  using State = Eigen::Matrix<T, 4, 1>;
  using Input = HoistInput<T>;

  HoistPlant(const ActuatorParams<T>& actuator, const HookParams<T>& hook, const DrumParams<T>& drum, const T& gear_ratio)
      : actuator_(actuator), motion_(hook, drum), gear_ratio_(gear_ratio) {}

  int num_states() const { return 4; }
  static const char* StateName(int i) {
    static const char* names[] = {"drawworks_torque", "drawworks_torque_rate", "hook_position", "hook_speed"};
    return names[i];
  }
  static const char* StateUnit(int i) {
    static const char* units[] = {"N.m", "N.m/s", "m", "m/s"};
    return units[i];
  }

  void CalcDerivatives(const State& x, const Input& u, State& xdot) const {
    actuator_.CalcDerivatives(x[0], x[1], u.motor_command, xdot.data());
    const T motor_drum_torque = DrumTorque(actuator_.Output(x[0], u.motor_command), gear_ratio_);
    const HookLoad<T> load = motion_.LoadAt(x[2]);
    const T drum_torque = motor_drum_torque + DrawworksBrakeTorque(motion_, load, x[3], motor_drum_torque, u.wob,
                                                                   u.disturbance, u.brake_capacity);
    xdot[2] = x[3];
    xdot[3] = motion_.Acceleration(load, x[3], drum_torque, u.wob, u.disturbance);
  }

  /// Motor torque that holds the hook still at x (with weight on bit W), for initial states.
  T StaticMotorTorque(const T& x, const T& wob) const { return motion_.StaticDrumTorque(x, wob) / gear_ratio_; }

  /// A state at rest at position x, with the actuator already holding the load.
  State RestingState(const T& x, const T& wob) const {
    State s;
    s << StaticMotorTorque(x, wob), T(0.0), x, T(0.0);
    return s;
  }

  static constexpr std::array<const char*, 6> kSignalNames = {
      "hook_position", "hook_speed", "motor_torque", "drum_radius", "equivalent_mass", "submerged_weight"};
  static constexpr std::array<const char*, 6> kSignalUnits = {"m", "m/s", "N.m", "m", "kg", "N"};
  void EvaluateSignals(const State& x, const Input& u, double* out) const {
    const HookLoad<T> load = motion_.LoadAt(x[2]);
    out[0] = ValueOf(x[2]);
    out[1] = ValueOf(x[3]);
    out[2] = ValueOf(actuator_.Output(x[0], u.motor_command));
    out[3] = ValueOf(load.drum.radius);
    out[4] = ValueOf(load.equivalent_mass);
    out[5] = ValueOf(load.submerged_weight);
  }

  const VerticalMotion<T>& motion() const { return motion_; }
  const Actuator<T>& actuator() const { return actuator_; }
  const T& gear_ratio() const { return gear_ratio_; }

 private:
  Actuator<T> actuator_;
  VerticalMotion<T> motion_;
  T gear_ratio_;
};

template <typename T, typename P>
ActuatorParams<T> MakeDrawworksActuator(const BasicRigParams<P>& p, bool ideal = false) {
  return ActuatorParams<T>{T(p.actuator_wn), T(p.actuator_zeta), T(p.drawworks_torque_max), ideal};
}
template <typename T, typename P>
ActuatorParams<T> MakeTopDriveActuator(const BasicRigParams<P>& p, bool ideal = false) {
  return ActuatorParams<T>{T(p.actuator_wn), T(p.actuator_zeta), T(p.top_drive_torque_max), ideal};
}

/// The hoist of a rig preset with `pipes` pipes on the hook.
template <typename T, typename P>
HoistPlant<T> MakeHoistPlant(const BasicRigParams<P>& p, double pipes, bool ideal_actuator = false) {
  return HoistPlant<T>(MakeDrawworksActuator<T>(p, ideal_actuator), MakeHookParams<T>(p, pipes), MakeDrumParams<T>(p),
                       T(p.rg));
}

static_assert(sim::LoggedPlant<HoistPlant<double>>, "HoistPlant implements the plant contract (sim/plant_concept.h)");
// The double instantiation (state size at run time) is compiled once, in lib/src/model/hoist_plant.cc.
extern template class HoistPlant<double>;

}  // namespace derrick::model
