#pragma once

// The optimiser's view of a block-oriented model's packed θ (nonlinear_fit.h): a scale and bounds
// per entry, built block by block in the order of PackParameters. The scales are the typical
// magnitudes of the parameters at the start: the least-squares engine's unit of a step
// (BoundedParameter::scale) and the size of a multi-start perturbation.

#include <vector>

#include "derrick/identification/nonlinearity.h"
#include "derrick/identification/oe_model.h"

namespace derrick::identification::internal {

struct FullLayout {
  std::vector<double> scales, lower, upper;

  /// A linear block's θ = [b…, f…]: unbounded, b scaled by its size, f by 0.5.
  void AppendLinear(const OeOrders& o, const std::vector<double>& theta);
  /// A nonlinearity's parameters p. A saturation's or dead zone's limit outside the data it sees has
  /// a zero derivative (no sample reaches it), so a limit that strays there is lost for good: their
  /// limits are bounded to the block's range (the signal's quantiles at the start).
  void AppendNonlinear(const Nonlinearity& n, const std::vector<double>& p);
  /// Coefficients without structure (a NARX model's): unbounded, each scaled by its own magnitude
  /// (the largest's 1e-3 where it is zero).
  void AppendPlain(const std::vector<double>& p);

 private:
  void Append(const std::vector<double>& s, const std::vector<double>& lo, const std::vector<double>& hi);
};

}  // namespace derrick::identification::internal
