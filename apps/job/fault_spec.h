#pragma once

// [faults] and [emergency_stops] of a simulate job: the faults injected into a case and the
// emergency-stop chart of 6.4 they run under (lib/loop/stop_supervision.h).

#include <string>

#include "derrick/loop/simulation_setup.h"
#include "job/job_table.h"

namespace derrick::app {

/// Reads both tables (absent: disabled). `s` is the setup read so far: its rig, plant, initial hook
/// position and operator chain give the defaults (the brake's capacity, the thresholds, the stops).
loop::FaultSchedule ReadFaultSchedule(const JobTable& root, const loop::SimulationSetup& s);
std::string FaultsHelp();

}  // namespace derrick::app
