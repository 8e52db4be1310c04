#pragma once

#include <cmath>

#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::model {

/// (3.55) top-drive friction: Tr(ω) = cr·ωr + Tcr·sign(ωr).
template <typename T>
T TopDriveFriction(const T& omega_r, const T& c_top, const T& t_coulomb) {
  return c_top * omega_r + t_coulomb * Sign(omega_r);
}

/// The branch of the switch model (3.57) that is active. Exposed as a logged signal (0, 1, 2).
enum class FrictionPhase : int { kStick = 0, kStickSlipTransient = 1, kSlip = 2 };

template <typename T>
struct BitFrictionParams {
  T radius;        ///< Rb, m
  T mu_static;     ///< μsb
  T mu_coulomb;    ///< μcb
  T stribeck;      ///< γb, s/rad
  T stick_band;    ///< Dw, rad/s
  T c_bit;         ///< cb, N·m·s/rad
};

template <typename T, typename P>
BitFrictionParams<T> MakeBitFrictionParams(const BasicRigParams<P>& p) {
  return BitFrictionParams<T>{T(p.bit_radius),     T(p.mu_static_bit), T(p.mu_coulomb_bit),
                              T(p.stribeck_decay), T(p.stick_band),    T(p.c_bit)};
}

template <typename T>
struct BitFrictionResult {
  T total;        ///< Tb = cb·ωb + Tfb, N·m (3.56)
  T dry;          ///< Tfb, N·m (3.57)
  T static_limit; ///< Tsb = Rb·W·μsb (3.59)
  T dynamic;      ///< Tdb = Rb·W·μb(ωb) (3.60)
  FrictionPhase phase;
};

/// (3.56)–(3.62) bit friction: viscous damping plus the switch / Karnopp dry-friction model.
///
/// `applied` is Teb of (3.58): every torque on the bit lump except its own friction, i.e. the
/// string torque C·(ωn − ωb) + K·(φn − φb), minus cb·ωb, plus any absorber or load torque. In the
/// stick phase Tfb = Teb, so the bit's acceleration is exactly zero, as Karnopp's model intends.
/// The branch is chosen on values (the model is non-smooth by definition); the torque values carry
/// derivatives in all three branches.
template <typename T>
class BitFriction final {
 public:
  explicit BitFriction(const BitFrictionParams<T>& p) : p_(p) {}

  /// (3.61) μb(ωb) = μcb + (μsb − μcb)·exp(−γb·|ωb|).
  T Coefficient(const T& omega_b) const {
    using std::exp;
    return p_.mu_coulomb + (p_.mu_static - p_.mu_coulomb) * exp(-p_.stribeck * Abs(omega_b));
  }

  BitFrictionResult<T> Evaluate(const T& omega_b, const T& applied, const T& wob) const {
    BitFrictionResult<T> r;
    r.static_limit = p_.radius * wob * p_.mu_static;              // (3.59)
    r.dynamic = p_.radius * wob * Coefficient(omega_b);           // (3.60)
    if (ValueOf(Abs(omega_b)) < ValueOf(p_.stick_band)) {
      if (ValueOf(Abs(applied)) <= ValueOf(r.static_limit)) {
        r.dry = applied;                                          // stick
        r.phase = FrictionPhase::kStick;
      } else {
        r.dry = r.static_limit * Sign(applied);                   // stick-slip transient
        r.phase = FrictionPhase::kStickSlipTransient;
      }
    } else {
      r.dry = r.dynamic * Sign(omega_b);                          // slip
      r.phase = FrictionPhase::kSlip;
    }
    r.total = p_.c_bit * omega_b + r.dry;                         // (3.56)
    return r;
  }

  /// (3.62) Coulomb torque Tcb = Rb·W·μcb, the slip friction at high speed.
  T CoulombTorque(const T& wob) const { return p_.radius * wob * p_.mu_coulomb; }

  const BitFrictionParams<T>& params() const { return p_; }

 private:
  BitFrictionParams<T> p_;
};

/// (5.80) vibration absorber (shock sub) above the BHA: TVA = ka·(φr − φb) + ca·(φ̇r − φ̇b).
template <typename T>
T AbsorberTorque(const T& phi_r, const T& omega_r, const T& phi_b, const T& omega_b, const T& ka, const T& ca) {
  return ka * (phi_r - phi_b) + ca * (omega_r - omega_b);
}

}  // namespace derrick::model
