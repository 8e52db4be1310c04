#pragma once

#include <functional>

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include "derrick/supervisor/transition_log.h"

namespace derrick::supervisor {

/// The four kinds of emergency stop of 6.4 (after [87] and IEC 60204-32), ordered by severity.
/// Also the states of the chart: kNone is normal operation.
enum class StopCategory : int {
  kNone = 0,              ///< normal operation (as a condition's category: the check is disabled)
  kSoftTrip = 1,          ///< "an operational condition that occurs when the system detects a non-critical fault"
  kCategory2 = 2,         ///< "a controlled stop with power left available to the drawworks actuators"
  kCategory2BrakeOnly = 3,  ///< "a controlled stop using the friction brakes. Torque is zeroed to the drawworks actuators"
  kCategory0 = 4,         ///< "stopping by immediate removal of power to the drawworks actuators"
};

/// What the drawworks is told to do under each category.
enum class StopAction : int {
  kNone = 0,
  kSoftTrip = 1,             ///< power and torque kept; the speed request ramps to zero at the normal rate; no new motion until reset
  kControlledRampDown = 2,   ///< power and torque kept; the speed request ramps to zero at the emergency rate
  kBrakeOnly = 3,            ///< power kept, torque reference zeroed, friction brake applied
  kTorqueOffAndBrake = 4,    ///< power removed, so torque is off and the (spring-applied) brake sets
};

/// Every condition the thesis names as leading to an emergency stop. Thesis wording, 6.4 ("Some of
/// conditions leading to an emergency stop are mentioned below") unless noted:
enum class EmergencyCondition : int {
  /// "Operator's emergency stop pushbutton is pressed." 10.2.4 uses it as the prototype's case of a
  /// hardware fault: "the tripping or drilling processes ... should be stopped".
  kEmergencyButton = 0,
  /// "Hook load is decreasing below the determined value by the operator." 10.2.4: "if the
  /// measured hook weight drops under a determined value (MinHookLoad) ... the operation should be stopped".
  kHookLoadLow = 1,
  /// "The topdrive torque exceeds the limit value entered by the operator."
  kTopdriveTorqueHigh = 2,
  /// "The mud pressure difference on bit exhibits a larger fall or rise than a determined value."
  kMudDeltaPChange = 3,
  /// "During torque transferring from brake to motors, if the drum does not move in hoist direction
  /// and torque is reached to travelling." (The transfer sequence of 3.2, [87].)
  kTorqueTransferFailure = 4,
  /// "The travelling block is lowering when commanding hoist."
  kLoweringWhileHoisting = 5,
  /// "Some of determined encoders and or load-cells are failed." — the encoder half.
  kEncoderFailure = 6,
  /// "Some of determined encoders and or load-cells are failed." — the load-cell half.
  kLoadCellFailure = 7,
  /// "The hook measured vertical speed is not following the given reference by the joy-stick."
  kSpeedNotFollowing = 8,
  /// Not in the 6.4 list (which ends in "…"): the joystick's fault state of 10.2.1, a non-critical
  /// fault in the sense of the soft trip.
  kJoystickFault = 9,
  /// Not in the 6.4 list: the drive reports its power gone (a supply or DC-bus fault). Cat 0 is
  /// what has happened already; the stop sets the brake, which is spring-applied.
  kPowerLoss = 10,
  /// Not in the 6.4 list: |hook speed| above overspeed_limit, the hook running away (a drive that
  /// cannot hold the load, a parted brake band).
  kOverspeed = 11,
  /// Not in the 6.4 list: the hook beyond a travel stop (TTS, DTS: 6.2) moving on towards the limit
  /// faster than station_pass_speed, i.e. the travel-station chart (6.2) did not stop it there.
  kStationPassed = 12,
};
inline constexpr int kNumEmergencyConditions = 13;

std::string_view ToString(StopCategory c);
std::string_view ToString(StopAction a);
/// Short name of the condition, also the transition's cause in the log.
std::string_view ToString(EmergencyCondition c);
/// The sentence the thesis prints for the condition (6.4), for reports.
std::string_view ThesisWording(EmergencyCondition c);

struct EmergencyStopsParams {
  /// The category each condition triggers; kNone disables the check. The thesis lists the
  /// conditions but assigns none to a category, so the defaults are derrick's, chosen by what
  /// can still be trusted when the condition holds:
  ///   pushbutton → Cat 0 (IEC 60204: an emergency stop is Cat 0 or 1);
  ///   lowering while commanding hoist → Cat 0 (the drive is losing the load; only the brake can hold it);
  ///   torque-transfer failure, encoder failure → Cat 2 brake only (the motors cannot be trusted
  ///     to stop the load: no motion at travelling torque, or no speed feedback);
  ///   hook load low, top-drive torque high, load-cell failure, speed not following → Cat 2
  ///     (the speed loop still works, so stop under control);
  ///   mud ΔP change, joystick fault → soft trip (non-critical: stop and wait for the operator);
  ///   power loss → Cat 0 (the power is gone already); overspeed, station passed → Cat 2 brake only
  ///     (the speed loop has already failed to hold the hook, or the stop is near the limit).
  std::array<StopCategory, kNumEmergencyConditions> category = {
      StopCategory::kCategory0,          StopCategory::kCategory2, StopCategory::kCategory2,
      StopCategory::kSoftTrip,           StopCategory::kCategory2BrakeOnly, StopCategory::kCategory0,
      StopCategory::kCategory2BrakeOnly, StopCategory::kCategory2, StopCategory::kCategory2,
      StopCategory::kSoftTrip,           StopCategory::kCategory0, StopCategory::kCategory2BrakeOnly,
      StopCategory::kCategory2BrakeOnly};

