#pragma once

// The checks the block-oriented fits (nonlinear_fit.h) make on their inputs before they start: the
// records, and the linear blocks a caller gives them. All throw InputError naming what is wrong.

#include <string>
#include <vector>

#include "derrick/identification/oe_model.h"
#include "nonlinear_fit_start.h"

namespace derrick::identification::internal {

/// At least one experiment; u and y pair up with equal lengths above init, every sample finite.
void ValidateData(const Experiments& u, const Experiments& y, int init);

/// θ = [b…, f…] of a given linear block (`what` names it), which must have the spec's orders and
/// finite coefficients.
std::vector<double> OeTheta(const OeModel& model, const OeOrders& orders, const std::string& what);

/// Throws unless the denominator of theta = [b…, f…] is stable (a frozen or refined block must be:
/// the fits never move a given block's poles).
void CheckStable(const OeOrders& o, const std::vector<double>& theta, const std::string& what);

}  // namespace derrick::identification::internal
