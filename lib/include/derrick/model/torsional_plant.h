#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "derrick/sim/plant_concept.h"

#include "derrick/model/actuator.h"
#include "derrick/model/drag_bit.h"
#include "derrick/model/friction.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_string.h"

namespace derrick::model {

/// Options of the bit end of the string that the thesis varies between experiments.
struct BitEndOptions {
  /// Add the cutting torque (3.34) to the bit load, as (3.36) does. The stick-slip model
  /// (3.49)–(3.50) of 9.1.2 uses the friction torque Tb alone, which is the default.
  bool cutting_torque = false;
  /// Fit the shock sub (5.80)–(5.82) above the BHA.
  bool absorber = false;
  /// (5.81) as printed puts no reaction of TVA on the top drive. Set this to apply −TVA there too,
  /// which conserves angular momentum (a physically consistent variant).
  bool absorber_reaction_on_top = false;
  BitForceModel force_model = BitForceModel::kCutting;
};

/// The bit-end quantities of one evaluation, for logging and tests.
template <typename T>
struct BitEndState {
  BitForces<T> forces;
  BitFrictionResult<T> friction;
  T applied;   ///< Teb (3.58), N·m
  T absorber;  ///< TVA (5.80), N·m
  T external;  ///< total external torque on the BHA lump, N·m
};

/// Bit-rock interaction shared by the torsional and the drilling plants: drag bit (3.32)–(3.34),
/// bit friction (3.56)–(3.62) and the shock sub (5.80). One implementation, used by both.
template <typename T>
class BitEnd final {
 public:
  BitEnd(const DragBitParams<T>& bit, const BitFrictionParams<T>& friction, const T& ka, const T& ca,
         const BitEndOptions& options)
      : bit_(bit, options.force_model), friction_(friction), ka_(ka), ca_(ca), options_(options) {}

  /// x points at the string state [φr ωr … φb ωb] of `string`.
  BitEndState<T> Evaluate(const TorsionalString<T>& string, const T* x, const T& hook_speed, const T& rock_stiffness,
                          BitContact contact) const {
    return Evaluate(string, x, string.TorqueOnBit(x), hook_speed, rock_stiffness, contact);
  }
  /// The same, with the string's torque on the bit already computed (the plants compute it once).
  BitEndState<T> Evaluate(const TorsionalString<T>& string, const T* x, const T& string_torque, const T& hook_speed,
                          const T& rock_stiffness, BitContact contact) const {
    const int n = string.elements();
    const T& omega_b = x[2 * n + 1];
    BitEndState<T> s;
    s.forces = bit_.Forces(hook_speed, omega_b, rock_stiffness, contact);
    s.absorber = options_.absorber ? AbsorberTorque(x[0], x[1], x[2 * n], omega_b, ka_, ca_) : T(0.0);
    const T load = options_.cutting_torque ? s.forces.torque : T(0.0);
    // Teb (3.58): everything on the bit lump except its own friction Tfb.
    s.applied = string_torque - friction_.params().c_bit * omega_b - load + s.absorber;
    s.friction = friction_.Evaluate(omega_b, s.applied, s.forces.wob);
    s.external = -s.friction.total - load + s.absorber;
    return s;
  }

  T TopReaction(const BitEndState<T>& s) const {
    return options_.absorber && options_.absorber_reaction_on_top ? T(-s.absorber) : T(0.0);
  }

  const BitEndOptions& options() const { return options_; }
  const DragBit<T>& bit() const { return bit_; }

 private:
  DragBit<T> bit_;
  BitFriction<T> friction_;
  T ka_, ca_;
  BitEndOptions options_;
};

template <typename T, typename P>
BitEnd<T> MakeBitEnd(const BasicRigParams<P>& p, const BitEndOptions& options) {
  return BitEnd<T>(MakeDragBitParams<T>(p), MakeBitFrictionParams<T>(p), T(p.k_absorber), T(p.c_absorber), options);
}

/// Inputs of the rotational plant, held over one step.
template <typename T>
struct TorsionalInput {
  T motor_command;   ///< top-drive torque command, N·m
  T hook_speed;      ///< v, m/s (positive down), which sets the depth of cut (3.32)
  T rock_stiffness;  ///< ε, Pa
  T disturbance;     ///< Dr, N·m on the top drive
  BitContact contact = BitContact::kOnBottom;
};

/// Top-drive actuator (3.1) + n-element string (3.43) + bit end, with the hook speed as an input.
///
/// This is the stick-slip model of 3.9.3 and 9.1.2, where the vertical speed is prescribed.
/// State x = [τA, τ̇A, φr, ωr, φ1, ω1, …, φb, ωb] (2n + 4 values). kElements fixes n at compile time
/// (fixed-size Eigen state, fastest); Eigen::Dynamic takes n at run time.
template <typename T, int kElements = Eigen::Dynamic>
class TorsionalPlant final {
 public:
  using Scalar = T;
  static constexpr int kStateSize = kElements == Eigen::Dynamic ? Eigen::Dynamic : 2 * kElements + 4;
  using State = Eigen::Matrix<T, kStateSize, 1>;
  using Input = TorsionalInput<T>;

