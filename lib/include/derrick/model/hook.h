#pragma once

#include "derrick/model/drum.h"
#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::model {

/// (3.13) buoyancy factor BF = 1 − MD/HD.
template <typename T>
T BuoyancyFactor(const T& mud_density, const T& hook_density) {
  return T(1.0) - mud_density / hook_density;
}

/// Parameters of the hook and its load, (3.5) and (3.13)–(3.20).
template <typename T>
struct HookParams {
  T m_pipes;       ///< mpipes = NP·MP, kg
  T m_top;         ///< mT, kg
  T buoyancy;      ///< BF (3.13); 1 in air (the prototype, 10.4.1)
  T mud_friction;  ///< Kf, N·s/m
  T g;             ///< m/s²
  T lines;         ///< n
};

/// The hook of rig `p` (any scalar P: a Jet there carries derivatives with respect to MP, mT, Kf, …).
template <typename T, typename P>
HookParams<T> MakeHookParams(const BasicRigParams<P>& p, double pipes) {
  const P bf = ValueOf(p.mud_density) > 0.0 ? BuoyancyFactor(p.mud_density, p.hook_density) : P(1.0);
  return HookParams<T>{T(pipes * p.pipe_mass), T(p.m_top), T(bf), T(p.mud_friction), T(p.g), T(p.lines)};
}

/// The quantities of the vertical motion at one hook position, (3.5) and (3.18)–(3.19).
template <typename T>
struct HookLoad {
  DrumState<T> drum;
  T m_hook;           ///< mH(x) = mpipes + mT + mca(x), kg (3.5)
  T submerged_weight; ///< Ws(x) = mH·g·BF, N (3.13)
  T equivalent_mass;  ///< M = mH + n²/r²·Id, kg (3.18)
};

/// (3.35), in the form (3.19): M·v̇ = Ws − W − (n/r)·τD − Kf·v + Dv, with ẋ = v.
///
/// x is the hook position (m, positive downward) and v = ẋ (m/s). τD is the drum torque (N·m,
/// positive hoists), W the weight on bit (N) and Dv an external vertical disturbance (N).
/// (3.35) as printed carries −Kf·ẋ on the left-hand side, which would make mud friction push the
/// load along; (3.14) and (3.19) have the dissipative sign used here (docs/models.md).
/// The same class is the prototype hoist (10.2)–(10.3) with BF = 1 and Kf = 0.
template <typename T>
class VerticalMotion final {
 public:
  VerticalMotion(const HookParams<T>& hook, const DrumParams<T>& drum) : hook_(hook), drum_(drum) {}

  HookLoad<T> LoadAt(const T& x) const {
    HookLoad<T> l;
    l.drum = drum_.At(x);
    l.m_hook = hook_.m_pipes + hook_.m_top + l.drum.m_cable;
    l.submerged_weight = l.m_hook * hook_.g * hook_.buoyancy;
    l.equivalent_mass = l.m_hook + hook_.lines * hook_.lines / (l.drum.radius * l.drum.radius) * l.drum.inertia;
    return l;
  }

  /// v̇ from (3.19).
  T Acceleration(const HookLoad<T>& l, const T& v, const T& drum_torque, const T& wob, const T& disturbance) const {
    const T h0 = hook_.lines / l.drum.radius * drum_torque;
    return (l.submerged_weight - wob - h0 - hook_.mud_friction * v + disturbance) / l.equivalent_mass;
  }

  /// Drum torque that holds the load still at x with weight on bit W: (n/r)·τD = Ws − W.
  T StaticDrumTorque(const T& x, const T& wob) const {
    const HookLoad<T> l = LoadAt(x);
    return (l.submerged_weight - wob) * l.drum.radius / hook_.lines;
  }

  /// (3.18) fastline force Ff = τD/r + n·Id/r²·ẍ.
  static T FastlineForce(const HookLoad<T>& l, const T& drum_torque, const T& accel, const T& lines) {
    return drum_torque / l.drum.radius + lines * l.drum.inertia / (l.drum.radius * l.drum.radius) * accel;
  }

  const HookParams<T>& hook() const { return hook_; }
  const Drum<T>& drum() const { return drum_; }

 private:
  HookParams<T> hook_;
  Drum<T> drum_;
};

/// (3.20) hook speed from the drum speed: v = −(r/n)·φ̇.
template <typename T>
T HookSpeedFromDrum(const T& drum_speed, const T& radius, const T& lines) {
  return -radius / lines * drum_speed;
}

/// (10.1) hook position from the motor angle of the encoder: x = −r·θ/(n·RG).
template <typename T>
T HookPositionFromMotorAngle(const T& motor_angle, const T& radius, const T& lines, const T& gear_ratio) {
  return -radius * motor_angle / (lines * gear_ratio);
}

/// (3.17) as printed: Ws = Ff + Fd = Fd·(1 + 1/E) with Ff = Fd/E, the balance of a two-line reeving
/// (n = 2, the prototype). For n lines use the off-bottom form of (3.16) instead: Ws = (n/E)·Fd.
template <typename T>
T SubmergedWeightFromDeadline(const T& deadline_force, const T& efficiency) {
  return deadline_force * (T(1.0) + T(1.0) / efficiency);
}

/// (3.16) weight on bit from the deadline load cell: W = Ws − (n/E)·Fd − Kf·v.
/// Ws is the off-bottom submerged weight. Warning: (3.17) as printed, Ws = Fd·(1 + 1/E), holds for
/// two lines (n = 2, the prototype) only; with n lines the off-bottom balance of (3.16) is
/// Ws = (n/E)·Fd. Do not feed SubmergedWeightFromDeadline into this function for n ≠ 2.
template <typename T>
T WobFromDeadline(const T& submerged_weight, const T& deadline_force, const T& efficiency, const T& lines,
                  const T& mud_friction, const T& v) {
  return submerged_weight - lines / efficiency * deadline_force - mud_friction * v;
}

/// (10.4) prototype: WH = Fd·(1 + 1/E) + W, so W = WH − Fd·(1 + 1/E) (≈ WH − 2·Fd for E ≈ 1).
template <typename T>
T PrototypeWobFromDeadline(const T& hook_weight, const T& deadline_force, const T& efficiency) {
  return hook_weight - deadline_force * (T(1.0) + T(1.0) / efficiency);
}

/// (10.13) prototype WOB while drilling: W = (WH_Dr + mc1·n·(x − xDr)) − n·Fd, where WH_Dr and xDr are
/// the hook weight (N) and position latched when drilling starts, and mc1 the cable weight per metre (N/m).
template <typename T>
T PrototypeDrillingWob(const T& hook_weight_at_start, const T& cable_weight_per_m, const T& lines, const T& x,
                       const T& x_at_start, const T& deadline_force) {
  return hook_weight_at_start + cable_weight_per_m * lines * (x - x_at_start) - lines * deadline_force;
}

/// (10.3) static motor torque that holds a hook weight WH (N): τM = WH·r/(n·RG).
inline double StaticMotorTorque(double hook_weight, double radius, double lines, double gear_ratio) {
  return hook_weight * radius / (lines * gear_ratio);
}

}  // namespace derrick::model
