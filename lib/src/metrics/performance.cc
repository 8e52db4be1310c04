#include "derrick/metrics/performance.h"

#include <cmath>
#include <string>

#include "derrick/io/uniform_step.h"

namespace derrick::metrics {

Performance ComputePerformance(const std::vector<double>& t, const std::vector<double>& error,
                               const std::vector<double>& effort, double t_from, double t_to) {
  if (t.size() != error.size() || (!effort.empty() && effort.size() != t.size())) {
    throw InputError("metrics: time, error and effort must have the same number of samples");
  }
  if (t.size() < 2) throw InputError("metrics: at least 2 samples are needed");
  // The importers' test of a uniform time index, so that a log they give a sample time is one the
  // metrics accept; its mean step is also the rectangle rule's h.
  const io::StepSpacing spacing = io::MeasureStepSpacing(t);
  if (!(spacing.step > 0.0) || !std::isfinite(spacing.step)) throw InputError("metrics: time must increase");
  if (!spacing.uniform()) {
    throw InputError("metrics: time is not uniformly spaced at sample " + std::to_string(spacing.departure));
  }
  const double h = spacing.step;
  PerformanceAccumulator acc;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t_from || t[k] > t_to) continue;
    acc.Add(t[k], error[k], effort.empty() ? 0.0 : effort[k], h);
  }
  return acc.Result();
}

}  // namespace derrick::metrics
