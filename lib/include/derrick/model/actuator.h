#pragma once

#include "derrick/scalar.h"

namespace derrick::model {

/// (3.1) ideal AC-motor actuator: τA = uA·ωn²/(s² + 2ζωn·s + ωn²), followed by a torque saturation.
///
/// The thesis uses the same canonical second-order model for the drawworks and the top drive.
/// State x = [τ, τ̇] (N·m, N·m/s), the unsaturated produced torque. The saturation acts on the
/// produced torque, as the thesis places the saturation block after the transfer function.
///
/// Set `ideal = true` to bypass the dynamics (produced torque = saturated command); the two states
/// then have zero derivative, so the state layout of the plants does not change with the choice.
template <typename T>
struct ActuatorParams {
  T wn;          ///< natural frequency ωn, rad/s
  T zeta;        ///< damping ratio ζ
  T torque_max;  ///< saturation |τ| ≤ torque_max, N·m
  bool ideal = false;
};

template <typename T>
class Actuator final {
 public:
  static constexpr int kStates = 2;

  explicit Actuator(const ActuatorParams<T>& p) : p_(p) {}

  /// xdot for x = [τ, τ̇] and the command u (N·m).
  void CalcDerivatives(const T& tau, const T& tau_dot, const T& command, T* xdot) const {
    if (p_.ideal) {
      xdot[0] = T(0.0);
      xdot[1] = T(0.0);
      return;
    }
    xdot[0] = tau_dot;
    xdot[1] = p_.wn * p_.wn * (command - tau) - T(2.0) * p_.zeta * p_.wn * tau_dot;
  }

  /// The produced, saturated torque (3.1).
  T Output(const T& tau, const T& command) const {
    return Clamp(p_.ideal ? command : tau, T(-p_.torque_max), p_.torque_max);
  }

  const ActuatorParams<T>& params() const { return p_; }

 private:
  ActuatorParams<T> p_;
};

}  // namespace derrick::model
