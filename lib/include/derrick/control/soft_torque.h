#pragma once

#include <cmath>

#include "derrick/control/loop_input.h"
#include "derrick/control/pi_controller.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// Gains of the soft-torque top-drive speed loop. Torques in N·m, speeds in rad/s.
template <typename T>
struct SoftTorqueGains {
  T kp;           ///< speed PI, N·m per rad/s; stiff: kp/Ir well above the string's frequency ω0
  T ki;           ///< speed PI, N·m per rad
  T torque_gain;  ///< kt, rad/s of speed-reference yield per N·m of high-passed string torque
  T high_pass;    ///< ωhp, corner of the first-order high-pass on the torque, rad/s; ≈ ω0/10
  /// Ir of the top drive, kg·m², to take the top drive's own acceleration torque out of the
  /// measured motor torque (see the class comment). 0 feeds back the raw motor torque.
  T top_drive_inertia;
  T u_max;            ///< |u| ≤ u_max
  T u_bias = T(0.0);  ///< feed-forward added to the output
};

/// kt = 2ζ/√(K·Ib): the torque gain that gives the BHA mode the damping ratio ζ when the top drive
/// follows its speed command closely. Derivation: with ωr = ωref − kt·Ts and the string torque
/// Ts = K·θ, θ = φr − φb, the BHA lump Ib·ω̇b = K·θ − Tb gives θ̈ + kt·K·θ̇ + (K/Ib)·θ = Ṫb/Ib,
/// a mode at ω0 = √(K/Ib) with damping ratio kt·√(K·Ib)/2. In words: the top drive becomes a damper
/// of 1/kt N·m·s/rad at the top of the string; ζ = 1 (kt = 2/√(K·Ib)) is the fastest decay without
/// overshoot. K is the string's torsional stiffness (the physical convention: G·JP/L).
template <typename T>
T SoftTorqueGain(const T& stiffness, const T& bha_inertia, const T& damping_ratio) {
  using std::sqrt;
  return T(2.0) * damping_ratio / sqrt(stiffness * bha_inertia);
}

/// Soft-torque top-drive speed controller (thesis 5.8.4, Shell's STRS): a stiff speed PI whose
/// reference yields to the high-passed torque in the string,
///
///   Ts,k   = τk − Ir·(ωk − ωk−1)/h                    string torque on the top drive
///   yk     = a·(yk−1 + Ts,k − Ts,k−1),  a = 1/(1 + ωhp·h)   high-pass (backward Euler)
///   ωcmd,k = r − kt·yk
///   u      = u_bias + kp·(ωcmd − ω) + ki·∫(ωcmd − ω)·dt     (forward Euler, clamped, conditional integration)
///
/// with τ = LoopInput::actuator_torque (the measured motor torque), ω = LoopInput::measurement
/// (top-drive speed) and r = LoopInput::reference. The thesis describes the system only in words:
/// "when the bit is trying to slow down and stick, soft torque will speed up rotation of the top
/// drive ... when the bit speeds up and tries to slip, soft torque will slow down the rotation",
/// with the same average speed, tuned to the inertias and the string. This is the published form of
/// that idea: torque feedback through a high-pass filter into the speed set point (Javanmardi &
/// Gaspard, "Soft torque rotary system reduces drillstring failures", Oil & Gas J., 1992; Sananikone,
/// Kamoshima & White, IADC/SPE 23891, 1992), which makes the top drive behave as a damper, not a
/// rigid end, for the torsional wave (Kyllingstad & Halsey, SPE Drilling Eng., 1988).
///
/// Why the top-drive inertia is subtracted: the motor torque also accelerates the top drive. Fed back
/// raw, it contains the controller's own output, and the loop u → τ → ωcmd → u has the gain kp·kt,
/// which at a stiff kp and the kt of SoftTorqueGain() is far above 1 (23 in the test's field
/// string). With an ideal actuator the sampled loop is then unstable; with the field actuator's lag
/// (ωn = 200 rad/s) it is stable but the softening is much weaker (in the test's scenario the
/// bit-speed oscillation left after 4 s is 0.22 rad/s with raw torque against 0.026 rad/s with
/// Ir subtracted). Ts = τ − Ir·ω̇ is the torque the string exerts, which the present command does
/// not move within the sample. With an ideal actuator τk is the torque held over the last sample and
/// Ts,k is exactly its mean string torque plus the top drive's friction (a near-constant that the
/// high-pass removes).
///
/// Tuning rule, from the string's first torsional mode ω0 = √(K/Ib) (K stiffness, Ib BHA inertia,
/// given as parameters, e.g. model::StringCoefficients with the physical convention):
///   kt = SoftTorqueGain(K, Ib, ζ) with ζ ≈ 1, ωhp ≈ ω0/10 (passes the mode, removes the mean
///   torque so the average speed stays r), kp/Ir ≥ 10·ω0 and kp ≫ 1/kt (the PI must follow ωcmd at
///   ω0), ki ≈ kp·ω0/10 or lower.
/// With kt = 0 this is the plain stiff PI. Update() is allocation-free.
template <typename T>
class SoftTorqueController final {
 public:
  SoftTorqueController(const SoftTorqueGains<T>& g, double sample_time)
      : g_(g), h_(sample_time), pi_(PiGains<T>{g.kp, g.ki, g.u_max, g.u_bias}, sample_time) {
    if (!(sample_time > 0.0)) throw InputError("soft torque: sample_time must be > 0");
    if (!(ValueOf(g.high_pass) >= 0.0) || !(ValueOf(g.torque_gain) >= 0.0) || !(ValueOf(g.top_drive_inertia) >= 0.0)) {
      throw InputError("soft torque: high_pass, torque_gain and top_drive_inertia must be >= 0");
    }
    if (!(ValueOf(g.u_max) > 0.0)) throw InputError("soft torque: u_max must be > 0");
  }

