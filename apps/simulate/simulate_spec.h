#pragma once

#include <string>
#include <vector>

#include "derrick/sim/scenario.h"
#include "derrick/sim/simulation_clock.h"
#include "job/job_table.h"
#include "job/rig_spec.h"
#include "simulate/controller_spec.h"
#include "simulate/supervision.h"

namespace derrick::app {


/// One plot of the job: signals against time, in a display unit.
struct PlotRequest {
  std::string file;    ///< base name: writes <file>.png and/or <file>.svg (--plots)
  std::string title;
  std::vector<std::string> signals;
  std::string unit;    ///< display unit of all signals ("" = SI as logged)
  bool overlay_cases = false;  ///< one series per case (e.g. per section count), Fig. 9.6
};

/// Everything `derrick simulate JOB.toml` reads (see SimulateHelp()).
struct SimulateSpec {
  std::string name, description;
  RigSpec rig;
  std::string plant;            ///< "torsional" | "hoist" | "drilling"
  std::vector<int> sections;    ///< lumped sections = n + 1, one case each
  bool ideal_actuators = false;
  model::BitEndOptions bit;
  double initial_hook_position = 0;  ///< m
  double initial_rotary_speed = 0;   ///< rad/s, every lump
  sim::SimulationClock clock;
  double state_bound = 1e12;
  sim::Scenario scenario;
  /// The controllers of each loop: none, the one of [controller.*], or one case each for the
  /// entries of [[compare.*]] (the layout of Tables 9.1–9.3).
  std::vector<ControllerSpec> top_drive, drawworks;
  SupervisionSpec supervision;  ///< [supervisor]: joystick, stations, modes, shaping, WOB limiting
  std::vector<double> shaping_sweep;  ///< [compare] shaping_wn = [...]: one case per ωn (10.6.3)
  double wob_manipulation_p = 0;      ///< [plant] wob_manipulation_p > 0: (5.76)–(5.79) sets the hook speed
  std::vector<PlotRequest> plots;
  bool log_states = false;      ///< also log every state (e.g. the intermediate lumps of Fig. 9.3–9.5)
  double analysis_from = 0;     ///< s, start of the window for the stick-slip statistics
  std::vector<std::string> reference_notes;  ///< [notes] lines, echoed into report.md
};

/// One run of a job: a section count and one controller per loop (null = none).
struct CaseSpec {
  int sections = 2;
  const ControllerSpec* top_drive = nullptr;
  const ControllerSpec* drawworks = nullptr;
  double shaping_wn = 0;     ///< > 0: this case's [supervisor] shaping ωn (the 10.6.3 sweep)
  std::string label;
  std::string file_suffix;  ///< "" for a single case
};

SimulateSpec ReadSimulateSpec(const JobTable& root);
/// Every combination of section count and compared controllers, in job order.
std::vector<CaseSpec> EnumerateCases(const SimulateSpec& spec);
std::string SimulateHelp();

}  // namespace derrick::app
