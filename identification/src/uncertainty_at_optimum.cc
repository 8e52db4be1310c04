#include "uncertainty_at_optimum.h"

#include "derrick/solvers/jet_cost_function.h"

namespace derrick::identification::internal {

ParameterUncertainty UncertaintyAtOptimum(const std::vector<std::string>& names, const std::vector<double>& z,
                                          const std::vector<const solvers::ResidualModel*>& blocks, int threads) {
  size_t total = 0;
  for (const solvers::ResidualModel* block : blocks) total += static_cast<size_t>(block->num_residuals());
  if (total <= z.size()) return {};
  // Every block's rows written in place: the residuals and the row-major Jacobian stacked block
  // after block (copying a 100 000-sample Jacobian block by block cost more than evaluating it).
  std::vector<double> residuals(total), jacobian(total * z.size());
  size_t row = 0;
  for (const solvers::ResidualModel* block : blocks) {
    const solvers::JetCostFunction cost(*block, std::vector<double>(z.size(), 1.0), 1.0, threads);
    const double* parameters[] = {z.data()};
    double* jacobians[] = {jacobian.data() + row * z.size()};
    if (!cost.Evaluate(parameters, residuals.data() + row, jacobians)) return {};
    row += static_cast<size_t>(block->num_residuals());
  }
  return EstimateUncertainty(names, z, jacobian, residuals);
}

}  // namespace derrick::identification::internal
