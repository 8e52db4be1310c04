#pragma once

// Autonomous drilling, thesis chapter 8 (field rig) and 10.5 (prototype).
//
// Each mode is a law that maps what is measured at the surface (WOB, top-drive torque, standpipe
// differential pressure, hook speed) to a hook speed reference for the drawworks speed loop, and
// the ROP mode also to a top-drive speed reference. The laws are static (no internal state): call
// them once per supervisor sample and hold the result.
//
//   control::RopMode<double> rop({.rop = 3 * units::kFeetPerMinute, .rpm = 60 * units::kRpm,
//                                 .rpm_max = 220 * units::kRpm, .wob_max = 650 * units::kPoundForce});
//   control::WobMode<double> wob({.wob = 50 * units::kPoundForce, .approach = WobApproach::kDifferenceRate});
//   control::AutonomousDriller<double> driller(rop, wob);          // "WOB and ROP modes ... used most often"
//   const auto ref = driller.Update(measured);                      // ref.hook_speed, ref.rotary_speed
//
// Conventions: SI, hook speed positive down (so on bottom it is the ROP), rotary speed in rad/s.
// All laws are templated on the scalar T (double or ceres::Jet) so that tuning can differentiate
// through them; branches are chosen on the value (ValueOf), as the thesis's piecewise laws are.
//
// What the thesis leaves open, and what derrick does (each law's comment repeats its part):
//  - (8.2) writes "v" without saying which speed. derrick uses the measured hook speed; a caller that
//    prefers the discrete iteration v_ref[k+1] = f(v_ref[k]) passes the previous reference instead.
//    Either way (8.2) cannot start from rest: v = 0 gives v_ref = 0 (v = 0 is an equilibrium of the
//    logistic law). The smallest change that starts it, WobModeParams::start_speed: below Wd the law
//    reads v as at least that speed, so from rest it asks for start_speed·(2 − W/Wd) > 0; at and
//    above Wd it reads the measured v, so its equilibrium stays W = Wd exactly. 0 (the default)
//    is the printed law.
//  - 8.3 (Delta-P) and 8.4 (Torque) print no law. derrick applies the law of (8.2) to ΔP and to the
//    top-drive torque: v_ref = v − v·(y − yd)/yd, the same "difference rate" idea the prototype
//    uses in (10.14)–(10.15).
//  - Chapter 8: "The rate of penetration controller is always enabled during autonomous drilling and
//    serves as a limit to the maximum drilling rate allowed." AutonomousDriller therefore takes the
//    smallest of the enabled modes' references and the ROP, and never less than zero (it feeds the
//    bit, it does not hoist off bottom). The single laws are returned unclamped, as printed.
//  - 8.1 "first the rotational speed increases till its maximum value, to keep the weight on bit
//    unchanged, but after it reaches to its maximum value, the weight on bit will be compulsorily
//    increased": derrick uses the rotational law of (5.74) with the limit ωmax of (5.75).

#include <limits>
#include <numbers>
#include <optional>

#include "derrick/control/drilling_references.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// What the autonomous driller sees at one sample. SI; fill only what the enabled modes use.
template <typename T>
struct DrillingMeasurements {
  T wob = T(0.0);              ///< W, N: (3.16) on the field rig, (10.13) on the prototype
  T hook_speed = T(0.0);       ///< v, m/s, positive down (the ROP while on bottom)
  T rotary_speed = T(0.0);     ///< ω, rad/s (top drive; the bit's if an observer gives it)
  T topdrive_torque = T(0.0);  ///< N·m
  T delta_p = T(0.0);          ///< on-bottom minus off-bottom standpipe pressure, Pa
  T rock_stiffness = T(0.0);   ///< ε, Pa, known or estimated (WOB mode, first approach)
};


/// The law (8.2) writes for WOB, which derrick also uses for ΔP (8.3) and torque (8.4):
/// v_ref = v − v·(y − yd)/yd. It is a multiplicative correction, v scaled by 2 − y/yd: v holds when
/// y = yd, grows below yd (doubling at y = 0), reaches zero at y = 2·yd and reverses beyond.
/// yd must be non-zero.
template <typename T>
T DifferenceRateLaw(const T& v, const T& y, const T& y_set) {
  return v - v * (y - y_set) / y_set;
}

// ---------------------------------------------------------------------------------------------
// Field rig, chapter 8.

