#pragma once

// NLopt's return codes in derrick's outcome vocabulary (solver_status.h), for the NLopt backends of
// the requirement tuner and the drilling optimiser.

#include <string>

#include <nlopt.hpp>

#include "derrick/solvers/solver_status.h"

namespace derrick::solvers {

/// NLopt's result in words ("parameter tolerance reached", "evaluation limit reached", ...).
std::string DescribeNloptResult(nlopt::result result);

/// The status of an NLopt run that returned `result`: its own stopping tests (SUCCESS, the objective
/// limit, the f and x tolerances) are kConverged, the evaluation and time limits kIterationLimit and
/// kTimeLimit, round-off kStalled, a forced stop or a failure kFailed. NLopt's methods measure no
/// first-order optimality: kConverged here is their own termination test, which the front doors
/// qualify (a requirement met, a constraint check).
SolverStatus NloptStatus(nlopt::result result);

}  // namespace derrick::solvers
