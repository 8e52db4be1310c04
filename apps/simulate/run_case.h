#pragma once

#include "derrick/model/torsional_plant.h"
#include "simulate/case_runner.h"
#include "simulate/simulate_spec.h"

namespace derrick::app {

/// The string options of one case: the job's rig, `sections` lumps (n = sections − 1 elements).
model::StringOptions StringOptionsFor(const SimulateSpec& s, int sections);

/// Builds the case's plant (torsional, hoist or drilling) from the spec and runs it to the end:
/// the one simulation behind `derrick simulate` and every job that needs its logs (observers).
/// Throws DivergenceError when the simulation diverges.
CaseResult RunOneCase(const SimulateSpec& s, const CaseSpec& c);

}  // namespace derrick::app
