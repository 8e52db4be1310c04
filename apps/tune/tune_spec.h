#pragma once

#include <string>
#include <vector>

#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/closed_loop_residual.h"
#include "derrick/solvers/step_info.h"
#include "job/controller_spec.h"
#include "job/job_table.h"
#include "job/rig_spec.h"

namespace derrick::app {

// The closed-loop residual of tuning is the solvers' (closed_loop_residual.h); a tune job reads its
// scenarios into it.
using solvers::MakeResponseModel;
using solvers::MakeTuningModel;
using solvers::NumTuningResiduals;
using solvers::ResponseMemo;
using solvers::SimulateTuningResponse;
using solvers::TuningLoopSetup;
using solvers::TuningResponse;
using solvers::TuningScenario;

/// Step-response requirements of [requirements] (5.2, 10.4.3): bounds, and the optimiser that meets them.
struct RequirementSpec {
  bool enabled = false;
  double rise_time = INFINITY, settling_time = INFINITY, overshoot = INFINITY, steady_state_error = INFINITY;
  double band = 0.02;
  double step_time = 0.0;  ///< s, when the reference steps
  std::string algorithm = "cobyla";  ///< cobyla | bobyqa | isres | crs2 | ipopt
  int max_evaluations = 400;
  int seed = 1;
  /// The bounds as the step-response measures take them.
  solvers::StepRequirements Bounds() const {
    solvers::StepRequirements q;
    q.rise_time = rise_time;
    q.settling_time = settling_time;
    q.overshoot = overshoot;
    q.steady_state_error = steady_state_error;
    q.band = band;
    return q;
  }
};

/// A `derrick tune` job, read and checked.
struct TuneSpec {
  std::string name, description;
  TuningLoopSetup setup;
  std::vector<solvers::BoundedParameter> parameters;
  std::string parameter_table;             ///< "" or the thesis table the rows came from
  std::vector<TuningScenario> scenarios;   ///< after the [robust] expansion
  std::vector<std::string> scenario_where; ///< per scenario, its [[scenario]] table's place (and [robust]'s)
  std::vector<double> schedule_pipes;      ///< [schedule]: one gain set per pipe count; empty: one gain set
  double smoothness = 0.0;                 ///< [schedule] weight of the neighbour penalty
  bool compare_linear_solvers = false;     ///< [schedule] also solve with the other solver, for the timing table
  solvers::LeastSquaresOptions options;    ///< derivatives, linear solver, iterations (threads from the CLI)
  int starts = 1;                          ///< [solver] starts: the job's gains, then starts − 1 spread points
  RequirementSpec requirements;
  bool check_on_rig = false;               ///< [plant] identified: check the tuned gains on the [rig] (rig_check.h)
};

TuneSpec ReadTuneSpec(const JobTable& root);
std::string TuneHelp();

}  // namespace derrick::app
