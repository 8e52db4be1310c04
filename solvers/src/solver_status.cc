#include "derrick/solvers/solver_status.h"

#include <sstream>

namespace derrick::solvers {

std::string ToString(SolverStatus status) {
  switch (status) {
    case SolverStatus::kConverged: return "converged";
    case SolverStatus::kIterationLimit: return "iteration limit";
    case SolverStatus::kTimeLimit: return "time limit";
    case SolverStatus::kStalled: return "stalled";
    case SolverStatus::kInfeasible: return "infeasible";
    case SolverStatus::kFailed: return "failed";
  }
  return "failed";
}

std::string SolverOutcome::OneLine() const {
  std::ostringstream os;
  os.precision(4);
  os << ToString(status) << " after " << iterations << (iterations == 1 ? " iteration" : " iterations") << ", cost "
     << final_cost;
  if (!termination.empty()) os << ": " << termination;
  return os.str();
}

}  // namespace derrick::solvers
