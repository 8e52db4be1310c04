#pragma once

#include <string>
#include <vector>

#include "derrick/sim/scenario.h"
#include "derrick/sim/simulation_clock.h"
#include "job/job_table.h"
#include "job/resource_estimate.h"
#include "job/rig_spec.h"
#include "derrick/loop/simulation_setup.h"
#include "job/controller_spec.h"
#include "job/supervision_spec.h"

namespace derrick::app {


/// The figures of every case's ISE that a job of two or more cases draws beside its [[output.plot]]
/// requests (simulate_figures.h, CaseMeasureFigures); ReadSimulateSpec refuses a request that would
/// make the same file.
inline constexpr const char* kHookIseByCaseFile = "ise_by_case_hook";
inline constexpr const char* kTopDriveIseByCaseFile = "ise_by_case_top_drive";

/// One plot of the job: signals against time, in a display unit.
struct PlotRequest {
  std::string file;    ///< base name: writes <file>.png and/or <file>.svg (--plots)
  std::string title;
  std::vector<std::string> signals;
  std::string unit;    ///< display unit of all signals ("" = SI as logged)
  bool overlay_cases = false;  ///< one series per case (e.g. per section count), Fig. 9.6
};

/// Everything `derrick simulate JOB.toml` reads (see SimulateHelp()): the closed-loop setup the
/// library runs (lib/loop/simulation_setup.h), the controllers of its cases and the job's outputs.
struct SimulateSpec : loop::SimulationSetup {
  std::string name, description;
  std::vector<int> sections;    ///< lumped sections = n + 1, one case each
  /// The controllers of each loop: none, the one of [controller.*], or one case each for the
  /// entries of [[compare.*]] (the layout of Tables 9.1–9.3).
  std::vector<ControllerSpec> top_drive, drawworks;
  std::vector<double> shaping_sweep;  ///< [compare] shaping_wn = [...]: one case per ωn (10.6.3)
  std::vector<PlotRequest> plots;
  std::vector<std::string> reference_notes;  ///< [notes] lines, echoed into report.md
};

/// One run of a job: a section count and one controller per loop (null = none).
using CaseSpec = loop::CaseConfig;

SimulateSpec ReadSimulateSpec(const JobTable& root);
/// The job's steps and logged memory, checked against the limits before anything runs.
ResourceEstimate EstimateSimulateResources(const SimulateSpec& spec, const std::vector<CaseSpec>& cases,
                                           const JobTable& root);

/// Every combination of section count and compared controllers, in job order.
std::vector<CaseSpec> EnumerateCases(const SimulateSpec& spec);

}  // namespace derrick::app