  double min_hook_load = -std::numeric_limits<double>::infinity();  ///< MinHookLoad, N (10.2.4)
  double topdrive_torque_limit = std::numeric_limits<double>::infinity();  ///< |τ| limit, N·m
  /// Largest allowed |ΔP − baseline|, Pa; the baseline follows ΔP through a first-order low-pass of
  /// time constant delta_p_baseline_time, so a slow drift is tolerated and a sudden fall or rise is not.
  double delta_p_max_change = std::numeric_limits<double>::infinity();
  double delta_p_baseline_time = 10.0;  ///< s
  /// The torque-transfer check fires when the motor torque has reached the travelling torque and the
  /// hook has not moved up (v > −standstill_speed) for this long, s.
  double torque_transfer_time = 0.5;
  /// "Lowering": measured v above this, m/s, while the reference hoists (below −standstill_speed).
  double lowering_speed = 0.01;
  /// |v − v_ref| above following_tolerance for following_time, m/s and s.
  double following_tolerance = std::numeric_limits<double>::infinity();
  double following_time = 0.2;
  double standstill_speed = 1e-3;       ///< m/s
  double category2_deceleration = 1.0;  ///< m/s², the Cat 2 ramp of the speed bound
  double soft_trip_deceleration = 0.3;  ///< m/s², the soft trip's (normal) ramp
  double overspeed_limit = std::numeric_limits<double>::infinity();  ///< |v| limit, m/s
  /// The travel stops TTS and DTS, m, positive down (infinite: the check is off), and the speed
  /// beyond them, m/s, that counts as passing a stop rather than creeping past it after a reset.
  double top_stop = -std::numeric_limits<double>::infinity();
  double bottom_stop = std::numeric_limits<double>::infinity();
  double station_pass_speed = 0.05;

