#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "derrick/input_error.h"

namespace derrick::identification {

/// One identification experiment: an input record u and the output record y it produced, sampled
/// at the model's sample time, u[t] and y[t] at the same instant t·Ts. Each experiment starts from
/// rest as far as the model is concerned (SimulateOe starts every record with zero state), so
/// records that do not start at rest should be fitted with an initialisation window
/// (OeFitOptions::init_samples) or detrended first.
///
/// Several experiments (the thesis's "first case" and "second case" runs, or one log cut where it
/// was interrupted) are fitted jointly: the regressions stack their rows, the output-error fit adds
/// one residual block per experiment. Never concatenate two records into one: the join would be a
/// step that no model produced.
struct Experiment {
  std::vector<double> u, y;
};

/// Throws InputError (naming `where` and the experiment index) unless there is at least one
/// experiment, u and y have equal lengths of at least `min_samples`, and every value is finite.
inline void ValidateExperiments(const std::vector<Experiment>& experiments, int min_samples, const std::string& where) {
  if (experiments.empty()) throw InputError(where + ": no experiment given");
  for (size_t e = 0; e < experiments.size(); ++e) {
    const Experiment& x = experiments[e];
    const std::string at = where + ", experiment " + std::to_string(e);
    if (x.u.size() != x.y.size()) {
      throw InputError(at + ": u has " + std::to_string(x.u.size()) + " samples and y has " +
                       std::to_string(x.y.size()) + ", expected equal lengths");
    }
    if (static_cast<int>(x.u.size()) < min_samples) {
      throw InputError(at + ": " + std::to_string(x.u.size()) + " samples, expected at least " +
                       std::to_string(min_samples));
    }
    for (size_t t = 0; t < x.u.size(); ++t) {
      if (!std::isfinite(x.u[t]) || !std::isfinite(x.y[t])) {
        throw InputError(at + ", sample " + std::to_string(t) + ": u or y is not finite");
      }
    }
  }
}

}  // namespace derrick::identification
