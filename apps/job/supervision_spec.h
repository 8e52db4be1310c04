#pragma once

// [supervisor] of a job: the operator chain of lib/supervisor/operator_chain.h in front of the speed
// loops, read from the job file.

#include <string>

#include "derrick/supervisor/operator_chain.h"
#include "job/job_table.h"

namespace derrick::app {

using SupervisionSpec = supervisor::SupervisionConfig;

/// Reads [supervisor] (absent: disabled). `prototype` picks the prototype's defaults.
SupervisionSpec ReadSupervisionSpec(const JobTable& root, bool prototype);
std::string SupervisionHelp();

}  // namespace derrick::app
