#pragma once

#include <string>
#include <vector>

namespace derrick::solvers {

/// One tuned quantity in the layout of the thesis's Appendices B and C (and Table 10.2): a current
/// (initial) value, lower and upper bounds, and a scale.
///
/// The optimiser works on z = p/scale, so the scale is the size of a step that matters for this
/// parameter (Simulink Design Optimization's "Scale"): Appendix B gives Po a scale of 2 around
/// −667795 and Di a scale of 0.01 around −0.0014. Bounds are enforced on p (and so on z); the
/// optimiser never evaluates a point outside them.
struct BoundedParameter {
  std::string name;
  double initial = 0.0;
  double lower = -1e300;
  double upper = 1e300;
  double scale = 1.0;  ///< > 0
};

/// Throws InputError naming the parameter when lower > upper, the initial value lies outside the
/// bounds, the scale is not > 0, or any value is not finite (bounds may be ±1e300 for "none").
void ValidateBoundedParameters(const std::vector<BoundedParameter>& parameters, const std::string& where);

/// The initial values.
std::vector<double> InitialValues(const std::vector<BoundedParameter>& parameters);

}  // namespace derrick::solvers
