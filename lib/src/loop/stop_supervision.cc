#include "derrick/loop/stop_supervision.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"
#include "derrick/supervisor/persistence.h"

namespace derrick::loop {

using supervisor::Persists;
namespace {

void CheckFault(const TimedFault& f, const char* name, bool amount_positive) {
  if (!f.Injected()) return;
  if (!std::isfinite(f.time) || f.time < 0.0) {
    throw InputError(std::string("[faults] ") + name + ": time must be finite and >= 0 s");
  }
  if (amount_positive && !(std::isfinite(f.amount) && f.amount > 0.0)) {
    throw InputError(std::string("[faults] ") + name + ": its size must be finite and > 0");
  }
}

}  // namespace

StopSupervision::StopSupervision(const FaultSchedule& faults, double sample_time)
    : f_(faults), h_(sample_time), chart_(faults.stops) {
  CheckFault(f_.emergency_button, "emergency_button", false);
  CheckFault(f_.power_loss, "power_loss", false);
  CheckFault(f_.joystick_fault, "joystick_fault", false);
  CheckFault(f_.overload, "overload", true);
  CheckFault(f_.slack_cable, "slack_cable", true);
  CheckFault(f_.overspeed, "overspeed", true);
  CheckFault(f_.station_passed, "station_passed", false);
  CheckFault(f_.sensor_freeze, "sensor_freeze", false);
  if (f_.overspeed.Injected() && f_.overspeed.amount > 1.0) {
    throw InputError("[faults] overspeed: torque_loss must be in (0, 1], the share of the drive's torque lost");
  }
  if (f_.sensor_freeze.Injected() && f_.frozen == FrozenSensor::kNone) {
    throw InputError("[faults] sensor_freeze: name the sensor (hook_position, hook_speed or hook_load)");
  }
  const auto non_negative = [](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0.0)) throw InputError(std::string("[emergency_stops] ") + name + " must be finite and >= 0");
  };
  non_negative(f_.brake_capacity, "brake_torque");
  non_negative(f_.brake_set_time, "brake_set_time");
  non_negative(f_.sensor_check_time, "sensor_check_time");
  non_negative(f_.load_cell_tolerance, "load_cell_tolerance");
  if (!(f_.top_drive_deceleration > 0.0 && std::isfinite(f_.top_drive_deceleration))) {
    throw InputError("[emergency_stops] top_drive_deceleration must be finite and > 0 rad/s^2");
  }
  if (!(f_.encoder_tolerance > 0.0 && std::isfinite(f_.encoder_tolerance))) {
    throw InputError("[emergency_stops] encoder_tolerance must be finite and > 0 m/s");
  }
}

double StopSupervision::HookForce(double t) const {
  return f_.slack_cable.Active(t) ? -f_.slack_cable.amount : 0.0;  // the set-down string lifts the load
}

double StopSupervision::TopDriveTorque(double t) const {
  return f_.overload.Active(t) ? -f_.overload.amount : 0.0;  // against the (positive) rotation
}

double StopSupervision::DrawworksTorqueFactor(double t) const {
  if (f_.power_loss.Active(t) || !out_.torque_enabled) return 0.0;
  return f_.overspeed.Active(t) ? 1.0 - f_.overspeed.amount : 1.0;
}

double StopSupervision::StationsPosition(double t, double position) {
  if (!f_.station_passed.Active(t)) return position;
  if (std::isnan(held_stations_)) held_stations_ = position;
  return held_stations_;
}

double StopSupervision::Reading(FrozenSensor which, double t, double value, double& held) {
  if (f_.frozen != which || !f_.sensor_freeze.Active(t)) return value;
  if (std::isnan(held)) held = value;
  return held;
}

const supervisor::EmergencyStopsOutputs& StopSupervision::Sample(double t, const StopSensorValues& truth) {
  position_reading_ = Reading(FrozenSensor::kHookPosition, t, truth.hook_position, held_position_);
  speed_reading_ = Reading(FrozenSensor::kHookSpeed, t, truth.hook_speed, held_speed_);
  load_reading_ = Reading(FrozenSensor::kHookLoad, t, truth.hook_load, held_load_);

  // An encoder is judged by its two channels agreeing: the position's rate against the speed.
  const double rate = std::isnan(previous_position_reading_) ? speed_reading_
                                                               : (position_reading_ - previous_position_reading_) / h_;
  previous_position_reading_ = position_reading_;
  const bool encoder_failed = Persists(!(std::abs(rate - speed_reading_) <= f_.encoder_tolerance), t,
                                       f_.sensor_check_time, encoder_mismatch_, encoder_since_);
  // The load cell against the drive's torque, only while the drive alone carries the load.
  if (f_.load_cell_tolerance == 0.0) f_.load_cell_tolerance = 0.1 * std::abs(truth.hook_load);
  const bool load_failed = !std::isnan(truth.drive_hook_load) &&
                           Persists(std::abs(load_reading_ - truth.drive_hook_load) > f_.load_cell_tolerance, t,
                                    f_.sensor_check_time, load_mismatch_, load_since_);

  supervisor::EmergencyStopsInputs in;
  in.emergency_button = f_.emergency_button.Active(t);
  in.hook_load = load_reading_;
  in.topdrive_torque = truth.top_drive_torque;
  in.hook_speed_reference = truth.hook_speed_reference;
  in.hook_speed = speed_reading_;
  in.hook_position = position_reading_;
  in.encoder_ok = !encoder_failed;
  in.load_cell_ok = !load_failed;
  in.joystick_fault = f_.joystick_fault.Active(t);
  in.drive_power_ok = !f_.power_loss.Active(t);
  out_ = chart_.Step(in, t);
  if (out_.brake_applied && std::isnan(brake_since_)) brake_since_ = t;
  return out_;
}

double StopSupervision::LimitRotaryReference(double t, double w) {
  if (!stopping()) return w;
  if (std::isnan(rotary_stop_since_)) rotary_stop_since_ = t, rotary_stop_from_ = std::abs(w);
  const double bound = std::max(0.0, rotary_stop_from_ - f_.top_drive_deceleration * (t - rotary_stop_since_));
  return std::clamp(w, -bound, bound);
}

double StopSupervision::BrakeCapacity(double t) const {
  if (std::isnan(brake_since_) || t < brake_since_) return 0.0;
  if (f_.brake_set_time == 0.0) return f_.brake_capacity;
  return f_.brake_capacity * std::min(1.0, (t - brake_since_) / f_.brake_set_time);
}

std::vector<supervisor::TransitionRecord> StopSupervision::Transitions() const {
  std::vector<supervisor::TransitionRecord> records;
  for (const auto& e : chart_.log().entries()) {
    records.push_back({"emergency_stops", e.time, std::string(supervisor::ToString(e.from)),
                       std::string(supervisor::ToString(e.to)), std::string(e.cause)});
  }
  return records;
}

}  // namespace derrick::loop
