#include "derrick/supervisor/operation_modes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"

namespace derrick::supervisor {

std::string_view ToString(OperationMode m) {
  switch (m) {
    case OperationMode::kIdle: return "idle";
    case OperationMode::kTpc: return "TPC";
    case OperationMode::kTvc: return "TVC";
    case OperationMode::kDvc: return "DVC";
    case OperationMode::kRvc: return "RVC";
    case OperationMode::kBrvc: return "BRVC";
  }
  return "unknown";
}

std::string_view ToString(OperationState s) {
  switch (s) {
    case OperationState::kIdle: return "idle";
    case OperationState::kTpc: return "TPC";
    case OperationState::kTvc: return "TVC";
    case OperationState::kDrillingInitiation: return "drilling_initiation";
    case OperationState::kDvc: return "DVC";
    case OperationState::kRvc: return "RVC";
    case OperationState::kBrvc: return "BRVC";
  }
  return "unknown";
}

void OperationModesParams::Validate() const {
  if (!(std::isfinite(dwt) && dwt >= 0.0)) {
    throw InputError("operation modes: dwt must be finite and >= 0 s, got " + std::to_string(dwt));
  }
  if (!(std::isfinite(standstill_speed) && standstill_speed > 0.0)) {
    throw InputError("operation modes: standstill_speed must be finite and > 0 m/s, got " +
                     std::to_string(standstill_speed));
  }
  if (!(std::isfinite(position_tolerance) && position_tolerance > 0.0)) {
    throw InputError("operation modes: position_tolerance must be finite and > 0 m, got " +
                     std::to_string(position_tolerance));
  }
}

namespace {

// The state a request leads to, before the safety checks.
OperationState TargetOf(OperationMode m) {
  switch (m) {
    case OperationMode::kIdle: return OperationState::kIdle;
    case OperationMode::kTpc: return OperationState::kTpc;
    case OperationMode::kTvc: return OperationState::kTvc;
    case OperationMode::kDvc: return OperationState::kDrillingInitiation;
    case OperationMode::kRvc: return OperationState::kRvc;
    case OperationMode::kBrvc: return OperationState::kBrvc;
  }
  return OperationState::kIdle;
}

// The mode a state belongs to, so that a standing DVC request does not restart the initiation.
OperationMode ModeOf(OperationState s) {
  switch (s) {
    case OperationState::kIdle: return OperationMode::kIdle;
    case OperationState::kTpc: return OperationMode::kTpc;
    case OperationState::kTvc: return OperationMode::kTvc;
    case OperationState::kDrillingInitiation:
    case OperationState::kDvc: return OperationMode::kDvc;
    case OperationState::kRvc: return OperationMode::kRvc;
    case OperationState::kBrvc: return OperationMode::kBrvc;
  }
  return OperationMode::kIdle;
}

std::string_view SelectionCause(OperationMode m) {
  switch (m) {
    case OperationMode::kIdle: return "operator selected idle";
    case OperationMode::kTpc: return "operator selected TPC";
    case OperationMode::kTvc: return "operator selected TVC";
    case OperationMode::kDvc: return "drilling initiated";
    case OperationMode::kRvc: return "operator selected RVC";
    case OperationMode::kBrvc: return "operator selected BRVC";
  }
  return "operator selection";
}

// Sample times are sums of a sample period, so a DWT of n periods may come out a rounding error
// short; this much slack keeps it at n samples.
constexpr double kTimeSlack = 1e-9;

bool IsDrilling(OperationState s) {
  return s == OperationState::kDrillingInitiation || s == OperationState::kDvc;
}

}  // namespace

OperationModes::OperationModes(const OperationModesParams& p, std::size_t log_capacity) : p_(p), log_(log_capacity) {
  p_.Validate();
}

void OperationModes::Enter(OperationState to, double t, std::string_view cause) {
  log_.Record(t, state_, to, cause);
  state_ = to;
  entered_at_ = t;
}

OperationModesOutputs OperationModes::Step(const OperationModesInputs& in, double t) {
  OperationModesOutputs out;
  if (in.emergency_stop) {
    if (state_ != OperationState::kIdle) Enter(OperationState::kIdle, t, "emergency stop");
  } else if (in.requested != ModeOf(state_)) {
    const bool at_rest = std::abs(in.hook_speed) <= p_.standstill_speed;
    const bool allowed_here =
        !(p_.prototype && (in.requested == OperationMode::kRvc || in.requested == OperationMode::kBrvc));
    const bool reference_ok = in.requested != OperationMode::kTpc || std::isfinite(in.position_reference);
    const bool stopping = in.requested == OperationMode::kIdle || IsDrilling(state_);
    if (allowed_here && reference_ok && (stopping || at_rest)) {
      Enter(TargetOf(in.requested), t, IsDrilling(state_) && in.requested != OperationMode::kIdle
                                           ? std::string_view("drilling stopped by operator")
                                           : SelectionCause(in.requested));
    } else {
      out.request_rejected = true;
    }
  } else if (state_ == OperationState::kDrillingInitiation && t - entered_at_ >= p_.dwt - kTimeSlack) {
    Enter(OperationState::kDvc, t, "DWT elapsed");
  }

  out.state = state_;
  // A non-finite signal must not reach the drives; it reads as "no motion".
  const auto finite_or_zero = [](double v) { return std::isfinite(v) ? v : 0.0; };
  const double joystick = finite_or_zero(in.joystick_speed);
  const double rpm = finite_or_zero(in.rpm_reference);
  switch (state_) {
    case OperationState::kIdle:
      break;
    case OperationState::kTvc:
      out.vertical = VerticalControl::kVelocity;
      out.hook_speed_request = joystick;
      break;
    case OperationState::kTpc: {
      out.vertical = VerticalControl::kPosition;
      out.position_reference = in.position_reference;
      const double to_go = in.position_reference - in.hook_position;
      const bool towards = (to_go > 0.0 && joystick > 0.0) || (to_go < 0.0 && joystick < 0.0);
      out.hook_speed_request = towards && std::abs(to_go) > p_.position_tolerance ? joystick : 0.0;
      break;
    }
    case OperationState::kDrillingInitiation:
      out.vertical = VerticalControl::kVelocity;
      out.rotary_speed_reference = rpm;
      out.dwt_remaining = std::max(0.0, p_.dwt - (t - entered_at_));
      break;
    case OperationState::kDvc:
      out.vertical = VerticalControl::kVelocity;
      out.hook_speed_request = std::max(finite_or_zero(in.rop_reference), 0.0);
      out.rotary_speed_reference = rpm;
      out.drilling = true;
      break;
    case OperationState::kRvc:
      out.vertical = VerticalControl::kVelocity;
      out.hook_speed_request = std::max(joystick, 0.0);
      out.rotary_speed_reference = rpm;
      break;
    case OperationState::kBrvc:
      out.vertical = VerticalControl::kVelocity;
      out.hook_speed_request = std::min(joystick, 0.0);
      out.rotary_speed_reference = rpm;
      break;
  }
  return out;
}

}  // namespace derrick::supervisor
