#include "derrick/metrics/performance.h"

#include <string>

namespace derrick::metrics {

Performance ComputePerformance(const std::vector<double>& t, const std::vector<double>& error,
                               const std::vector<double>& effort, double t_from, double t_to) {
  if (t.size() != error.size() || (!effort.empty() && effort.size() != t.size())) {
    throw InputError("metrics: time, error and effort must have the same number of samples");
  }
  if (t.size() < 2) throw InputError("metrics: at least 2 samples are needed");
  const double h = t[1] - t[0];
  if (!(h > 0)) throw InputError("metrics: time must increase");
  for (size_t k = 1; k < t.size(); ++k) {
    if (std::abs((t[k] - t[k - 1]) - h) > 1e-6 * h) {
      throw InputError("metrics: time is not uniformly spaced at sample " + std::to_string(k));
    }
  }
  PerformanceAccumulator acc;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t_from || t[k] > t_to) continue;
    acc.Add(t[k], error[k], effort.empty() ? 0.0 : effort[k], h);
  }
  return acc.Result();
}

}  // namespace derrick::metrics