template <typename T>
struct RopModeParams {
  T rop;      ///< preset rate of penetration, m/s > 0 (9.4.1 holds 2 ft/min)
  T rpm;      ///< ωref, rad/s ≥ 0, the operator's top-drive speed
  T rpm_max;  ///< ωmax, rad/s ≥ ωref (Appendix A: 220 rpm)
  /// Wmax, N > 0: above it the rotary speed rises per (5.74). Infinite: pure ROP control.
  T wob_max;
};

/// 8.1 ROP mode: "the control system controls the drum rotational speed to maintain a preset rate
/// of penetration ... This control doesn't care to the amount of weight on bit". The hook speed
/// reference is the preset ROP. The rotary speed reference follows (5.74), clamped at ωmax (5.75):
///   ω_ref = ωref                              W ≤ Wmax
///   ω_ref = min(ωref + ωref·(W − Wmax)/Wmax, ωmax)  W > Wmax
/// so the rising rpm relieves the WOB until ωmax, after which the WOB rises with the rock.
/// Warning: (5.74) as printed is a static map from the measured W, not an integrator. With
/// W = 2πRbξε·v/ω (3.33) it settles where W = √(W0·Wmax), W0 being the WOB at ωref: it reduces the
/// excess, it does not hold W at Wmax. Fed back without lag in the top-drive loop it alternates
/// between two values; a top-drive speed loop slower than one sample makes it settle.
template <typename T>
class RopMode final {
 public:
  explicit RopMode(const RopModeParams<T>& p) : p_(p) {
    if (!(ValueOf(p.rop) > 0.0)) throw InputError("ROP mode: rop must be > 0 m/s");
    if (!(ValueOf(p.rpm) >= 0.0 && ValueOf(p.rpm_max) >= ValueOf(p.rpm))) {
      throw InputError("ROP mode: need 0 <= rpm <= rpm_max (rad/s)");
    }
    if (!(ValueOf(p.wob_max) > 0.0)) throw InputError("ROP mode: wob_max must be > 0 N");
  }
  T HookSpeedReference(const DrillingMeasurements<T>& /*m*/) const { return p_.rop; }
  T RotarySpeedReference(const DrillingMeasurements<T>& m) const {
    if (!(ValueOf(m.wob) > ValueOf(p_.wob_max))) return p_.rpm;
    return Min(T(p_.rpm + p_.rpm * (m.wob - p_.wob_max) / p_.wob_max), p_.rpm_max);  // (5.74), (5.75)
  }
  DrillingReferences<T> Update(const DrillingMeasurements<T>& m) const {
    return {HookSpeedReference(m), RotarySpeedReference(m)};
  }
  const RopModeParams<T>& params() const { return p_; }

 private:
  RopModeParams<T> p_;
};

enum class WobApproach {
  kBitModelInverse,  ///< first approach, (8.1): invert (3.33) with a known or estimated ε
  kDifferenceRate,   ///< second approach, (8.2): correct v by the relative WOB error
};

template <typename T>
struct WobModeParams {
  T wob;  ///< Wd, preset weight on bit, N > 0 (9.4.2 holds 50 lb)
  WobApproach approach = WobApproach::kDifferenceRate;
  T bit_radius = T(0.3);  ///< Rb, m (Appendix A), first approach only
  T xi = T(0.6);          ///< ξ (printed ζ in Appendix A), first approach only
  /// Second approach: below Wd the law reads the hook speed as at least this, m/s ≥ 0, so that it
  /// starts from rest (see the file comment); 0 = the printed (8.2).
  T start_speed = T(0.0);
};

/// 8.2 WOB mode: "the control system controls the drum rotational speed to maintain a preset
/// constant weight on bit". Two approaches:
///   (8.1) Vref = Wd·ω / (2π·Rb·ξ·ε): (3.33) solved for v at constant ω. Open loop: exact when ε
///         is, off by the ratio ε_true/ε_used otherwise. ε ≤ 0 (no rock, or no estimate yet) makes
///         any speed give less than Wd, so the law returns +∞ and the ROP limit decides; always
///         combine this approach with the ROP mode (AutonomousDriller does).
///   (8.2) Vref = v − v·(W − Wd)/Wd with v the measured hook speed (see the file comment). With a
///         static bit W = k·v and a first-order speed loop this is the logistic equation
///         τ·v̇ = v·(1 − k·v/Wd), which settles at W = Wd from any v > 0.
template <typename T>
class WobMode final {
 public:
  explicit WobMode(const WobModeParams<T>& p) : p_(p) {
    if (!(ValueOf(p.wob) > 0.0)) throw InputError("WOB mode: wob (Wd) must be > 0 N");
    if (!(ValueOf(p.start_speed) >= 0.0)) throw InputError("WOB mode (8.2): start_speed must be >= 0 m/s");
    if (p.approach == WobApproach::kBitModelInverse && !(ValueOf(p.bit_radius) > 0.0 && ValueOf(p.xi) > 0.0)) {
      throw InputError("WOB mode (8.1): bit_radius and xi must be > 0");
    }
  }
  T HookSpeedReference(const DrillingMeasurements<T>& m) const {
    if (p_.approach == WobApproach::kDifferenceRate) {
      const bool below = ValueOf(m.wob) < ValueOf(p_.wob);
      const T v = below && ValueOf(m.hook_speed) < ValueOf(p_.start_speed) ? p_.start_speed : m.hook_speed;
      return DifferenceRateLaw(v, m.wob, p_.wob);  // (8.2), seeded below Wd
    }
    if (!(ValueOf(m.rock_stiffness) > 0.0)) return T(std::numeric_limits<double>::infinity());
    return p_.wob * m.rotary_speed / (T(2.0 * std::numbers::pi) * p_.bit_radius * p_.xi * m.rock_stiffness);  // (8.1)
  }
  const WobModeParams<T>& params() const { return p_; }

