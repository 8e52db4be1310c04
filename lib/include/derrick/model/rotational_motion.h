#pragma once

namespace derrick::model {

/// (3.36) rotational motion of the string as one rigid inertia:
///   Ir·φ̈ + C·φ̇ + K·φ = Tm − π·Rb²·ε·ẋ/φ̇ + Dr.
/// This is the control-design model of chapter 5 ((5.54)–(5.55)); `bit_torque` is the cutting
/// torque (3.34) from DragBit, already guarded at φ̇ → 0.
template <typename T>
struct RotationalMotionParams {
  T inertia;    ///< Ir, kg·m²
  T damping;    ///< C, N·m·s/rad
  T stiffness;  ///< K, N·m/rad
};

template <typename T>
T RotationalAcceleration(const RotationalMotionParams<T>& p, const T& phi, const T& omega, const T& motor_torque,
                         const T& bit_torque, const T& disturbance) {
  return (motor_torque - bit_torque + disturbance - p.damping * omega - p.stiffness * phi) / p.inertia;
}

}  // namespace derrick::model
