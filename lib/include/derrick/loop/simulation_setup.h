#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "derrick/loop/controller_config.h"
#include "derrick/loop/fault_schedule.h"
#include "derrick/model/rig_config.h"
#include "derrick/model/sampled_speed_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/scenario.h"
#include "derrick/sim/simulation_clock.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

/// Everything a closed-loop simulation of one of derrick's plants needs besides its controllers,
/// as plain data: the rig and plant, the initial state, the clock, the scenario's channels and the
/// operator chain. A simulate job is read into one (apps/job/simulate_spec.h adds the job's
/// outputs); RunCase() runs one case of it.
struct SimulationSetup {
  model::RigConfig rig;
  std::string plant = "torsional";  ///< "torsional" | "hoist" | "drilling" | "identified"
  /// plant = "identified": the model's continuous transfer function (model::LinearSpeedPlant),
  /// highest power first, and what it is called in messages.
  std::vector<double> identified_numerator, identified_denominator;
  std::string identified_name;
  /// plant = "identified" with a discrete-time nonlinear model instead (model::SampledSpeedPlant:
  /// NARX, nonlinear state space, HW, WH): each call starts the model from rest (one per case), and
  /// its sample time in s. Empty: the transfer function above.
  std::function<std::unique_ptr<model::SampledModel<double>>()> identified_sampled;
  double identified_sample_time = 0;
  bool ideal_actuators = false;
  model::BitEndOptions bit;
  double initial_hook_position = 0;  ///< m
  double initial_rotary_speed = 0;   ///< rad/s, every lump
  sim::SimulationClock clock;
  double state_bound = 1e12;         ///< a state above this is divergence
  sim::Scenario scenario;
  supervisor::SupervisionConfig supervision;  ///< the operator chain (disabled unless enabled)
  FaultSchedule faults;              ///< injected faults and the emergency stops (disabled unless enabled)
  double wob_manipulation_p = 0;     ///< > 0: (5.76)–(5.79) sets the hook speed (torsional plant)
  bool log_states = false;           ///< also log every state not already a plant signal
  double analysis_from = 0;          ///< s, start of the window for the stick-slip statistics
};

/// One run of a setup: a section count and one controller per loop (null = none).
struct CaseConfig {
  int sections = 2;
  const ControllerConfig* top_drive = nullptr;
  const ControllerConfig* drawworks = nullptr;
  double shaping_wn = 0;     ///< > 0: this case's operator-chain shaping ωn (the 10.6.3 sweep)
  std::string label;
  std::string file_suffix;  ///< "" for a single case
};

}  // namespace derrick::loop
