#pragma once

namespace derrick::model {

/// (3.2) torque at the drum from the motor torque: τD = RG·τA.
template <typename T>
T DrumTorque(const T& motor_torque, const T& gear_ratio) {
  return gear_ratio * motor_torque;
}

/// (3.3) drum speed from the motor speed: φ̇ = θ̇/RG.
template <typename T>
T DrumSpeed(const T& motor_speed, const T& gear_ratio) {
  return motor_speed / gear_ratio;
}

}  // namespace derrick::model
