#pragma once

// The two solvers of WOB/RPM optimisation (drilling_optimizer.h) on the one formulation of
// drilling_formulation.h: Ipopt with exact Hessians (drilling_ipopt.cc), the method, and NLopt's
// SLSQP (drilling_slsqp.cc), the independent cross-check. Each starts from StartingPoint, writes its
// final iterate to x (empty if it produced none), its iterations and its termination in words.

#include <string>
#include <vector>

#include "drilling_formulation.h"

namespace derrick::solvers::drilling {

DrillingStatus RunIpopt(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x,
                        int& iterations, std::string& message);

/// SLSQP reports no infeasibility of its own: the constraints are checked at its answer.
DrillingStatus RunSlsqp(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x,
                        int& iterations, std::string& message);

}  // namespace derrick::solvers::drilling
