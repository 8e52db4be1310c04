#pragma once

// Contour lines of a field sampled on a rectangular grid (marching squares), as plot series: for
// maps where a quantity of two variables is read at a glance (the ROP over WOB and rotary speed,
// with every limit of the optimiser as its own level line).

#include <string>
#include <vector>

#include "support/plot.h"

namespace derrick::app {

/// z[i][j] is the field at (x[i], y[j]); x and y strictly increasing, at least 2 each. Returns the
/// level line z = level as one series of segments separated by NaN points (gnuplot breaks the line
/// there), labelled `label`; empty x/y where the field does not cross the level. Non-finite z
/// cells are skipped.
PlotSeries ContourLine(const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<std::vector<double>>& z, double level, const std::string& label);

/// About `count` round levels spanning the finite values of z (1, 2 or 5 times a power of ten apart).
std::vector<double> RoundLevels(const std::vector<std::vector<double>>& z, int count);

}  // namespace derrick::app
