#include "support/log_band_axis.h"

#include <algorithm>
#include <cmath>

namespace derrick::app {

LogBandAxis FitLogBandAxis(const std::vector<double>& centre, std::vector<double>& lower, const std::vector<double>& upper) {
  LogBandAxis axis;
  if (centre.empty()) return axis;
  std::vector<double> sorted = centre;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2], low = sorted.front(), high = sorted.back();
  if (low > 0.0 && high > 1e6 * low) {
    axis.range = std::make_pair(low / 3.0, 1e3 * median);
    axis.peak_cut = true;
  } else if (low > 0.0) {
    const double top = upper.empty() ? high : std::max(high, *std::max_element(upper.begin(), upper.end()));
    axis.range = std::make_pair(low / 10.0, 2.0 * top);
  }
  double floor = axis.range ? axis.range->first : INFINITY;
  if (!axis.range) {
    for (size_t k = 0; k < centre.size(); ++k) {
      if (k < lower.size() && lower[k] > 0.0) floor = std::min(floor, lower[k]);
      if (centre[k] > 0.0) floor = std::min(floor, centre[k] / 10.0);
    }
  }
  for (double& v : lower) {
    if (std::isfinite(floor) && std::isfinite(v) && !(v >= floor)) v = floor, axis.lower_clipped = true;
  }
  if (axis.lower_clipped && !axis.range) {
    const double top = upper.empty() ? high : std::max(high, *std::max_element(upper.begin(), upper.end()));
    axis.range = std::make_pair(floor, 2.0 * top);
  }
  return axis;
}

}  // namespace derrick::app
