#include "uncertainty_at_optimum.h"

#include "derrick/solvers/jet_cost_function.h"

namespace derrick::identification::internal {

ParameterUncertainty UncertaintyAtOptimum(const std::vector<std::string>& names, const std::vector<double>& z,
                                          const std::vector<const solvers::ResidualModel*>& blocks, int threads) {
  std::vector<double> jacobian, residuals;
  for (const solvers::ResidualModel* block : blocks) {
    const int m = block->num_residuals();
    std::vector<double> r(m), rows(static_cast<size_t>(m) * z.size());
    const solvers::JetCostFunction cost(*block, std::vector<double>(z.size(), 1.0), 1.0, threads);
    const double* parameters[] = {z.data()};
    double* jacobians[] = {rows.data()};
    if (!cost.Evaluate(parameters, r.data(), jacobians)) return {};
    residuals.insert(residuals.end(), r.begin(), r.end());
    jacobian.insert(jacobian.end(), rows.begin(), rows.end());
  }
  if (residuals.size() <= z.size()) return {};
  return EstimateUncertainty(names, z, jacobian, residuals);
}

}  // namespace derrick::identification::internal
