#pragma once

// The two solvers of WOB/RPM optimisation (drilling_optimizer.h) on the one formulation of
// drilling_formulation.h: Ipopt with exact Hessians (drilling_ipopt.cc), the method, and NLopt's
// SLSQP (drilling_slsqp.cc), the independent cross-check. Each starts from StartingPoint, writes its
// final iterate to x (left empty if it produced none) and returns its outcome in the terms of the top
// of drilling_optimizer.h; final_cost is the caller's to fill in.

#include <vector>

#include "derrick/solvers/solver_status.h"
#include "drilling_formulation.h"

namespace derrick::solvers::drilling {

SolverOutcome RunIpopt(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x);

/// SLSQP reports no infeasibility of its own: the constraints are checked at its answer.
SolverOutcome RunSlsqp(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x);

}  // namespace derrick::solvers::drilling
