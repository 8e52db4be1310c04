#pragma once

#include "derrick/control/loop_input.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// Discrete PI speed loop u = Kp·e + Ki·∫e, sampled every h seconds (forward Euler integral),
/// with the output clamped to ±u_max and conditional integration (the integral freezes while the
/// output is saturated and the integral would push it further in), so it does not wind up. The
/// gains may be negative, as for the drawworks, whose plant gain is negative (5.31).
///
/// This is the plain top-drive speed loop that the open-loop stick-slip scenario (9.1.2) needs.
/// The full controller set of chapter 5 (CPID, ADRC, LSC, FEL, SMC) lives beside it.
template <typename T>
struct PiGains {
  T kp;     ///< N·m per rad/s (rotational) or N·m per m/s (vertical)
  T ki;     ///< N·m per rad
  T u_max;  ///< |u| ≤ u_max
  T u_bias = T(0.0);  ///< feed-forward added to the output (e.g. the static holding torque)
};

template <typename T>
class PiController final {
 public:
  PiController(const PiGains<T>& g, double sample_time) : g_(g), h_(sample_time) {}

  /// One sample: error e = reference − measurement; returns the held command.
  T Update(const T& error) {
    const T candidate = integral_ + T(h_) * error;
    const T unclamped = g_.u_bias + g_.kp * error + g_.ki * candidate;
    const double push = ValueOf(g_.ki) * ValueOf(error);
    const bool saturating = (ValueOf(unclamped) > ValueOf(g_.u_max) && push > 0.0) ||
                            (ValueOf(unclamped) < -ValueOf(g_.u_max) && push < 0.0);
    if (!saturating) integral_ = candidate;
    return Clamp(T(g_.u_bias + g_.kp * error + g_.ki * integral_), T(-g_.u_max), g_.u_max);
  }
  /// The loop interface of control/loop_input.h: e = reference − measurement.
  T Update(const LoopInput<T>& in) { return Update(T(in.reference - in.measurement)); }
  void Reset(const T& integral = T(0.0)) { integral_ = integral; }
  const T& integral() const { return integral_; }

 private:
  PiGains<T> g_;
  double h_;
  T integral_ = T(0.0);
};

static_assert(LoopController<PiController<double>, double>, "PiController implements the loop-controller contract (loop_input.h)");
// The double instantiation is compiled once, in lib/src/control/pi_controller.cc.
extern template class PiController<double>;

}  // namespace derrick::control