 private:
  WobModeParams<T> p_;
};

/// 8.3 Delta-P mode: "the control system controls the drum rotational speed to maintain a preset
/// pressure in the standpipe ... useful when utilizing downhole motors". The thesis prints no law;
/// derrick uses (8.2) on the differential pressure: Vref = v − v·(ΔP − ΔPd)/ΔPd.
template <typename T>
class DeltaPMode final {
 public:
  explicit DeltaPMode(const T& delta_p_set_point) : set_point_(delta_p_set_point) {
    if (!(ValueOf(delta_p_set_point) > 0.0)) throw InputError("Delta-P mode: set point must be > 0 Pa");
  }
  T HookSpeedReference(const DrillingMeasurements<T>& m) const {
    return DifferenceRateLaw(m.hook_speed, m.delta_p, set_point_);
  }
  const T& set_point() const { return set_point_; }

 private:
  T set_point_;
};

/// 8.4 Torque mode: "the control system controls the drum rotational speed to maintain a preset
/// torque of the topdrive ... to increase the life of PDC bits and also to mitigate the slip-stick
/// vibrations". No law is printed; derrick uses (8.2) on the top-drive torque:
/// Vref = v − v·(τ − τd)/τd.
template <typename T>
class TorqueMode final {
 public:
  explicit TorqueMode(const T& torque_set_point) : set_point_(torque_set_point) {
    if (!(ValueOf(torque_set_point) > 0.0)) throw InputError("Torque mode: set point must be > 0 N·m");
  }
  T HookSpeedReference(const DrillingMeasurements<T>& m) const {
    return DifferenceRateLaw(m.hook_speed, m.topdrive_torque, set_point_);
  }
  const T& set_point() const { return set_point_; }

 private:
  T set_point_;
};

/// Which mode set the hook speed reference of AutonomousDriller.
enum class DrillingMode { kRop, kWob, kDeltaP, kTorque };

template <typename T>
struct AutonomousReferences {
  T hook_speed;    ///< m/s, in [0, ROP]
  T rotary_speed;  ///< rad/s, from the ROP mode
  DrillingMode limiting;
};

/// The combination of chapter 8: the ROP mode is always on and bounds the drilling rate; the WOB,
/// Delta-P and Torque modes can be added in any combination ("WOB and ROP modes will be used most
/// often ... Delta P and ROP modes are used when we have down-hole motors ... At any autonomous
/// mode, the torque can be added"). The reference is the most restrictive of them,
///   v_ref = max(0, min(ROP, v_WOB, v_ΔP, v_τ)),
/// and `limiting` says which one it was (ties go to the earlier in that list).
template <typename T>
class AutonomousDriller final {
 public:
  explicit AutonomousDriller(const RopMode<T>& rop) : rop_(rop) {}
  AutonomousDriller(const RopMode<T>& rop, const WobMode<T>& wob) : rop_(rop) { EnableWob(wob); }

  void EnableWob(const WobMode<T>& m) { wob_.emplace(m); }
  void EnableDeltaP(const DeltaPMode<T>& m) { delta_p_.emplace(m); }
  void EnableTorque(const TorqueMode<T>& m) { torque_.emplace(m); }
  void DisableWob() { wob_.reset(); }
  void DisableDeltaP() { delta_p_.reset(); }
  void DisableTorque() { torque_.reset(); }

