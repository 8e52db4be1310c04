#pragma once

#include <cmath>
#include <optional>
#include <type_traits>
#include <utility>

#include "derrick/control/loop_input.h"

namespace derrick::loop {

/// One speed loop closed at its controller's sample, in any scalar: the reference and its rate, the
/// measured speed and motor torque in, the motor command out (the controller's output plus a
/// feed-forward bias), held by the caller until the next sample. Every closed loop of derrick
/// samples its controllers through this one piece — simulate's case loop (both loops), tune's
/// residual loop, the prototype log generator, the controller benchmark and the controller tests —
/// so that a gain set means the same thing in each.
///
/// The reference rate ṙ is the reference's own derivative where it has one (a shaped reference,
/// the operator chain), else the backward difference (r_k − r_{k−1})/h, and 0 at the first sample,
/// which has no history (a reference that starts away from zero is not a step at t = 0).
template <typename T, class Controller>
  requires control::LoopController<std::remove_reference_t<Controller>, T>
class SpeedLoop final {
 public:
  SpeedLoop(Controller controller, double sample_time)
      : controller_(std::forward<Controller>(controller)), h_(sample_time) {}

  /// One sample; returns bias + the controller's output, the motor command.
  T Sample(double reference, const T& measurement, const T& measured_torque, const T& bias = T(0.0),
           std::optional<double> reference_rate = std::nullopt) {
    const double rate = reference_rate ? *reference_rate : (first_ ? 0.0 : (reference - last_reference_) / h_);
    first_ = false;
    last_reference_ = reference;
    output_ = controller_.Update(control::LoopInput<T>{T(reference), measurement, T(rate), measured_torque});
    command_ = bias + output_;
    return command_;
  }

  /// The controller's output at the last sample, without the bias (its effort, N·m).
  const T& output() const { return output_; }
  /// The motor command at the last sample, N·m.
  const T& command() const { return command_; }
  double sample_time() const { return h_; }
  Controller& controller() { return controller_; }
  const Controller& controller() const { return controller_; }

 private:
  Controller controller_;
  double h_;
  bool first_ = true;
  double last_reference_ = 0.0;
  T output_ = T(0.0), command_ = T(0.0);
};

}  // namespace derrick::loop
