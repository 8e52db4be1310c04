#include "derrick/supervisor/joystick.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"

namespace derrick::supervisor {

std::string_view ToString(JoystickState s) {
  switch (s) {
    case JoystickState::kReleased: return "released";
    case JoystickState::kMiddle: return "middle";
    case JoystickState::kForward: return "forward";
    case JoystickState::kBackward: return "backward";
    case JoystickState::kFault: return "fault";
  }
  return "unknown";
}

void JoystickParams::Validate() const {
  if (!(std::isfinite(vsl_max) && vsl_max > 0.0)) {
    throw InputError("joystick: vsl_max must be finite and > 0 m/s, got " + std::to_string(vsl_max));
  }
  if (!(std::isfinite(analog_tolerance) && analog_tolerance >= 0.0 && analog_tolerance < 1.0)) {
    throw InputError("joystick: analog_tolerance must be in [0, 1), got " + std::to_string(analog_tolerance));
  }
  if (!(std::isfinite(fault_delay) && fault_delay >= 0.0)) {
    throw InputError("joystick: fault_delay must be finite and >= 0 s, got " + std::to_string(fault_delay));
  }
}

namespace {

// The reason the inputs cannot come from a healthy joystick, or an empty view when they can.
std::string_view Inconsistency(const JoystickInputs& in, double tol) {
  if (!std::isfinite(in.ratio)) return "analog signal not finite";
  if (std::abs(in.ratio) > 1.0 + tol) return "analog signal out of range";
  const int closed = int{in.forward} + int{in.middle} + int{in.backward};
  if (closed == 0) return "no contact closed";
  if (closed > 1) return "several contacts closed";
  if (in.middle && std::abs(in.ratio) > tol) return "analog off centre with middle contact";
  if (in.forward && in.ratio < -tol) return "analog backward with forward contact";
  if (in.backward && in.ratio > tol) return "analog forward with backward contact";
  return {};
}

// Sample times are sums of a sample period, so a delay of n periods may come out a rounding error
// short; this much slack keeps such a delay at n samples.
constexpr double kTimeSlack = 1e-9;

}  // namespace

Joystick::Joystick(const JoystickParams& p, std::size_t log_capacity) : p_(p), log_(log_capacity) { p_.Validate(); }

void Joystick::Enter(JoystickState to, double t, std::string_view cause) {
  log_.Record(t, state_, to, cause);
  state_ = to;
}

JoystickOutputs Joystick::Step(const JoystickInputs& in, double t) {
  const std::string_view problem = Inconsistency(in, p_.analog_tolerance);
  const bool consistent = problem.empty();
  if (!consistent) {
    if (!inconsistent_) {
      inconsistent_ = true;
      inconsistent_since_ = t;
    }
    if (state_ != JoystickState::kFault && t - inconsistent_since_ >= p_.fault_delay - kTimeSlack) {
      Enter(JoystickState::kFault, t, problem);
    }
  } else {
    inconsistent_ = false;
  }

  if (state_ == JoystickState::kFault) {
    if (in.fault_reset && consistent && in.middle) {
      Enter(in.dead_man ? JoystickState::kMiddle : JoystickState::kReleased, t, "fault reset, handle centred");
    }
  } else if (consistent) {
    // While the contacts are in transit (inconsistent but not yet a fault) the state holds, so a
    // contact bounce does not jerk the speed request.
    if (!in.dead_man) {
      if (state_ != JoystickState::kReleased) Enter(JoystickState::kReleased, t, "dead-man released");
    } else if (state_ == JoystickState::kReleased) {
      if (in.middle) Enter(JoystickState::kMiddle, t, "dead-man pressed, handle centred");
    } else if (in.forward && state_ != JoystickState::kForward) {
      Enter(JoystickState::kForward, t, "forward contact closed");
    } else if (in.backward && state_ != JoystickState::kBackward) {
      Enter(JoystickState::kBackward, t, "backward contact closed");
    } else if (in.middle && state_ != JoystickState::kMiddle) {
      Enter(JoystickState::kMiddle, t, "middle contact closed");
    }
  }

  JoystickOutputs out;
  out.state = state_;
  const double ratio = std::isfinite(in.ratio) ? in.ratio : 0.0;
  if (state_ == JoystickState::kForward) out.ratio = std::clamp(ratio, 0.0, 1.0);
  if (state_ == JoystickState::kBackward) out.ratio = std::clamp(ratio, -1.0, 0.0);
  const double direction = p_.forward_hoists ? -1.0 : 1.0;
  const double request = direction * p_.vsl_max * out.ratio * in.weight_scale;  // (5.68)
  out.speed_request = std::isfinite(request) ? request : 0.0;
  out.drive_enable = state_ == JoystickState::kMiddle || state_ == JoystickState::kForward ||
                     state_ == JoystickState::kBackward;
  out.at_middle = state_ == JoystickState::kMiddle;
  return out;
}

}  // namespace derrick::supervisor
