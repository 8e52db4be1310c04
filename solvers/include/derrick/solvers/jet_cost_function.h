#pragma once

#include <vector>

#include <ceres/cost_function.h>

#include "derrick/solvers/residual_model.h"

namespace derrick::solvers {

/// A Ceres cost function over a ResidualModel with exact derivatives by forward-mode automatic
/// differentiation: the same arithmetic as ceres::DynamicAutoDiffCostFunction<Functor, 4>, which
/// runs ⌈n/4⌉ Jet passes through the functor one after the other. Here the passes run on up to
/// `threads` threads at once, because a closed-loop simulation is sequential in time and one
/// scenario is one residual block: Ceres's own threads parallelise over residual blocks only, so a
/// single-scenario tune would otherwise use one core. (tests/solvers check that the Jacobian equals
/// DynamicAutoDiffCostFunction's.)
///
/// The optimiser's variable is z = p/scale (BoundedParameter), so the cost function maps z → p and
/// scales the Jacobian columns by ∂p/∂z = scale. Residuals are multiplied by √weight.
/// Evaluate returns false (never NaN) when the model does.
class JetCostFunction final : public ceres::CostFunction {
 public:
  /// `model` must outlive this object. scales.size() == model.num_parameters() and weight > 0, else
  /// InternalError (check.h): the least-squares engine validates both before it builds one.
  JetCostFunction(const ResidualModel& model, std::vector<double> scales, double weight, int threads);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  // One Jet pass: the derivatives with respect to parameters [first, first + 4).
  bool EvaluatePass(const double* z, int first, double* residuals, double* jacobian) const;

  const ResidualModel& model_;
  std::vector<double> scales_;
  double sqrt_weight_;
  int threads_;
};

/// The same residual model differentiated by central differences, with the step of Ceres's
/// DynamicNumericDiffCostFunction (1e-6·|z|) and 2n + 1 evaluations per Jacobian, the columns on up
/// to `threads` threads. The selectable fallback for models that are not templated on the scalar,
/// and the baseline the benchmark compares autodiff with. Caller owns the result.
ceres::CostFunction* NewCentralDifferenceCostFunction(const ResidualModel& model, const std::vector<double>& scales,
                                                      double weight, int threads = 1);

}  // namespace derrick::solvers
