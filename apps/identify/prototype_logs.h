#pragma once

#include <cstdint>

#include "derrick/io/dataset.h"

namespace derrick::app {

/// The two identification experiments of thesis 10.4.2, run on derrick's prototype model (the
/// laboratory hoist of 10.2–10.3 with a 100 kg load) instead of the laboratory rig, with the
/// logging chain's noise and quantisation. The result is labelled as simulated in its `source`.
///   case 1: closed loop: the Table 10.3 CPID follows a multisine hook-speed reference over
///           0.05–0.5 Hz (Schroeder phases);
///   case 2: open loop: the motor torque is the holding torque plus a multisine over the same band.
/// Logged channels: motor_torque_reference [N.m] (the input of (10.5)–(10.6)), motor_torque_command
/// [N.m] (the command the drive got: in case 2 the holding torque at the hook's position plus the
/// multisine, the input of a physical model of the hoist) and hook_speed [m/s].
inline constexpr const char* kPrototypeLogInput = "motor_torque_reference";
inline constexpr const char* kPrototypeLogCommand = "motor_torque_command";
inline constexpr const char* kPrototypeLogOutput = "hook_speed";

struct PrototypeLogSpec {
  int experiment_case = 1;      ///< 1 or 2
  double duration = 100.0;      ///< s, five periods of the multisine
  double log_interval = 0.02;   ///< s, the logged sample time
  double load_mass = 100.0;     ///< kg on the hook (the thesis's 100 kg)
  double speed_peak = 0.04;     ///< m/s, case 1's reference peak (about 8 ft/min)
  double torque_peak = 6e-4;    ///< N.m, case 2's excitation peak around the holding torque (±0.1 m/s)
  double speed_noise = 2e-4;    ///< m/s, standard deviation of the speed sensor's noise
  double speed_resolution = 1e-4;   ///< m/s, its quantisation
  double torque_resolution = 1e-6;  ///< N.m, the logged torque reference's quantisation
  uint32_t seed = 1;
};

/// Throws InputError for a case other than 1 or 2 or a non-positive duration, interval or mass.
io::Dataset GeneratePrototypeLog(const PrototypeLogSpec& spec);

}  // namespace derrick::app
