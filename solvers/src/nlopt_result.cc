#include "nlopt_result.h"

namespace derrick::solvers {

std::string DescribeNloptResult(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "objective limit reached";
    case nlopt::FTOL_REACHED: return "objective tolerance reached";
    case nlopt::XTOL_REACHED: return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation limit reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    case nlopt::ROUNDOFF_LIMITED: return "stopped by round-off";
    case nlopt::FORCED_STOP: return "forced stop";
    default: return "failure";
  }
}

SolverStatus NloptStatus(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return SolverStatus::kConverged;
    case nlopt::MAXEVAL_REACHED: return SolverStatus::kIterationLimit;
    case nlopt::MAXTIME_REACHED: return SolverStatus::kTimeLimit;
    case nlopt::ROUNDOFF_LIMITED: return SolverStatus::kStalled;
    default: return SolverStatus::kFailed;
  }
}

}  // namespace derrick::solvers
