#pragma once

#include <string>

#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_plant.h"
#include "job/job_table.h"

namespace derrick::app {

/// [rig]: the parameter set and the string options shared by every subcommand.
///   preset = "field" | "prototype"; pipes = 100; convention = "thesis" | "physical";
///   inertia_split = "equal" | "thirds"; [rig.override] any RigParams key = value (SI, or with a unit)
struct RigSpec {
  model::RigParams params;
  double pipes = 100;
  model::StringConvention convention = model::StringConvention::kThesis;
  model::InertiaSplit split = model::InertiaSplit::kEqual;
};

RigSpec ReadRigSpec(const JobTable& root);
std::string ConventionName(model::StringConvention c);
std::string RigHelp();

}  // namespace derrick::app