  void Validate() const;  ///< throws InputError
  /// The same checks; the first broken one calls fail(field, expectation) (the field as named
  /// here, e.g. "overspeed_limit"), which must not return, so that a job names its own key.
  void Validate(const std::function<void(const char* field, const std::string& expectation)>& fail) const;
};

/// One sample of everything the conditions look at. Defaults are the healthy values, so a test or
/// an app sets only what it measures.
struct EmergencyStopsInputs {
  bool emergency_button = false;
  double hook_load = 0.0;              ///< measured hook weight, N
  double topdrive_torque = 0.0;        ///< N·m
  double mud_delta_p = 0.0;            ///< mud pressure difference on the bit, Pa
  bool circulating = false;            ///< pumps on: the ΔP check runs only then
  bool torque_transfer = false;        ///< the brake-to-motor torque transfer is in progress
  double motor_torque = 0.0;           ///< drawworks motor torque, N·m (positive hoists)
  double travelling_torque = std::numeric_limits<double>::infinity();  ///< torque that starts travel, N·m
  double hook_speed_reference = 0.0;   ///< m/s, positive down (the joystick's, after the stations)
  double hook_speed = 0.0;             ///< measured, m/s, positive down
  bool encoder_ok = true;
  bool load_cell_ok = true;
  bool joystick_fault = false;
  bool drive_power_ok = true;          ///< the drawworks drive reports its power available
  double hook_position = 0.0;          ///< measured, m, positive down
  bool reset = false;                  ///< operator acknowledges the stop
};

struct EmergencyStopsOutputs {
  StopCategory active = StopCategory::kNone;
  StopAction action = StopAction::kNone;
  bool drive_power = true;     ///< power available to the drawworks actuators
  bool torque_enabled = true;  ///< the torque reference may be non-zero
  bool brake_applied = false;  ///< friction brake commanded on
  bool motion_inhibited = false;  ///< no new motion until reset
  /// Bound on |hook speed reference|, m/s: infinite in normal operation, ramping to zero during a
  /// soft trip or Cat 2 stop, zero under brake-only and Cat 0. Apply it with LimitSpeed().
  double speed_limit = std::numeric_limits<double>::infinity();
  EmergencyCondition trigger = EmergencyCondition::kEmergencyButton;  ///< meaningful when active != kNone
  std::uint32_t active_conditions = 0;  ///< bit i set: condition i holds this sample

  double LimitSpeed(double v) const { return v > speed_limit ? speed_limit : (v < -speed_limit ? -speed_limit : v); }
  bool Holds(EmergencyCondition c) const { return (active_conditions >> static_cast<int>(c)) & 1u; }
};

/// The emergency-stop chart of 6.4 and 10.2.4.
///
/// Every sample, each enabled condition is evaluated. When one holds whose category is more severe
/// than the current state, the chart moves to that category (escalation; the log's cause is the
/// condition's name). A stop latches: it does not clear when its condition does. It is left only by
/// `reset` with no enabled condition holding and the hook at rest, and always to normal. A less
/// severe condition during a stop changes nothing.
///
/// The ramp of a soft trip or Cat 2 stop starts from max(|v|, |v_ref|) at the trigger and falls at
/// its deceleration; escalating from one to the other starts the new ramp from the current bound.
///
///   EmergencyStops estop(params);
///   const EmergencyStopsOutputs e = estop.Step(in, t);
///   v_ref = e.LimitSpeed(v_ref);
///   if (!e.torque_enabled) torque = 0;
///   modes_in.emergency_stop = e.active != StopCategory::kNone;
class EmergencyStops final {
 public:
  explicit EmergencyStops(const EmergencyStopsParams& p,
                          std::size_t log_capacity = TransitionLog<StopCategory>::kDefaultCapacity);

  EmergencyStopsOutputs Step(const EmergencyStopsInputs& in, double t);

  StopCategory state() const { return state_; }
  const TransitionLog<StopCategory>& log() const { return log_; }
  const EmergencyStopsParams& params() const { return p_; }

 private:
  std::uint32_t Evaluate(const EmergencyStopsInputs& in, double t);
  // The bound on |v_ref| that state s commands at time t, given the current ramp.
  double SpeedLimit(StopCategory s, double t) const;

  EmergencyStopsParams p_;
  StopCategory state_ = StopCategory::kNone;
  TransitionLog<StopCategory> log_;
  EmergencyCondition trigger_ = EmergencyCondition::kEmergencyButton;
  bool started_ = false;
  double t_prev_ = 0.0;
  // Mud ΔP baseline (low-pass) and the persistence timers of the checks that need one.
  bool baseline_valid_ = false;
  double delta_p_baseline_ = 0.0;
  bool transfer_holding_ = false;
  double transfer_since_ = 0.0;
  bool following_holding_ = false;
  double following_since_ = 0.0;
  // The ramp of the speed bound.
  double ramp_start_time_ = 0.0;
  double ramp_start_speed_ = 0.0;
};

}  // namespace derrick::supervisor
