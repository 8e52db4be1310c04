#pragma once

#include <string_view>

#include "derrick/supervisor/transition_log.h"

namespace derrick::supervisor {

/// States of the driller's joystick, thesis 6.1 and 10.2.1 (Fig. 10.12).
enum class JoystickState : int {
  kReleased = 0,  ///< dead-man button not pressed (or pressed with the handle off centre): no motion
  kMiddle = 1,    ///< dead-man held, handle centred: the "joystick reset" the travel stations wait for
  kForward = 2,   ///< dead-man held, handle pushed forward
  kBackward = 3,  ///< dead-man held, handle pulled back
  kFault = 4,     ///< inconsistent contacts or analog signal; latched until a fault reset
};

std::string_view ToString(JoystickState s);

/// Converts the prototype's analog output to the joystick ratio RJS (10.2.1): half the supply
/// voltage in the middle, the full supply fully forward, zero fully backward, so
/// RJS = 2·V/Vsupply − 1 ∈ [−1, 1]. Not clamped, so an out-of-range voltage reaches the fault check.
inline double JoystickRatioFromVoltage(double voltage, double supply_voltage) {
  return 2.0 * voltage / supply_voltage - 1.0;
}

struct JoystickParams {
  /// VSLmax, m/s: the hook speed at full deflection with no pipes, (5.68). Field 120 ft/min,
  /// prototype 8 ft/min (parameters.md).
  double vsl_max = 0.6096;
  /// The thesis does not say which way is hoisting. By default forward lowers (positive ratio →
  /// positive speed, derrick's positive-down convention), as on a driller's chair; set true for
  /// a handle that hoists when pushed.
  bool forward_hoists = false;
  /// |RJS| below this counts as centred when checking the analog against the middle contact, and
  /// the analog may cross zero by this much against a closed forward/backward contact.
  double analog_tolerance = 0.1;
  /// How long an inconsistency must last before the fault state is entered. Contacts break before
  /// they make, so between two positions none is closed for a few milliseconds; the thesis gives
  /// no value, 50 ms covers a hand-operated switch.
  double fault_delay = 0.05;

  /// Throws InputError when a value is non-finite or out of range.
  void Validate() const;
};

/// One sample of the joystick's electrical outputs (10.2.1): three ON/OFF contacts, the analog
/// ratio and the dead-man button, plus the operator's fault reset.
struct JoystickInputs {
  bool dead_man = false;   ///< dead-man button pressed
  bool forward = false;    ///< forward contact
  bool middle = true;      ///< middle contact
  bool backward = false;   ///< backward contact
  double ratio = 0.0;      ///< RJS ∈ [−1, 1], e.g. from JoystickRatioFromVoltage
  /// VSL scale Ws0/Ws of (5.68): 1 with no pipes, less with a heavy string. The caller computes it
  /// from the hook model; (5.68) is applied as printed, without a clamp.
  double weight_scale = 1.0;
  bool fault_reset = false;  ///< operator acknowledges a joystick fault (accepted only centred)
};

struct JoystickOutputs {
  JoystickState state = JoystickState::kReleased;
  /// RJS after gating: 0 unless the dead-man is held and the handle is forward or backward, and
  /// then of the sign of the closed contact.
  double ratio = 0.0;
  /// Hook speed request, m/s, positive down: VSL = VSLmax·RJS·Ws0/Ws (5.68), signed per
  /// forward_hoists. This feeds the travel stations and then the speed-profile shaper (5.69)–(5.72).
  double speed_request = 0.0;
  /// Control word: the drive may be enabled (dead-man held and no fault). 10.2.1 sets the motor
  /// driver's control words in this chart; derrick reduces them to one enable bit.
  bool drive_enable = false;
  /// True while centred with the dead-man held: the "joystick reset" of 10.2.2.
  bool at_middle = false;
};

/// The joystick state-flow of 6.1 and 10.2.1.
///
/// Pressing the dead-man button is a must to move: releasing it drops the speed request to zero at
/// once. Pressing it with the handle deflected does not start motion; the handle must come back to
/// the middle first, so a knock on the handle while grabbing the button cannot move the hook
/// (10.2.1: "to prevent the inadvertent impacts"). In the middle the middle contact is ON and the
/// other two OFF; forward and backward likewise. Any other combination, an analog signal that
/// disagrees with the closed contact or lies outside [−1, 1] by more than analog_tolerance, or a
/// non-finite ratio, lasting longer than fault_delay, is the fault state. The fault latches: it is
/// left only by fault_reset while the inputs are consistent and the handle is centred.
///
///   Joystick js(JoystickParams{.vsl_max = 120 * units::kFeetPerMinute});
///   const JoystickOutputs out = js.Step(in, t);   // every supervisor sample
///   travel_in.speed_request = out.speed_request;
///   travel_in.joystick_reset = out.at_middle;
class Joystick final {
 public:
  explicit Joystick(const JoystickParams& p, std::size_t log_capacity = TransitionLog<JoystickState>::kDefaultCapacity);

  JoystickOutputs Step(const JoystickInputs& in, double t);

  JoystickState state() const { return state_; }
  const TransitionLog<JoystickState>& log() const { return log_; }
  const JoystickParams& params() const { return p_; }

 private:
  void Enter(JoystickState to, double t, std::string_view cause);

  JoystickParams p_;
  JoystickState state_ = JoystickState::kReleased;
  TransitionLog<JoystickState> log_;
  bool inconsistent_ = false;
  double inconsistent_since_ = 0.0;
};

}  // namespace derrick::supervisor
