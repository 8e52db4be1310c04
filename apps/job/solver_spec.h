#pragma once

#include <string>

#include "derrick/solvers/least_squares.h"
#include "job/job_table.h"

namespace derrick::app {

/// Reads the optional `[solver]` table of a job whose fit runs on the least-squares engine (tune,
/// identify, fit-rop): `method` ("bounded_lm", the default, or "ceres_lm") and
/// `optimality_tolerance` (the first-order optimality measure that "converged" requires). Keys it
/// does not set keep the values `options` already holds.
void ReadSolverOptions(const JobTable& root, solvers::LeastSquaresOptions* options);

/// The tune job's `[solver]` table: ReadSolverOptions's keys, the derivative-free `polish` after
/// bounded_lm (with `polish_evaluations`), and `starts`, the number of solves from spread start
/// points (1: the job's gains only).
void ReadTuneSolverOptions(const JobTable& root, solvers::LeastSquaresOptions* options, int* starts);

/// The `--help` lines of the [solver] table; with tune_keys, also polish and starts.
std::string SolverHelp(bool tune_keys = false);

}  // namespace derrick::app
