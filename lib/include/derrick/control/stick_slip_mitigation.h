#pragma once

#include <cmath>
#include <span>

#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

// Stick-slip mitigation, thesis 5.8. Three methods:
//
// 1. Manipulation of the weight on bit (5.8.1, (5.76)–(5.79)): WobManipulation below.
// 2. Damping at the BHA (5.8.2, (5.80)–(5.82)): a shock sub (spring ka, damper ca) between the
//    top drive and the BHA. It is part of the plant, not a controller: model::AbsorberTorque is
//    TVA (5.80), applied when model::BitEndOptions::absorber is set (and its reaction on the top
//    drive with absorber_reaction_on_top). 9.2.6.2 sweeps ka, ca from 1e2/4e2 to 5e6/2e7.
// 3. A soft-torque top drive (5.8.4, Shell's STRS): control::SoftTorqueController in soft_torque.h.
//
// StickSlipSeverity() measures the result.

/// Parameters of (5.77)–(5.79). In the field the thesis uses the estimates ε̂ and ω̂b (5.8.1).
template <typename T>
struct WobManipulationParams {
  T bit_radius;              ///< Rb, m
  T rock_stiffness;          ///< ε, Pa (or its estimate ε̂)
  T xi;                      ///< ξ, vertical/horizontal force ratio of (3.25)
  T hook_speed_reference;    ///< vref, m/s
  T rotary_speed_reference;  ///< ωref, rad/s
  double p = 2.0;            ///< P of (5.77)–(5.78); 9.2.6.1 uses P = 2
};

/// (5.76) Wman(ωb) = KW·|ωb| + W0, with (5.77)–(5.78)
///
///   W0 = (1/P)·2π·Rb·ε·ξ·vref/ωref,   KW = ((P − 1)/P)·2π·Rb·ε·ξ·vref/ωref²,
///
/// so that (5.79) Wman(ωb) = 2π·Rb·ε·ξ·(vref/ωref)·((P − 1)/P·|ωb|/ωref + 1/P).
///
/// 2π·Rb·ε·ξ·vref/ωref is the drag bit's W (3.33) at the reference speeds, NominalWob(): at
/// ωb = ωref the manipulated WOB is the nominal one, and as the bit slows toward sticking it falls
/// linearly to W0 = Nominal/P > 0, which cuts the friction torque Rb·W·μ (3.59)–(3.60) that holds
/// the bit, while W0 keeps it drilling. P = 1 is no manipulation; larger P removes more weight.
/// The thesis states that P = 2 removes the stick phase completely (9.2.6.1).
///
/// How to apply it: the plant's W comes from the hook speed through (3.33), so a WOB command is
/// realised by the hook speed HookSpeedFor(Wman, ωb) (or by a WOB loop around the drawworks).
template <typename T>
class WobManipulation final {
 public:
  explicit WobManipulation(const WobManipulationParams<T>& p) : p_(p) {
    if (!(p.p >= 1.0) || !std::isfinite(p.p)) throw InputError("WOB manipulation (5.77): P must be >= 1");
    if (!(ValueOf(p.rotary_speed_reference) > 0.0)) {
      throw InputError("WOB manipulation (5.77): the rotary speed reference must be > 0");
    }
  }

  /// 2π·Rb·ε·ξ·vref/ωref, N: (3.33) at the reference speeds.
  T NominalWob() const {
    return T(2.0 * M_PI) * p_.bit_radius * p_.rock_stiffness * p_.xi * p_.hook_speed_reference /
           p_.rotary_speed_reference;
  }
  /// (5.77) W0, N.
  T MinimumWob() const { return NominalWob() / T(p_.p); }
  /// (5.78) KW, N·s/rad.
  T Gain() const { return T((p_.p - 1.0) / p_.p) * NominalWob() / p_.rotary_speed_reference; }
  /// (5.76) Wman(ωb), N.
  T Evaluate(const T& omega_b) const { return Gain() * Abs(omega_b) + MinimumWob(); }

  /// The hook speed that makes the drag bit (3.32)–(3.33) carry `wob` at bit speed ωb:
  /// v = W·max(|ωb|, ε0)/(2π·Rb·ξ·ε), with the same speed guard ε0 as model::DragBit.
  T HookSpeedFor(const T& wob, const T& omega_b, const T& omega_guard) const {
    return wob * Max(Abs(omega_b), omega_guard) / (T(2.0 * M_PI) * p_.bit_radius * p_.xi * p_.rock_stiffness);
  }

  const WobManipulationParams<T>& params() const { return p_; }

 private:
  WobManipulationParams<T> p_;
};

/// Stick-slip severity (max(ωb) − min(ωb))/(2·mean(ωb)) over a window of bit-speed samples: 0 for
/// a steady bit, 1 for an oscillation that just touches zero speed, above 1 with a stick phase (the
/// bit stops at 0 while its peak exceeds twice the mean). For ωb = m + a·sin(·) it is a/m.
/// Throws InputError for an empty window or a non-finite sample. Returns +∞ when the mean is ≤ 0: a
/// bit that does not turn forward on average, including one stuck for the whole window.
double StickSlipSeverity(std::span<const double> bit_speed);

}  // namespace derrick::control
