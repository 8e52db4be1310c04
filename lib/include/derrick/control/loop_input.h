#pragma once

#include <concepts>

namespace derrick::control {

/// What a speed-loop controller sees at one sample, in SI. Every controller of chapter 5 (CPID,
/// ADRC, LSC, FEL1, FEL2, SMC) and the plain PI implements
///
///   T Update(const LoopInput<T>& in);   // returns the motor torque command, N·m, held until the next sample
///   void Reset();                       // back to the initial internal state
///
/// with its sample time h and its output limit ±u_max fixed at construction. The vertical loop
/// (hook speed, m/s, positive down) has a negative plant gain, GPv = −1/(Ms + Kf) (5.31): a positive
/// motor torque hoists. The rotational loop (top-drive speed, rad/s) has a positive one.
template <typename T>
struct LoopInput {
  T reference;        ///< speed reference r, m/s or rad/s
  T measurement;      ///< measured speed y, m/s or rad/s
  T reference_rate;   ///< ṙ, m/s² or rad/s², the shaped reference's derivative (0 if unknown)
  T actuator_torque;  ///< measured motor torque, N·m, for cascaded inner loops and anti-windup
};

/// The contract above as a concept, static_asserted beside each controller of this folder.
template <class C, typename T>
concept LoopController = requires(C controller, const LoopInput<T>& in) {
  { controller.Update(in) } -> std::convertible_to<T>;
  controller.Reset();
};

}  // namespace derrick::control
