#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "derrick/sim/plant_concept.h"

#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"

namespace derrick::model {

template <typename T>
struct DrillingInput {
  T drawworks_command;   ///< drawworks motor torque command, N·m
  T top_drive_command;   ///< top-drive motor torque command, N·m
  T rock_stiffness;      ///< ε, Pa
  T vertical_disturbance;    ///< Dv, N
  T rotational_disturbance;  ///< Dr, N·m (on the top drive)
  BitContact contact = BitContact::kOnBottom;
  /// What the drawworks brake can carry now, N·m at the drum (0 = released; drawworks_brake.h).
  double brake_capacity = 0.0;
};

/// The coupled drilling plant of 3.5: hoist (3.35) and torsional string (3.43) joined at the bit.
///
/// The bit's weight W (3.33) from the hook speed and the bit speed pushes back on the hook (3.35)
/// and sets the bit friction (3.59)–(3.60) of the string. State
/// x = [τA, τ̇A, x, v | τT, τ̇T, φr, ωr, …, φb, ωb] (2n + 8 values): the drawworks motor torque and
/// its rate, the hook, the top-drive motor torque and its rate, and the string.
template <typename T, int kElements = Eigen::Dynamic>
class DrillingPlant final {
 public:
  using Scalar = T;
  static constexpr int kStateSize = kElements == Eigen::Dynamic ? Eigen::Dynamic : 2 * kElements + 8;
  using State = Eigen::Matrix<T, kStateSize, 1>;
  using Input = DrillingInput<T>;

  DrillingPlant(const HoistPlant<T>& hoist, const Actuator<T>& top_drive, const TorsionalString<T>& string,
                const BitEnd<T>& bit_end)
      : hoist_(hoist), top_drive_(top_drive), string_(string), bit_end_(bit_end) {
    if (kElements != Eigen::Dynamic && string.elements() != kElements) {
      throw InputError("DrillingPlant: compiled for " + std::to_string(kElements) + " elements, got " +
                       std::to_string(string.elements()));
    }
  }

  int num_states() const { return 2 * string_.elements() + 8; }
  std::string StateName(int i) const {
    if (i < 4) return HoistPlant<T>::StateName(i);
    if (i == 4) return "top_drive_torque";
    if (i == 5) return "top_drive_torque_rate";
    return string_.StateName(i - 6);
  }

  std::string StateUnit(int i) const {
    if (i < 4) return HoistPlant<T>::StateUnit(i);
    if (i < 6) return i == 4 ? "N.m" : "N.m/s";
    return TorsionalString<T>::StateUnit(i - 6);
  }

  void CalcDerivatives(const State& x, const Input& u, State& xdot) const {
    const T* s = x.data() + 6;
    const BitEndState<T> b = bit_end_.Evaluate(string_, s, x[3], u.rock_stiffness, u.contact);
    // Hoist: actuator, drum and hook, with W from the bit.
    hoist_.actuator().CalcDerivatives(x[0], x[1], u.drawworks_command, xdot.data());
    const T motor_drum_torque = DrumTorque(hoist_.actuator().Output(x[0], u.drawworks_command), hoist_.gear_ratio());
    const HookLoad<T> load = hoist_.motion().LoadAt(x[2]);
    const T drum_torque = motor_drum_torque + DrawworksBrakeTorque(hoist_.motion(), load, x[3], motor_drum_torque,
                                                                   b.forces.wob, u.vertical_disturbance,
                                                                   u.brake_capacity);
    xdot[2] = x[3];
    xdot[3] = hoist_.motion().Acceleration(load, x[3], drum_torque, b.forces.wob, u.vertical_disturbance);
    // Top drive and string.
    top_drive_.CalcDerivatives(x[4], x[5], u.top_drive_command, xdot.data() + 4);
    const T tm = top_drive_.Output(x[4], u.top_drive_command) + u.rotational_disturbance + bit_end_.TopReaction(b);
    string_.CalcDerivatives(s, tm, b.external, xdot.data() + 6);
  }

  static constexpr std::array<const char*, 10> kSignalNames = {
      "hook_position", "hook_speed", "drawworks_torque", "top_drive_speed", "bit_speed",
      "top_drive_torque", "wob", "bit_torque", "friction_phase", "depth_of_cut"};
  static constexpr std::array<const char*, 10> kSignalUnits = {"m", "m/s", "N.m", "rad/s", "rad/s",
                                                                "N.m", "N", "N.m", "1", "m"};
  void EvaluateSignals(const State& x, const Input& u, double* out) const {
    const BitEndState<T> b = bit_end_.Evaluate(string_, x.data() + 6, x[3], u.rock_stiffness, u.contact);
    const int n = string_.elements();
    out[0] = ValueOf(x[2]);
    out[1] = ValueOf(x[3]);
    out[2] = ValueOf(hoist_.actuator().Output(x[0], u.drawworks_command));
    out[3] = ValueOf(x[7]);
    out[4] = ValueOf(x[2 * n + 7]);
    out[5] = ValueOf(top_drive_.Output(x[4], u.top_drive_command));
    out[6] = ValueOf(b.forces.wob);
    out[7] = ValueOf(b.friction.total);
    out[8] = static_cast<double>(static_cast<int>(b.friction.phase));
    out[9] = ValueOf(b.forces.depth_of_cut);
  }

  const HoistPlant<T>& hoist() const { return hoist_; }
  const Actuator<T>& top_drive() const { return top_drive_; }
  const TorsionalString<T>& string() const { return string_; }
  const BitEnd<T>& bit_end() const { return bit_end_; }

 private:
  HoistPlant<T> hoist_;
  Actuator<T> top_drive_;
  TorsionalString<T> string_;
  BitEnd<T> bit_end_;
};

template <typename T, int kElements = Eigen::Dynamic, typename P = double>
DrillingPlant<T, kElements> MakeDrillingPlant(const BasicRigParams<P>& p, const StringOptions& o, const BitEndOptions& b,
                                              bool ideal_actuators = false) {
  return DrillingPlant<T, kElements>(MakeHoistPlant<T>(p, o.pipes, ideal_actuators),
                                     Actuator<T>(MakeTopDriveActuator<T>(p, ideal_actuators)),
                                     MakeTorsionalString<T>(p, o), MakeBitEnd<T>(p, b));
}

static_assert(sim::LoggedPlant<DrillingPlant<double>>, "DrillingPlant implements the plant contract (sim/plant_concept.h)");
static_assert(sim::LoggedPlant<DrillingPlant<double, 1>>);
// The double instantiation (state size at run time) is compiled once, in lib/src/model/drilling_plant.cc.
extern template class DrillingPlant<double>;

}  // namespace derrick::model
