#pragma once

// The faults a simulate job injects ([faults]) and the emergency-stop settings it runs them under
// ([emergency_stops]): what happens to the rig, and when. Plain data; StopSupervision
// (stop_supervision.h) plays it against the emergency-stop chart of 6.4 during a case.

#include <cmath>
#include <string>

#include "derrick/supervisor/emergency_stops.h"

namespace derrick::loop {

/// A fault that starts at `time` (s; NaN = not injected) with a size.
struct TimedFault {
  double time = NAN;
  double amount = 0.0;
  bool Active(double t) const { return t >= time; }  // false while time is NaN
  bool Injected() const { return !std::isnan(time); }
};

/// Which sensor freezes: its reading holds the value it had at the fault's time.
enum class FrozenSensor { kNone, kHookPosition, kHookSpeed, kHookLoad };

struct FaultSchedule {
  bool enabled = false;  ///< a [faults] or [emergency_stops] table: the chart runs in the case

  TimedFault emergency_button;  ///< the operator presses the pushbutton (kEmergencyButton)
  TimedFault power_loss;        ///< the drawworks drive loses its power: torque off, reported (kPowerLoss)
  TimedFault joystick_fault;    ///< the joystick reports its fault state (kJoystickFault, 10.2.1)
  TimedFault overload;          ///< amount N·m against the top drive's rotation: a stuck bit (kTopdriveTorqueHigh)
  TimedFault slack_cable;       ///< amount N lifting the hook's load: the string sets down (kHookLoadLow)
  TimedFault overspeed;         ///< amount ∈ (0, 1]: the fraction of the drawworks torque the drive loses
                                ///< without noticing, so the hook runs away (kOverspeed)
  TimedFault station_passed;    ///< the travel-station chart's position input freezes: it no longer sees
                                ///< the stops (kStationPassed, from the chart's own position sensor)
  TimedFault sensor_freeze;     ///< `frozen` holds its value (kEncoderFailure or kLoadCellFailure)
  FrozenSensor frozen = FrozenSensor::kNone;

  supervisor::EmergencyStopsParams stops;  ///< categories and thresholds of the chart
  /// The travel limits TTL and DTL, m, positive down, that a stop is checked against (infinite: none).
  double top_limit = -INFINITY, bottom_limit = INFINITY;
  double brake_capacity = 0.0;     ///< N·m at the drum when fully set
  double brake_set_time = 0.3;     ///< s from "applied" to full capacity (a spring-applied brake's lag)
  double top_drive_deceleration = 10.0;  ///< rad/s²: the top drive's speed reference ramps to 0 in a stop
  /// Cross-checks that find a frozen sensor: |Δx/h − v| above encoder_tolerance (m/s), or the load
  /// cell against the load the drive's torque implies (3.18) above load_cell_tolerance (N), for
  /// sensor_check_time (s).
  double encoder_tolerance = 0.05;
  double load_cell_tolerance = 0.0;  ///< 0: 10 % of the first sample's line pull
  double sensor_check_time = 0.2;
};

}  // namespace derrick::loop
