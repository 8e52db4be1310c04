#pragma once

namespace derrick::solvers {

/// Silences the solvers' own logging (Ceres writes through glog, and warns on stderr before glog
/// is initialised). derrick reports every solver outcome itself (status, termination message in
/// summary.json), so a command-line run calls this once at start-up. Idempotent.
void QuietSolverLogging(const char* program_name);

}  // namespace derrick::solvers
