#include "derrick/supervisor/emergency_stops.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/supervisor/persistence.h"

namespace derrick::supervisor {

std::string_view ToString(StopCategory c) {
  switch (c) {
    case StopCategory::kNone: return "normal";
    case StopCategory::kSoftTrip: return "soft_trip";
    case StopCategory::kCategory2: return "category_2";
    case StopCategory::kCategory2BrakeOnly: return "category_2_brake_only";
    case StopCategory::kCategory0: return "category_0";
  }
  return "unknown";
}

std::string_view ToString(StopAction a) {
  switch (a) {
    case StopAction::kNone: return "none";
    case StopAction::kSoftTrip: return "soft_trip";
    case StopAction::kControlledRampDown: return "controlled_ramp_down";
    case StopAction::kBrakeOnly: return "brake_only";
    case StopAction::kTorqueOffAndBrake: return "torque_off_and_brake";
  }
  return "unknown";
}

std::string_view ToString(EmergencyCondition c) {
  switch (c) {
    case EmergencyCondition::kEmergencyButton: return "emergency pushbutton pressed";
    case EmergencyCondition::kHookLoadLow: return "hook load below minimum";
    case EmergencyCondition::kTopdriveTorqueHigh: return "topdrive torque above limit";
    case EmergencyCondition::kMudDeltaPChange: return "mud delta-P fall or rise";
    case EmergencyCondition::kTorqueTransferFailure: return "torque transfer: no hoist motion at travelling torque";
    case EmergencyCondition::kLoweringWhileHoisting: return "lowering while commanding hoist";
    case EmergencyCondition::kEncoderFailure: return "encoder failed";
    case EmergencyCondition::kLoadCellFailure: return "load cell failed";
    case EmergencyCondition::kSpeedNotFollowing: return "hook speed not following reference";
    case EmergencyCondition::kJoystickFault: return "joystick fault";
    case EmergencyCondition::kPowerLoss: return "drive power lost";
    case EmergencyCondition::kOverspeed: return "hook overspeed";
    case EmergencyCondition::kStationPassed: return "travel stop passed";
  }
  return "unknown";
}

std::string_view ThesisWording(EmergencyCondition c) {
  switch (c) {
    case EmergencyCondition::kEmergencyButton: return "Operator's emergency stop pushbutton is pressed. (6.4, 10.2.4)";
    case EmergencyCondition::kHookLoadLow:
      return "Hook load is decreasing below the determined value by the operator. (6.4; MinHookLoad, 10.2.4)";
    case EmergencyCondition::kTopdriveTorqueHigh:
      return "The topdrive torque exceeds the limit value entered by the operator. (6.4)";
    case EmergencyCondition::kMudDeltaPChange:
      return "The mud pressure difference on bit exhibits a larger fall or rise than a determined value. (6.4)";
    case EmergencyCondition::kTorqueTransferFailure:
      return "During torque transferring from brake to motors, if the drum does not move in hoist direction and "
             "torque is reached to travelling. (6.4)";
    case EmergencyCondition::kLoweringWhileHoisting:
      return "The travelling block is lowering when commanding hoist. (6.4)";
    case EmergencyCondition::kEncoderFailure:
    case EmergencyCondition::kLoadCellFailure:
      return "Some of determined encoders and or load-cells are failed. (6.4)";
    case EmergencyCondition::kSpeedNotFollowing:
      return "The hook measured vertical speed is not following the given reference by the joy-stick. (6.4)";
    case EmergencyCondition::kJoystickFault:
      return "Out of these states, the joy-stick will be in the fault state. (10.2.1; not in the 6.4 list)";
    case EmergencyCondition::kPowerLoss:
      return "The drawworks drive has lost its power. (derrick's; not in the 6.4 list)";
    case EmergencyCondition::kOverspeed:
      return "The hook speed exceeds the overspeed limit. (derrick's; not in the 6.4 list)";
    case EmergencyCondition::kStationPassed:
      return "The hook has passed a travel stop (TTS, DTS of 6.2) towards the limit. (derrick's; not in the 6.4 list)";
  }
  return "unknown";
}

void EmergencyStopsParams::Validate() const {
  Validate([](const char* field, const std::string& expectation) {
    throw InputError(std::string("emergency stops: ") + field + " " + expectation);
  });
}

void EmergencyStopsParams::Validate(const std::function<void(const char*, const std::string&)>& fail) const {
  const auto positive = [&](double v, const char* name, bool allow_inf) {
    if (!(v > 0.0) || (!allow_inf && !std::isfinite(v))) {
      fail(name, std::string("must be > 0") + (allow_inf ? "" : " and finite") + ", got " + FormatNumber(v, 6));
    }
  };
  if (std::isnan(min_hook_load)) fail("min_hook_load", "must not be NaN (-inf: off)");
  positive(topdrive_torque_limit, "topdrive_torque_limit", true);
  positive(delta_p_max_change, "delta_p_max_change", true);
  positive(delta_p_baseline_time, "delta_p_baseline_time", false);
  positive(lowering_speed, "lowering_speed", false);
  positive(following_tolerance, "following_tolerance", true);
  positive(standstill_speed, "standstill_speed", false);
  positive(category2_deceleration, "category2_deceleration", false);
  positive(soft_trip_deceleration, "soft_trip_deceleration", false);
  positive(overspeed_limit, "overspeed_limit", true);
  positive(station_pass_speed, "station_pass_speed", false);
  if (std::isnan(top_stop) || std::isnan(bottom_stop) || !(top_stop < bottom_stop)) {
    fail("top_stop", "must lie above bottom_stop (TTS above DTS, positions positive down)");
  }
  if (!(std::isfinite(torque_transfer_time) && torque_transfer_time >= 0.0)) {
    fail("torque_transfer_time", "must be finite and >= 0 s");
  }
  if (!(std::isfinite(following_time) && following_time >= 0.0)) fail("following_time", "must be finite and >= 0 s");
}

EmergencyStops::EmergencyStops(const EmergencyStopsParams& p, std::size_t log_capacity) : p_(p), log_(log_capacity) {
  p_.Validate();
}

std::uint32_t EmergencyStops::Evaluate(const EmergencyStopsInputs& in, double t) {
  const double dt = started_ ? std::max(0.0, t - t_prev_) : 0.0;
  // Comparisons are written so that a NaN measurement trips the check (fail safe).
  const bool speed_valid = std::isfinite(in.hook_speed);
  const bool load_valid = std::isfinite(in.hook_load);

  std::array<bool, kNumEmergencyConditions> holds{};
  holds[static_cast<int>(EmergencyCondition::kEmergencyButton)] = in.emergency_button;
  holds[static_cast<int>(EmergencyCondition::kHookLoadLow)] =
      in.load_cell_ok && load_valid && in.hook_load < p_.min_hook_load;
  holds[static_cast<int>(EmergencyCondition::kTopdriveTorqueHigh)] =
      !(std::abs(in.topdrive_torque) <= p_.topdrive_torque_limit);

  bool delta_p = false;
  if (in.circulating && std::isfinite(in.mud_delta_p)) {
    if (!baseline_valid_) {
      baseline_valid_ = true;
      delta_p_baseline_ = in.mud_delta_p;
    }
    delta_p = std::abs(in.mud_delta_p - delta_p_baseline_) > p_.delta_p_max_change;
    // Updated after the check, so a step is compared with the level before it.
    delta_p_baseline_ += dt / (p_.delta_p_baseline_time + dt) * (in.mud_delta_p - delta_p_baseline_);
  } else {
    baseline_valid_ = false;
    delta_p = in.circulating;  // circulating with a non-finite ΔP: the sensor is gone
  }
  holds[static_cast<int>(EmergencyCondition::kMudDeltaPChange)] = delta_p;

  const bool transfer_raw = in.torque_transfer && std::abs(in.motor_torque) >= in.travelling_torque &&
                            !(in.hook_speed < -p_.standstill_speed);
  holds[static_cast<int>(EmergencyCondition::kTorqueTransferFailure)] =
      Persists(transfer_raw, t, p_.torque_transfer_time, transfer_holding_, transfer_since_);
  holds[static_cast<int>(EmergencyCondition::kLoweringWhileHoisting)] =
      in.hook_speed_reference < -p_.standstill_speed && in.hook_speed > p_.lowering_speed;
  holds[static_cast<int>(EmergencyCondition::kEncoderFailure)] = !in.encoder_ok || !speed_valid;
  holds[static_cast<int>(EmergencyCondition::kLoadCellFailure)] = !in.load_cell_ok || !load_valid;
  const bool following_raw = !(std::abs(in.hook_speed - in.hook_speed_reference) <= p_.following_tolerance);
  holds[static_cast<int>(EmergencyCondition::kSpeedNotFollowing)] =
      Persists(following_raw, t, p_.following_time, following_holding_, following_since_);
  holds[static_cast<int>(EmergencyCondition::kJoystickFault)] = in.joystick_fault;
  holds[static_cast<int>(EmergencyCondition::kPowerLoss)] = !in.drive_power_ok;
  holds[static_cast<int>(EmergencyCondition::kOverspeed)] = !(std::abs(in.hook_speed) <= p_.overspeed_limit);
  // Up is negative: past TTS going up, or past DTS going down.
  holds[static_cast<int>(EmergencyCondition::kStationPassed)] =
      (in.hook_position < p_.top_stop && in.hook_speed < -p_.station_pass_speed) ||
      (in.hook_position > p_.bottom_stop && in.hook_speed > p_.station_pass_speed);

  std::uint32_t mask = 0;
  for (int i = 0; i < kNumEmergencyConditions; ++i) {
    if (holds[i] && p_.category[i] != StopCategory::kNone) mask |= 1u << i;
  }
  return mask;
}

double EmergencyStops::SpeedLimit(StopCategory s, double t) const {
  const double elapsed = t - ramp_start_time_;
  switch (s) {
    case StopCategory::kNone: return std::numeric_limits<double>::infinity();
    case StopCategory::kSoftTrip: return std::max(0.0, ramp_start_speed_ - p_.soft_trip_deceleration * elapsed);
    case StopCategory::kCategory2: return std::max(0.0, ramp_start_speed_ - p_.category2_deceleration * elapsed);
    case StopCategory::kCategory2BrakeOnly:
    case StopCategory::kCategory0: return 0.0;
  }
  return 0.0;
}

EmergencyStopsOutputs EmergencyStops::Step(const EmergencyStopsInputs& in, double t) {
  const std::uint32_t mask = Evaluate(in, t);
  started_ = true;
  t_prev_ = t;

  StopCategory worst = StopCategory::kNone;
  EmergencyCondition worst_condition = EmergencyCondition::kEmergencyButton;
  for (int i = 0; i < kNumEmergencyConditions; ++i) {
    if (((mask >> i) & 1u) && p_.category[i] > worst) {
      worst = p_.category[i];
      worst_condition = static_cast<EmergencyCondition>(i);
    }
  }

  if (worst > state_) {
    const double v = std::max(std::abs(in.hook_speed), std::abs(in.hook_speed_reference));
    // Escalating from one ramp to a steeper one continues from where the old ramp is now.
    const bool ramping = state_ == StopCategory::kSoftTrip || state_ == StopCategory::kCategory2;
    ramp_start_speed_ = ramping ? SpeedLimit(state_, t) : (std::isfinite(v) ? v : 0.0);
    ramp_start_time_ = t;
    log_.Record(t, state_, worst, ToString(worst_condition));
    state_ = worst;
    trigger_ = worst_condition;
  } else if (state_ != StopCategory::kNone && in.reset && mask == 0 &&
             std::abs(in.hook_speed) <= p_.standstill_speed) {
    log_.Record(t, state_, StopCategory::kNone, "reset by operator");
    state_ = StopCategory::kNone;
  }

  EmergencyStopsOutputs out;
  out.active = state_;
  out.trigger = trigger_;
  out.active_conditions = mask;
  switch (state_) {
    case StopCategory::kNone:
      break;
    case StopCategory::kSoftTrip:
      out.action = StopAction::kSoftTrip;
      break;
    case StopCategory::kCategory2:
      out.action = StopAction::kControlledRampDown;
      break;
    case StopCategory::kCategory2BrakeOnly:
      out.action = StopAction::kBrakeOnly;
      out.torque_enabled = false;
      out.brake_applied = true;
      break;
    case StopCategory::kCategory0:
      out.action = StopAction::kTorqueOffAndBrake;
      out.drive_power = false;
      out.torque_enabled = false;
      out.brake_applied = true;
      break;
  }
  out.speed_limit = SpeedLimit(state_, t);
  out.motion_inhibited = state_ != StopCategory::kNone;
  return out;
}

}  // namespace derrick::supervisor
