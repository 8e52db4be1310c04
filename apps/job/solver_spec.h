#pragma once

#include <string>

#include "derrick/solvers/least_squares.h"
#include "job/job_table.h"

namespace derrick::app {

/// Reads the optional `[solver]` table of a job whose fit runs on the least-squares engine (tune,
/// identify): `method` ("bounded_lm", the default, or "ceres_lm") and `optimality_tolerance`
/// (the first-order optimality measure that "converged" requires). Keys it does not set keep the
/// values `options` already holds.
void ReadSolverOptions(const JobTable& root, solvers::LeastSquaresOptions* options);

/// The `--help` lines of the [solver] table.
std::string SolverHelp();

}  // namespace derrick::app
