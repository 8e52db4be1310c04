#pragma once

#include <string_view>

#include "derrick/supervisor/transition_log.h"

namespace derrick::supervisor {

/// The five operating modes of 6.3 and 10.2.3, plus idle. Chapter 4 defines the operations behind
/// them: tripping (4.1, pulling the string out and running it back in, no rotation), drilling
/// (4.2, cutting with the rotating bit), reaming (4.3, lowering with the bit rotating and no rock
/// contact) and back-reaming (4.4, the same hoisting). 5.3 adds position control to tripping.
enum class OperationMode : int {
  kIdle = 0,  ///< no mode selected (power-up, after an emergency stop): the hook is held
  kTpc = 1,   ///< tripping position control: move to an operator-set position (5.3, 9.5.3)
  kTvc = 2,   ///< tripping velocity control: the joystick sets the hook speed (5.3, 9.5.1)
  kDvc = 3,   ///< drilling velocity control: the hook lowers at the ROP reference (5.4, 9.5.5)
  kRvc = 4,   ///< reaming velocity control: lowering only, top drive rotating (4.3, 5.7)
  kBrvc = 5,  ///< back-reaming velocity control: hoisting only, top drive rotating (4.4, 5.7)
};

/// States of the chart: the modes, with drilling split into its initiation (waiting DWT, 5.4) and
/// drilling proper.
enum class OperationState : int {
  kIdle = 0,
  kTpc = 1,
  kTvc = 2,
  kDrillingInitiation = 3,  ///< rotation started, hook held for DWT seconds
  kDvc = 4,
  kRvc = 5,
  kBrvc = 6,
};

std::string_view ToString(OperationMode m);
std::string_view ToString(OperationState s);

/// DWT, the drawworks wait time before lowering when drilling starts (parameters.md).
inline constexpr double kFieldDrawworksWaitTime = 0.1;       ///< Appendix A, field rig
inline constexpr double kScenarioDrawworksWaitTime = 0.3;    ///< used in the 9.5.5 scenario
inline constexpr double kPrototypeDrawworksWaitTime = 0.02;  ///< Appendix A, prototype (uncertain decoding)

struct OperationModesParams {
  double dwt = kFieldDrawworksWaitTime;  ///< s, ≥ 0
  /// |v| below which the hook counts as at rest, m/s. A mode can only be entered at rest, since the
  /// chart image (Fig. 10.14) is not in the text; derrick keeps a moving hook in its mode.
  double standstill_speed = 1e-3;
  /// TPC stops the request within this distance of the position reference, m.
  double position_tolerance = 5e-3;
  /// 10.2.3: the prototype has only TPC, TVC and DVC; RVC and BRVC requests are refused.
  bool prototype = false;

  void Validate() const;  ///< throws InputError
};

struct OperationModesInputs {
  OperationMode requested = OperationMode::kIdle;  ///< the operator's selection
  double joystick_speed = 0.0;  ///< m/s, positive down: the joystick request after the travel stations
  double hook_position = 0.0;   ///< m, positive down
  double hook_speed = 0.0;      ///< measured, m/s
  double position_reference = 0.0;  ///< TPC target, m
  double rop_reference = 0.0;   ///< drilling speed, m/s ≥ 0 (preset ROP or the autonomous driller's)
  double rpm_reference = 0.0;   ///< top-drive speed for drilling and (back-)reaming, rad/s
  bool emergency_stop = false;  ///< a stop is active (EmergencyStops): forces idle
};

enum class VerticalControl : int { kHold = 0, kPosition = 1, kVelocity = 2 };

struct OperationModesOutputs {
  OperationState state = OperationState::kIdle;
  VerticalControl vertical = VerticalControl::kHold;
  double hook_speed_request = 0.0;   ///< m/s, positive down
  double position_reference = 0.0;   ///< m, meaningful in TPC
  double rotary_speed_reference = 0.0;  ///< rad/s; 0 while tripping
  bool drilling = false;             ///< DVC proper: the bit is being fed
  double dwt_remaining = 0.0;        ///< s left of DWT during drilling initiation
  bool request_rejected = false;     ///< the requested mode could not be entered this sample
};

/// The operating-mode chart of 6.3 and 10.2.3, with the drilling initiation of 5.4 and 9.5.5.
///
/// The operator requests a mode; the chart enters it when that is safe:
///  - idle is always accepted, and an emergency stop forces it (a stop ends every mode, and
///    drilling must then be initiated again);
///  - leaving drilling (to any mode) is always accepted, since stopping the feed is safe;
///  - any other change needs the hook at rest, and TPC a finite position reference;
///  - requesting DVC enters the drilling initiation: the top drive gets its rpm reference while the
///    hook is held, and only after DWT does the hook lower at the ROP reference ("the hook should
///    wait a few moments (DWT) for the drillstring to reach the desired rpm, then start lowering",
///    5.4; in 9.5.5 initiation at 2.5 s, DWT 0.3 s, lowering from 2.8 s). DWT is a pure timer as
///    printed; the rpm is not checked.
///
/// TPC follows 9.5.3: the joystick still sets the speed, but only towards the target; pushed the
/// other way the hook does not move, and within position_tolerance the request is zero.
/// RVC lowers only and BRVC hoists only, with rotation; TVC and TPC do not rotate.
///
///   OperationModes modes(OperationModesParams{.dwt = kScenarioDrawworksWaitTime});
///   const OperationModesOutputs m = modes.Step(in, t);
class OperationModes final {
 public:
  explicit OperationModes(const OperationModesParams& p,
                          std::size_t log_capacity = TransitionLog<OperationState>::kDefaultCapacity);

  OperationModesOutputs Step(const OperationModesInputs& in, double t);

  OperationState state() const { return state_; }
  const TransitionLog<OperationState>& log() const { return log_; }
  const OperationModesParams& params() const { return p_; }

 private:
  void Enter(OperationState to, double t, std::string_view cause);

  OperationModesParams p_;
  OperationState state_ = OperationState::kIdle;
  TransitionLog<OperationState> log_;
  double entered_at_ = 0.0;
};

}  // namespace derrick::supervisor
