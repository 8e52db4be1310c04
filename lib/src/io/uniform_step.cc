#include "derrick/io/uniform_step.h"

#include <cmath>

namespace derrick::io {

bool StepSpacing::uniform() const { return step > 0.0 && std::isfinite(step) && departure == 0; }

StepSpacing MeasureStepSpacing(std::span<const double> index) {
  StepSpacing s;
  if (index.size() < 2) return s;
  s.step = (index.back() - index.front()) / static_cast<double>(index.size() - 1);
  if (!(s.step > 0.0) || !std::isfinite(s.step)) return s;
  const double tolerance = kUniformStepTolerance * s.step;
  for (std::size_t k = 1; k < index.size(); ++k) {
    // Written as !(… <= …) so that a NaN step departs instead of passing every comparison.
    if (!(std::abs((index[k] - index[k - 1]) - s.step) <= tolerance)) {
      s.departure = k;
      break;
    }
  }
  return s;
}

double UniformStep(std::span<const double> index) {
  const StepSpacing s = MeasureStepSpacing(index);
  return s.uniform() ? s.step : 0.0;
}

}  // namespace derrick::io
