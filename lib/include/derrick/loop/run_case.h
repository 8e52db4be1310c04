#pragma once

#include "derrick/model/torsional_plant.h"
#include "derrick/loop/case_loop.h"
#include "derrick/loop/simulation_setup.h"

namespace derrick::loop {

/// Builds the case's plant (torsional, hoist, drilling, or an identified model of the hoist) from the setup and runs it to the end:
/// the one simulation behind `derrick simulate` and every job that needs its logs (observers,
/// the stick-slip map).
/// Throws DivergenceError when the simulation diverges.
CaseResult RunOneCase(const SimulationSetup& s, const CaseConfig& c);

}  // namespace derrick::loop
