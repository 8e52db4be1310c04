#pragma once

// The operator chain of thesis chapters 4–6 in front of the speed loops. Each controller sample:
//   joystick (6.1, 10.2.1) → VSL (5.68) → travel stations (6.2, 10.2.2) → operation modes with
//   drilling initiation and DWT (6.3, 5.4) → [autonomous drilling (ch. 8) or WOB limiter (5.6)] →
//   second-order reference shaping (5.69)–(5.72) → hook-speed and top-drive-speed references.
// The state machines are this folder's; the chain wires them to the plant's measurements and
// keeps their transitions. A job's [supervisor] table is read into SupervisionConfig by apps/job.

#include <memory>
#include <string>
#include <vector>

#include "derrick/model/rig_config.h"

namespace derrick::supervisor {

struct SupervisionConfig {
  bool enabled = false;
  std::string stations = "field";      ///< "field" | "prototype" | "none": TTL/TTS/DTS/DTL of parameters.md
  double vsl_max = 0.6096;             ///< m/s (field 120 ft/min; prototype 8 ft/min)
  double shaper_wn = 100, shaper_zeta = 1;  ///< (5.69)–(5.72); 9.5 uses ωn = 100, ξ = 1
  double rotary_shaper_wn = 20;        ///< rad/s, shaping of the top-drive reference (0 = none)
  double dwt = 0.1;                    ///< s, drawworks wait time
  bool forward_hoists = false;
  struct ModeChange {
    double time;
    std::string mode;  ///< idle | TPC | TVC | DVC | RVC | BRVC
  };
  std::vector<ModeChange> modes;
  std::string wob_limiter = "none";    ///< none | rop | rpm | rpm_then_rop (5.73)–(5.75)
  double wob_max = 650 * 4.4482216152605;  ///< N
  double omega_max = 220 * 0.10471975511965977;  ///< rad/s
  double wob_limiter_gain = 1.0;       ///< g of the incremental limiter; ≈ h/τ when W lags the commands
  bool wob_limiter_as_printed = false; ///< (5.73)–(5.75) applied to the references as printed
  std::string autonomous = "none";     ///< none | rop | wob1 | wob2 (8.1, 8.2)
  double wob_setpoint = 50 * 4.4482216152605;  ///< N, 9.4.2 holds 50 lb
  /// m/s ≥ 0: the speed WOB mode (8.2) reads below the set-point, so that it starts from rest
  /// (control::WobModeParams::start_speed); 0 = the printed law, which stays at rest from rest.
  double wob_start_speed = 0.0;
};


/// What the chain measures each sample (SI).
struct SupervisionMeasurements {
  double hook_position = 0, hook_speed = 0, wob = 0, rotary_speed = 0, rock_stiffness = 0;
};
/// What it commands. The channels it owns: hook_speed_reference, rotary_speed_reference, on_bottom.
struct SupervisionCommands {
  double hook_speed_reference = 0, hook_speed_rate = 0;
  double rotary_speed_reference = 0, rotary_speed_rate = 0;
  bool on_bottom = false;
};
/// The scenario channels the chain reads (operator inputs), by name; absent ones take defaults.
struct OperatorInputs {
  double joystick = 0;            ///< RJS ∈ [−1, 1]
  double dead_man = 1;            ///< 1 = pressed
  double override_button = 0;     ///< 1 = held
  double position_reference = 0;  ///< m (TPC)
  double rop_reference = 0;       ///< m/s (DVC)
  double rpm_reference = 0;       ///< rad/s (DVC, RVC, BRVC)
  bool emergency_stop = false;    ///< an emergency stop is in force (6.4): the modes go to idle
};

/// One transition of one of the chain's machines, for reports: the states by name.
struct TransitionRecord {
  std::string machine;  ///< joystick | travel_stations | operation_modes
  double time_s;
  std::string from, to, cause;
};

/// The chain. `config` must outlive it (its mode list is read as time passes).
class Supervision final {
 public:
  Supervision(const SupervisionConfig& config, const model::RigConfig& rig, double initial_position,
              double sample_time);
  ~Supervision();
  SupervisionCommands Step(double t, const OperatorInputs& op, const SupervisionMeasurements& m);
  /// Every transition of every machine, with its time and cause, machine by machine.
  std::vector<TransitionRecord> Transitions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace derrick::supervisor