  AutonomousReferences<T> Update(const DrillingMeasurements<T>& m) const {
    AutonomousReferences<T> r{rop_.HookSpeedReference(m), rop_.RotarySpeedReference(m), DrillingMode::kRop};
    const auto consider = [&](const T& v, DrillingMode mode) {
      if (ValueOf(v) < ValueOf(r.hook_speed)) {
        r.hook_speed = v;
        r.limiting = mode;
      }
    };
    if (wob_) consider(wob_->HookSpeedReference(m), DrillingMode::kWob);
    if (delta_p_) consider(delta_p_->HookSpeedReference(m), DrillingMode::kDeltaP);
    if (torque_) consider(torque_->HookSpeedReference(m), DrillingMode::kTorque);
    r.hook_speed = Max(r.hook_speed, T(0.0));
    return r;
  }

 private:
  RopMode<T> rop_;
  std::optional<WobMode<T>> wob_;
  std::optional<DeltaPMode<T>> delta_p_;
  std::optional<TorqueMode<T>> torque_;
};

// ---------------------------------------------------------------------------------------------
// Prototype, 10.5. The drill's rotary speed is fixed and unknown there, so only the hook speed is
// commanded, and only the ROP and WOB modes exist.

enum class PrototypeApproach {
  kDifferenceRate,  ///< first idea: PROP scaled by the relative WOB error, (10.14) and (10.15)
  kProportional,    ///< second idea: a P controller on the WOB error, (10.16) and (10.17)
  /// (10.15) corrected to settle at Wd: the measured hook speed scaled by the relative error, as
  /// (8.2), seeded by PROP below Wd: v_ref = max(v, PROP)·(1 − (W − Wd)/Wd) (W < Wd),
  /// v·(1 − (W − Wd)/Wd) (Wd ≤ W ≤ 2·Wd), 0 above. WOB mode only (ROP mode is (10.14)).
  kDifferenceRateSettling,
  /// (10.17) corrected to settle at Wd: the P law in velocity form, v_ref = v + KP·(Wd − W), which
  /// integrates the error through the speed loop; off bottom (W ≤ 0) PROP. WOB mode only.
  kProportionalSettling,
};

template <typename T>
struct PrototypeDrillingParams {
  T rop;      ///< PROP, preset rate of penetration, m/s > 0
  T wob_max;  ///< Wmax, N > 0 (ROP mode)
  T wob;      ///< Wd, N > 0 (WOB mode)
  T kp;       ///< KP, (m/s)/N > 0, second approach only
  PrototypeApproach approach = PrototypeApproach::kDifferenceRate;

  void Validate() const {
    if (!(ValueOf(rop) > 0.0)) throw InputError("prototype drilling: rop (PROP) must be > 0 m/s");
    if (!(ValueOf(wob_max) > 0.0)) throw InputError("prototype drilling: wob_max (Wmax) must be > 0 N");
    if (!(ValueOf(wob) > 0.0)) throw InputError("prototype drilling: wob (Wd) must be > 0 N");
    if ((approach == PrototypeApproach::kProportional || approach == PrototypeApproach::kProportionalSettling) &&
        !(ValueOf(kp) > 0.0)) {
      throw InputError("prototype drilling: kp (KP) must be > 0 (m/s)/N");
    }
  }
};

/// 10.6.6, first tests: PROP = 0.005 m/s, Wmax = Wd = 30 N, KP = 0.02 (m/s)/N; the thesis then
/// raises KP to 0.04 and lowers Wmax = Wd to 20 and 10 N, and PROP to 0.0025 m/s.
template <typename T>
PrototypeDrillingParams<T> PrototypeDrilling1066(PrototypeApproach approach) {
  return {T(0.005), T(30.0), T(30.0), T(0.02), approach};
}