  TorsionalPlant(const ActuatorParams<T>& actuator, const TorsionalString<T>& string, const BitEnd<T>& bit_end)
      : actuator_(actuator), string_(string), bit_end_(bit_end) {
    if (kElements != Eigen::Dynamic && string.elements() != kElements) {
      throw InputError("TorsionalPlant: compiled for " + std::to_string(kElements) + " elements, got " +
                       std::to_string(string.elements()));
    }
  }

  int num_states() const { return 2 * string_.elements() + 4; }
  std::string StateName(int i) const {
    if (i == 0) return "top_drive_torque";
    if (i == 1) return "top_drive_torque_rate";
    return string_.StateName(i - 2);
  }

  std::string StateUnit(int i) const {
    if (i < 2) return i == 0 ? "N.m" : "N.m/s";
    return TorsionalString<T>::StateUnit(i - 2);
  }

  void CalcDerivatives(const State& x, const Input& u, State& xdot) const {
    actuator_.CalcDerivatives(x[0], x[1], u.motor_command, xdot.data());
    const T* s = x.data() + 2;
    const BitEndState<T> b = bit_end_.Evaluate(string_, s, u.hook_speed, u.rock_stiffness, u.contact);
    const T tm = actuator_.Output(x[0], u.motor_command) + u.disturbance + bit_end_.TopReaction(b);
    string_.CalcDerivatives(s, tm, b.external, xdot.data() + 2);
  }

  BitEndState<T> BitEndAt(const State& x, const Input& u) const {
    return bit_end_.Evaluate(string_, x.data() + 2, u.hook_speed, u.rock_stiffness, u.contact);
  }

  static constexpr std::array<const char*, 11> kSignalNames = {
      "top_drive_speed", "bit_speed", "motor_torque", "wob", "bit_torque", "applied_torque",
      "static_friction", "dynamic_friction", "dry_friction", "friction_phase", "depth_of_cut"};
  static constexpr std::array<const char*, 11> kSignalUnits = {"rad/s", "rad/s", "N.m", "N", "N.m", "N.m",
                                                                "N.m",   "N.m",   "N.m", "1", "m"};
  void EvaluateSignals(const State& x, const Input& u, double* out) const {
    const BitEndState<T> b = BitEndAt(x, u);
    const int n = string_.elements();
    out[0] = ValueOf(x[3]);
    out[1] = ValueOf(x[2 * n + 3]);
    out[2] = ValueOf(actuator_.Output(x[0], u.motor_command));
    out[3] = ValueOf(b.forces.wob);
    out[4] = ValueOf(b.friction.total);
    out[5] = ValueOf(b.applied);
    out[6] = ValueOf(b.friction.static_limit);
    out[7] = ValueOf(b.friction.dynamic);
    out[8] = ValueOf(b.friction.dry);
    out[9] = static_cast<double>(static_cast<int>(b.friction.phase));
    out[10] = ValueOf(b.forces.depth_of_cut);
  }

  const TorsionalString<T>& string() const { return string_; }
  const Actuator<T>& actuator() const { return actuator_; }
  const BitEnd<T>& bit_end() const { return bit_end_; }

 private:
  Actuator<T> actuator_;
  TorsionalString<T> string_;
  BitEnd<T> bit_end_;
};

/// Everything that selects a string model from a rig preset.
struct StringOptions {
  double pipes = 100;
  int elements = 1;  ///< n; the thesis's "sections" are n + 1
  StringConvention convention = StringConvention::kThesis;
  InertiaSplit split = InertiaSplit::kEqual;
};

template <typename T, typename P>
TorsionalString<T> MakeTorsionalString(const BasicRigParams<P>& p, const StringOptions& o) {
  const BasicStringCoefficients<P> c = ComputeStringCoefficients(p, o.pipes, o.elements, o.convention, o.split);
  return TorsionalString<T>(MakeTorsionalParams<T>(c, p), o.elements);
}

/// The torsional plant of rig `p`, whose scalar P may differ from the plant's T (a double rig for a
/// Jet simulation over the gains; a Jet rig for derivatives with respect to the rig's constants).
template <typename T, int kElements = Eigen::Dynamic, typename P = double>
TorsionalPlant<T, kElements> MakeTorsionalPlant(const BasicRigParams<P>& p, const StringOptions& o, const BitEndOptions& b,
                                                bool ideal_actuator = false) {
  return TorsionalPlant<T, kElements>(MakeTopDriveActuator<T>(p, ideal_actuator), MakeTorsionalString<T>(p, o),
                                      MakeBitEnd<T>(p, b));
}

static_assert(sim::LoggedPlant<TorsionalPlant<double>>, "TorsionalPlant implements the plant contract (sim/plant_concept.h)");
static_assert(sim::LoggedPlant<TorsionalPlant<double, 1>>);
// The double instantiation (state size at run time) is compiled once, in lib/src/model/torsional_plant.cc.
extern template class TorsionalPlant<double>;

}  // namespace derrick::model
