#include "derrick/solvers/jet_cost_function.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>

#include "derrick/check.h"

namespace derrick::solvers {

JetCostFunction::JetCostFunction(const ResidualModel& model, std::vector<double> scales, double weight, int threads)
    : model_(model), scales_(std::move(scales)), sqrt_weight_(std::sqrt(weight)), threads_(std::max(1, threads)) {
  // Every caller builds the scales from validated BoundedParameters of the model's own size, and the
  // weights from validated blocks: a mismatch here is a bug, not bad input.
  DERRICK_CHECK(static_cast<int>(scales_.size()) == model.num_parameters(),
                std::to_string(scales_.size()) + " scales for " + std::to_string(model.num_parameters()) +
                    " parameters");
  DERRICK_CHECK(weight > 0.0, "the weight is " + std::to_string(weight));
  set_num_residuals(model.num_residuals());
  mutable_parameter_block_sizes()->push_back(model.num_parameters());
}

bool JetCostFunction::EvaluatePass(const double* z, int first, double* residuals, double* jacobian) const {
  constexpr int kStride = TuningJet::DIMENSION;
  const int n = model_.num_parameters(), m = model_.num_residuals();
  // Per-thread buffers, kept between passes: a pass over 1e5 residuals would otherwise allocate and
  // zero 4 MB each time (about 15 % of a Hammerstein-Wiener fit). Every entry is written below or
  // by the model before it is read.
  thread_local std::vector<TuningJet> p, r;
  p.resize(static_cast<size_t>(n));
  r.resize(static_cast<size_t>(m));
  for (int j = 0; j < n; ++j) {
    p[j] = TuningJet(scales_[j] * z[j]);
    // ∂p/∂z = scale: the seed carries the chain rule into the scaled variable.
    if (j >= first && j < first + kStride) p[j].v[j - first] = scales_[j];
  }
  if (!model_.Evaluate(p.data(), r.data())) return false;
  const int width = std::min(kStride, n - first);
  for (int i = 0; i < m; ++i) {
    if (residuals) residuals[i] = sqrt_weight_ * r[i].a;
    for (int k = 0; k < width; ++k) jacobian[static_cast<size_t>(i) * n + first + k] = sqrt_weight_ * r[i].v[k];
  }
  return true;
}

bool JetCostFunction::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* z = parameters[0];
  const int n = model_.num_parameters(), m = model_.num_residuals();
  if (jacobians == nullptr || jacobians[0] == nullptr) {
    std::vector<double> p(n);
    for (int j = 0; j < n; ++j) p[j] = scales_[j] * z[j];
    if (!model_.Evaluate(p.data(), residuals)) return false;
    for (int i = 0; i < m; ++i) residuals[i] *= sqrt_weight_;
    return true;
  }
  constexpr int kStride = TuningJet::DIMENSION;
  const int passes = (n + kStride - 1) / kStride;
  const int workers = std::min(threads_, passes);
  // Passes are handed out in order; each writes its own Jacobian columns, the first also the residuals.
  std::atomic<int> next{0};
  std::atomic<bool> ok{true};
  auto work = [&] {
    for (int pass = next++; pass < passes && ok; pass = next++) {
      if (!EvaluatePass(z, pass * kStride, pass == 0 ? residuals : nullptr, jacobians[0])) ok = false;
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return ok;
}

namespace {

// ∂r/∂z by central differences, 2n + 1 evaluations, the columns on up to `threads` threads (Ceres's
// DynamicNumericDiffCostFunction evaluates them one after the other). The step is Ceres's default,
// 1e-6·|z_j| (1e-6 at z_j = 0).
class CentralDifferenceCostFunction final : public ceres::CostFunction {
 public:
  CentralDifferenceCostFunction(const ResidualModel& model, std::vector<double> scales, double weight, int threads)
      : model_(model), scales_(std::move(scales)), sqrt_weight_(std::sqrt(weight)), threads_(std::max(1, threads)) {
    set_num_residuals(model.num_residuals());
    mutable_parameter_block_sizes()->push_back(model.num_parameters());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* z = parameters[0];
    const int n = model_.num_parameters(), m = model_.num_residuals();
    if (!At(z, -1, 0.0, residuals)) return false;
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    std::atomic<int> next{0};
    std::atomic<bool> ok{true};
    auto work = [&] {
      std::vector<double> plus(m), minus(m);
      for (int j = next++; j < n && ok; j = next++) {
        const double h = z[j] == 0.0 ? 1e-6 : 1e-6 * std::abs(z[j]);
        if (!At(z, j, h, plus.data()) || !At(z, j, -h, minus.data())) {
          ok = false;
          return;
        }
        for (int i = 0; i < m; ++i) jacobians[0][static_cast<size_t>(i) * n + j] = (plus[i] - minus[i]) / (2.0 * h);
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < std::min(threads_, n); ++w) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    return ok;
  }

 private:
  // √w·r at z with z_j shifted by `step` (j < 0: no shift).
  bool At(const double* z, int j, double step, double* r) const {
    const int n = model_.num_parameters();
    std::vector<double> p(n);
    for (int k = 0; k < n; ++k) p[k] = scales_[k] * (z[k] + (k == j ? step : 0.0));
    if (!model_.Evaluate(p.data(), r)) return false;
    for (int i = 0; i < model_.num_residuals(); ++i) r[i] *= sqrt_weight_;
    return true;
  }

  const ResidualModel& model_;
  std::vector<double> scales_;
  double sqrt_weight_;
  int threads_;
};

}  // namespace

ceres::CostFunction* NewCentralDifferenceCostFunction(const ResidualModel& model, const std::vector<double>& scales,
                                                      double weight, int threads) {
  return new CentralDifferenceCostFunction(model, scales, weight, threads);
}

}  // namespace derrick::solvers