/// 10.5 prototype ROP mode, "the rate of penetration is just changed, such a way, a determined
/// maximum value for the weight on bit is not exceeded".
///   (10.14)  vref = PROP                         W < Wmax
///            vref = PROP·(1 − (W − Wmax)/Wmax)   Wmax ≤ W ≤ 2·Wmax
///            vref = 0                            W > 2·Wmax
///   (10.16)  vref = PROP                         W < Wmax
///            vref = KP·(Wmax − W)                W ≥ Wmax
/// Warning: (10.16) as printed jumps from PROP to KP·(Wmax − W) ≤ 0 at W = Wmax, so it does not
/// regulate smoothly: the hook feeds at PROP below Wmax and stops or hoists at or above it, and the
/// WOB chatters about Wmax. The thesis saw the drilling stop (10.6.6, "due to low value of
/// produced speed reference by the P controller").
/// With a bit W = k·v, (10.14) settles at W = 2·PROP·k·Wmax/(Wmax + PROP·k) if PROP·k > Wmax,
/// i.e. above Wmax but below 2·Wmax, and at PROP otherwise.
template <typename T>
class PrototypeRopMode final {
 public:
  explicit PrototypeRopMode(const PrototypeDrillingParams<T>& p) : p_(p) { p_.Validate(); }
  T HookSpeedReference(const T& wob) const {
    const double w = ValueOf(wob), w_max = ValueOf(p_.wob_max);
    // The settling forms are WOB-mode corrections: ROP mode keeps its printed law of the same idea.
    if (p_.approach == PrototypeApproach::kProportional || p_.approach == PrototypeApproach::kProportionalSettling) {
      return w < w_max ? p_.rop : T(p_.kp * (p_.wob_max - wob));  // (10.16)
    }
    if (w < w_max) return p_.rop;  // (10.14)
    if (w <= 2.0 * w_max) return p_.rop * (T(1.0) - (wob - p_.wob_max) / p_.wob_max);
    return T(0.0);
  }
  const PrototypeDrillingParams<T>& params() const { return p_; }

 private:
  PrototypeDrillingParams<T> p_;
};

/// 10.5 prototype WOB mode, "the control system controls the drum rotational speed to maintain a
/// preset weight on bit (Wd)".
///   (10.15)  vref = PROP·(1 − (W − Wd)/Wd)   W ≤ 2·Wd
///            vref = 0                        W > 2·Wd
///   (10.17)  vref = PROP                     W < 0
///            vref = KP·(Wd − W)              W ≥ 0
/// (10.15) is a static map, so with a bit W = k·v it settles at W = 2·PROP·k·Wd/(Wd + PROP·k),
/// which is Wd only if PROP·k = Wd; it holds W at Wd only where the rock happens to match PROP (the
/// thesis: "the results are not so satisfied"). (10.17) is proportional control and settles at
/// W = Wd·KP·k/(1 + KP·k), within 1/(1 + KP·k) of Wd (0.35 % for KP = 0.04, k = 7025 N·s/m).
/// Warning: (10.17) as printed applies the P branch from W = 0, so off bottom (W = 0, not < 0) it
/// asks for KP·Wd (1.2 m/s for KP = 0.04, Wd = 30 N), far above PROP; the PROP branch is reached
/// only by a negative WOB reading. Bound the result by the speed limit of the tripping profile.
/// The settling forms (PrototypeApproach::kDifferenceRateSettling, kProportionalSettling) read the
/// measured hook speed too (HookSpeedReference(wob, hook_speed)) and settle at W = Wd exactly: the
/// difference from the printed forms is their equilibrium, Wd instead of the values above.
template <typename T>
class PrototypeWobMode final {
 public:
  explicit PrototypeWobMode(const PrototypeDrillingParams<T>& p) : p_(p) { p_.Validate(); }
  /// The printed laws (10.15) and (10.17); the settling forms need the hook speed (InputError).
  T HookSpeedReference(const T& wob) const {
    if (p_.approach == PrototypeApproach::kDifferenceRateSettling || p_.approach == PrototypeApproach::kProportionalSettling) {
      throw InputError("prototype WOB mode: the settling forms read the measured hook speed too");
    }
    return HookSpeedReference(wob, T(0.0));
  }
  /// Every form; hook_speed, m/s positive down, is read by the settling forms only.
  T HookSpeedReference(const T& wob, const T& hook_speed) const {
    const double w = ValueOf(wob), w_d = ValueOf(p_.wob);
    switch (p_.approach) {
      case PrototypeApproach::kProportional:
        return w < 0.0 ? p_.rop : T(p_.kp * (p_.wob - wob));  // (10.17)
      case PrototypeApproach::kProportionalSettling:
        return w <= 0.0 ? p_.rop : T(hook_speed + p_.kp * (p_.wob - wob));  // (10.17), velocity form
      case PrototypeApproach::kDifferenceRateSettling: {
        if (w > 2.0 * w_d) return T(0.0);
        const T v = w < w_d && ValueOf(hook_speed) < ValueOf(p_.rop) ? p_.rop : hook_speed;
        return v * (T(1.0) - (wob - p_.wob) / p_.wob);  // (10.15), seeded by PROP below Wd
      }
      case PrototypeApproach::kDifferenceRate:
        break;
    }
    if (w <= 2.0 * w_d) return p_.rop * (T(1.0) - (wob - p_.wob) / p_.wob);  // (10.15)
    return T(0.0);
  }
  const PrototypeDrillingParams<T>& params() const { return p_; }

 private:
  PrototypeDrillingParams<T> p_;
};

}  // namespace derrick::control
