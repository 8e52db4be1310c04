#pragma once

#include <functional>
#include <optional>
#include <string>

#include "derrick/model/rig_config.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_plant.h"
#include "job/job_table.h"

namespace derrick::app {

/// [rig]: the parameter set and the string options shared by every subcommand.
///   preset = "field" | "prototype"; pipes = 100; convention = "thesis" | "physical";
///   inertia_split = "equal" | "thirds"; [rig.override] any RigParams key = value (SI, or with a unit)
using RigSpec = model::RigConfig;

RigSpec ReadRigSpec(const JobTable& root);

/// The most drill pipes whose weight the drawworks holds at rest with its maximum motor torque.
double MaxHoldablePipes(const model::RigParams& params);
/// Checks a pipe count read at `key` of `t`: a whole number, 0 up to MaxHoldablePipes (issue 13,
/// item 14: 2.5 and 100 000 pipes were accepted). Returns it.
double ReadPipeCount(const JobTable& t, std::string_view key, double value, const model::RigParams& params);

/// A hook position (m, default 0) within 300 m of the reference: the hook travels inside a derrick
/// of at most about 60 m, and -1e9 ft ran the drum's cable layers (3.4) to nonsense with exit 0.
double ReadHookPosition(const JobTable& t, std::string_view key);
/// Refuses (exit 2) a rig whose actuator (3.1) RK4 cannot integrate stably at the plant step dt
/// (ωn = 1e300 rad/s diverged at the first step, exit 1): at [rig.override] actuator_wn or
/// actuator_zeta where the job sets them, else at `step_key` of `step_table`.
/// The [rig.override] table and the key in it whose preset value alone would make `holds` true of
/// the job's rig (`params`, after the overrides): what a rule the rig breaks is blamed on. nullopt
/// when there are no overrides or no one override is to blame.
std::optional<std::pair<JobTable, std::string>> OverrideToBlame(const JobTable& root, const model::RigParams& params,
                                                                const std::function<bool(const model::RigParams&)>& holds);
void CheckActuatorStep(const JobTable& root, const model::RigParams& p, double dt, const JobTable& step_table,
                       std::string_view step_key);
std::string ConventionName(model::StringConvention c);
std::string RigHelp();

}  // namespace derrick::app
