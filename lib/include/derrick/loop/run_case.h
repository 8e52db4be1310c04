#pragma once

#include <optional>

#include "derrick/model/torsional_plant.h"
#include "derrick/sim/rk4_stability.h"
#include "derrick/loop/case_loop.h"
#include "derrick/loop/simulation_setup.h"

namespace derrick::loop {

/// Builds the case's plant (torsional, hoist, drilling, or an identified model of the hoist) from the setup and runs it to the end:
/// the one simulation behind `derrick simulate` and every job that needs its logs (observers,
/// the stick-slip map).
/// Throws DivergenceError when the simulation diverges.
CaseResult RunOneCase(const SimulationSetup& s, const CaseConfig& c);

/// Plants with more states than this are not linearised by CasePlantStepLimit (a dense eigenvalue
/// problem of that size takes about a tenth of a second); the string's own fastest mode is
/// checked for any count by the section rule of the simulate job.
inline constexpr int kMostStatesChecked = 400;

/// The mode of the case's rig plant (torsional, hoist, drilling), linearised in motion, that limits
/// RK4 most, and the largest stable step up to the setup's dt: a damping or stiffness that dt
/// cannot integrate (an override of 1e12) makes a run diverge, or run to nonsense below the state
/// bound. nullopt for an identified plant or one of more than kMostStatesChecked states.
std::optional<sim::Rk4ModeLimit> CasePlantStepLimit(const SimulationSetup& s, int sections);

}  // namespace derrick::loop
