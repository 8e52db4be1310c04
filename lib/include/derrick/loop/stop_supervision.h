#pragma once

// The emergency stops of 6.4 and 10.2.4 inside a simulated case: the injected faults
// (fault_schedule.h) act on the plant and on the sensors, the chart (supervisor/emergency_stops.h)
// reads the sensors each controller sample, and its category acts on the rig:
//   soft trip, Cat 2: the hook-speed reference is bounded by the chart's ramp (power and torque kept,
//     the speed loop brings the hook to rest);
//   Cat 2 brake only: the drawworks torque command is zeroed and the brake sets;
//   Cat 0: power removed, so the torque is zero, and the spring-applied brake sets;
//   every category: the top drive's speed reference ramps to zero at top_drive_deceleration (the
//     thesis's categories speak of the drawworks only; 10.2.4 says "the tripping or drilling
//     processes ... should be stopped", and a string left turning under a braked hook is not stopped).
// The brake's capacity rises linearly over brake_set_time after the chart applies it.
// A frozen sensor feeds the emergency-stop chart its held value (the station_passed fault, not a
// frozen sensor, is what freezes the travel-station chart's position input); the speed loops keep
// the drive's own motor-encoder feedback, which no fault touches.

#include <array>
#include <limits>
#include <utility>
#include <vector>

#include "derrick/loop/fault_schedule.h"
#include "derrick/supervisor/emergency_stops.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

/// The columns a case with emergency stops adds to its log, after the channels: the chart's state
/// (StopCategory: 0 normal … 4 Cat 0), the brake's capacity now, and the two readings it judges by.
inline constexpr std::array<std::pair<const char*, const char*>, 4> kStopLogColumns = {
    {{"stop_category", "1"}, {"brake_capacity", "N.m"}, {"hook_load_reading", "N"}, {"hook_speed_reading", "m/s"}}};

/// What the sensors would read without faults, at one controller sample (SI, positions positive down).
struct StopSensorValues {
  double hook_position = 0, hook_speed = 0;
  double hook_load = 0;  ///< the lines' pull on the hook, N (the dead-line load cell)
  /// The load the drive's torque and the hook's acceleration imply by (3.18), N; NaN while the
  /// brake carries part of the load (the drive cannot know it).
  double drive_hook_load = NAN;
  double top_drive_torque = 0;      ///< N·m
  double hook_speed_reference = 0;  ///< m/s, the reference the loop is about to follow
};

class StopSupervision final {
 public:
  /// Throws InputError for settings that make no sense (StopsParams::Validate and the fault sizes).
  StopSupervision(const FaultSchedule& faults, double sample_time);

  /// Forces the faults put on the plant at time t: N positive down on the hook, N·m on the top drive.
  double HookForce(double t) const;
  double TopDriveTorque(double t) const;
  /// The fraction of the commanded drawworks torque that reaches the motor at t: 0 without power or
  /// when the stop zeroes the torque, 1 − overspeed's share after a drive fault, else 1.
  double DrawworksTorqueFactor(double t) const;
  /// The position the travel-station chart reads (frozen after a station_passed fault).
  double StationsPosition(double t, double position);

  /// One controller sample of the chart, from the true values.
  const supervisor::EmergencyStopsOutputs& Sample(double t, const StopSensorValues& truth);
  /// The references the loops follow under the stop in force.
  double LimitHookReference(double v) const { return out_.LimitSpeed(v); }
  double LimitRotaryReference(double t, double w);
  /// N·m at the drum the brake can carry at t.
  double BrakeCapacity(double t) const;

  bool stopping() const { return out_.active != supervisor::StopCategory::kNone; }
  const supervisor::EmergencyStopsOutputs& outputs() const { return out_; }
  const supervisor::EmergencyStops& chart() const { return chart_; }
  /// The sensors' readings at the last sample, as the chart saw them.
  double hook_load_reading() const { return load_reading_; }
  double hook_speed_reading() const { return speed_reading_; }
  double hook_position_reading() const { return position_reading_; }
  /// The chart's transitions as records of the case's supervisor log (machine "emergency_stops").
  std::vector<supervisor::TransitionRecord> Transitions() const;

 private:
  double Reading(FrozenSensor which, double t, double value, double& held);

  FaultSchedule f_;
  double h_;
  supervisor::EmergencyStops chart_;
  supervisor::EmergencyStopsOutputs out_;
  double held_position_ = NAN, held_speed_ = NAN, held_load_ = NAN, held_stations_ = NAN;
  double position_reading_ = NAN, speed_reading_ = 0, load_reading_ = 0;
  double previous_position_reading_ = NAN;
  bool encoder_mismatch_ = false, load_mismatch_ = false;
  double encoder_since_ = 0, load_since_ = 0;
  double brake_since_ = NAN;         // s, when the chart applied the brake
  double rotary_stop_since_ = NAN;   // s, when the stop began for the top drive
  double rotary_stop_from_ = 0;      // rad/s, |reference| then
};

}  // namespace derrick::loop
