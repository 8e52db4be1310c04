#pragma once

#include <cmath>

#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::model {

/// Whether the bit cuts rock. Off bottom (tripping, reaming in open hole) W = T = 0 (3.5 text).
enum class BitContact { kOffBottom, kOnBottom };

/// Which terms of the drag-bit model make up W and T.
/// kCutting: (3.33)–(3.34), the forms the thesis puts into the equations of motion (3.35)–(3.36).
/// kCuttingAndFriction: (3.24), cutting (3.25) plus wear-flat friction (3.26).
enum class BitForceModel { kCutting, kCuttingAndFriction };

template <typename T>
struct DragBitParams {
  T radius;       ///< Rb, m
  T xi;           ///< ξ
  T mu;           ///< μ, rate-independent friction steel on rock
  T gamma;        ///< γ, wear-flat orientation
  T blades;       ///< nb
  T wear_flat;    ///< ln, m
  T omega_guard;  ///< ε0 of (3.32), rad/s
};

template <typename T, typename P>
DragBitParams<T> MakeDragBitParams(const BasicRigParams<P>& p) {
  return DragBitParams<T>{T(p.bit_radius), T(p.xi), T(p.mu_rock), T(p.gamma_wear),
                          T(p.blades), T(p.wear_flat), T(p.omega_guard)};
}

template <typename T>
struct BitForces {
  T wob;     ///< weight on bit W, N
  T torque;  ///< torque on bit T, N·m
  T depth_of_cut;  ///< d, m per revolution
};

/// Drag bit, (3.21)–(3.34).
///
/// Depth of cut (3.28)–(3.32): d = 2π·v/max(ω, ε0). The guard ε0 removes the singularity at ω = 0
/// that the thesis warns about. A bit that moves up (v < 0) cuts nothing, so d is floored at 0;
/// a bit that turns backwards uses |ω| through the same guard.
/// Cutting (3.25): Tc = ½·Rb²·ε·d, Wc = Rb·ξ·ε·d; with d from (3.32) these are (3.33)–(3.34).
/// Friction (3.26): Wf = Rb·ε·nb·ln, and Tf = ½·γ·μ·Rb·Wf (Detournay's form). The thesis prints
/// Tf = γ·μ·nb·ln, which has units of length, not torque, so we use the dimensionally consistent
/// form of the source it cites [19] (docs/models.md).
template <typename T>
class DragBit final {
 public:
  explicit DragBit(const DragBitParams<T>& p, BitForceModel model = BitForceModel::kCutting)
      : p_(p), model_(model) {}

  /// (3.32) d = 2π·v/max(|ω|, ε0), floored at 0.
  T DepthOfCut(const T& v, const T& omega) const {
    const T d = T(2.0 * M_PI) * v / Max(Abs(omega), p_.omega_guard);
    return Max(d, T(0.0));
  }

  /// W and T for the hook speed v (m/s), bit speed ω (rad/s) and rock stiffness ε (Pa).
  BitForces<T> Forces(const T& v, const T& omega, const T& rock_stiffness, BitContact contact) const {
    if (contact == BitContact::kOffBottom) return {T(0.0), T(0.0), T(0.0)};
    const T d = DepthOfCut(v, omega);
    BitForces<T> f;
    f.depth_of_cut = d;
    f.wob = p_.radius * p_.xi * rock_stiffness * d;                   // (3.25) Wc, = (3.33)
    f.torque = T(0.5) * p_.radius * p_.radius * rock_stiffness * d;   // (3.25) Tc, = (3.34)
    if (model_ == BitForceModel::kCuttingAndFriction) {
      const T wf = p_.radius * rock_stiffness * p_.blades * p_.wear_flat;  // (3.26)
      f.wob += wf;                                                          // (3.24)
      f.torque += T(0.5) * p_.gamma * p_.mu * p_.radius * wf;
    }
    return f;
  }

  /// (3.23) drilling strength from the specific energy: DS = (1 − μξ)·ε + μ·DE.
  T DrillingStrengthCutter(const T& rock_stiffness, const T& specific_energy) const {
    return (T(1.0) - p_.mu * p_.xi) * rock_stiffness + p_.mu * specific_energy;
  }
  /// (3.27) for the drag bit: DS = (1 − γμξ)·ε + μ·ξ·DE.
  T DrillingStrengthBit(const T& rock_stiffness, const T& specific_energy) const {
    return (T(1.0) - p_.gamma * p_.mu * p_.xi) * rock_stiffness + p_.mu * p_.xi * specific_energy;
  }

  const DragBitParams<T>& params() const { return p_; }
  BitForceModel model() const { return model_; }

 private:
  DragBitParams<T> p_;
  BitForceModel model_;
};

}  // namespace derrick::model