  T Update(const LoopInput<T>& in) {
    if (!started_) {
      omega_prev_ = in.measurement;
      started_ = true;
      string_torque_ = in.actuator_torque;
      torque_prev_ = string_torque_;
    } else {
      string_torque_ = in.actuator_torque - g_.top_drive_inertia * (in.measurement - omega_prev_) / T(h_);
    }
    const T a = T(1.0) / (T(1.0) + g_.high_pass * T(h_));
    filtered_ = a * (filtered_ + string_torque_ - torque_prev_);
    torque_prev_ = string_torque_;
    omega_prev_ = in.measurement;

    command_ = in.reference - g_.torque_gain * filtered_;
    // The speed loop on the yielded command is the plain PI, with its conditional integration.
    return pi_.Update(T(command_ - in.measurement));
  }

  /// Back to the initial state; `integral` presets ∫e (e.g. holding torque / ki for a bumpless start).
  void Reset(const T& integral = T(0.0)) {
    started_ = false;
    filtered_ = command_ = string_torque_ = torque_prev_ = omega_prev_ = T(0.0);
    pi_.Reset(integral);
  }

  /// ωcmd of the last Update(), rad/s.
  const T& speed_command() const { return command_; }
  /// Ts of the last Update(), N·m.
  const T& string_torque() const { return string_torque_; }
  /// The high-passed Ts, N·m.
  const T& filtered_torque() const { return filtered_; }
  const SoftTorqueGains<T>& gains() const { return g_; }

 private:
  SoftTorqueGains<T> g_;
  double h_;
  bool started_ = false;
  PiController<T> pi_;
  T filtered_ = T(0.0), command_ = T(0.0);
  T string_torque_ = T(0.0), torque_prev_ = T(0.0), omega_prev_ = T(0.0);
};

static_assert(LoopController<SoftTorqueController<double>, double>, "SoftTorqueController implements the loop-controller contract (loop_input.h)");
// The double instantiation is compiled once, in lib/src/control/soft_torque.cc.
extern template class SoftTorqueController<double>;

}  // namespace derrick::control
