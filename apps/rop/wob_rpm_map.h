#pragma once

// The WOB-RPM map of an optimize problem: where the optimum sits among what limits it. The model's
// ROP over the WOB and rotary-speed box as contour lines, every limit of the optimiser as its own
// line (the box is the frame; the top-drive torque and the drawworks power limits as their level
// lines; the stick-slip boundary N = Nmin(W), below which the string stick-slips), the optimum and
// the logged operating point marked.

#include <optional>
#include <string>
#include <utility>

#include "derrick/solvers/drilling_optimizer.h"
#include "support/plot.h"

namespace derrick::app {

/// The map of the problem's first interval at tooth wear `wear`, WOB in klb (in lbf if the box is
/// under 1 klb) and rotary speed in rpm; `logged` the logged (W, N) in SI, if any. Styles are fixed
/// across maps: each limit has its own colour, never a contour's; the optimum is a large black
/// diamond, the logged point a large black circle.
PlotSpec WobRpmMap(const std::string& title, const solvers::DrillingProblem& problem, double wear,
                   std::pair<double, double> optimum, std::optional<std::pair<double, double>> logged);

}  // namespace derrick::app
