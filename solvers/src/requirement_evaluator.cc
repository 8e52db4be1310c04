#include "requirement_evaluator.h"

#include <algorithm>
#include <utility>

namespace derrick::solvers {

double RequirementPoint::penalised() const {
  double sum = 0.0;
  for (double gi : g) sum += gi > 0.0 ? gi * gi : 0.0;
  return objective + kRequirementPenaltyWeight * sum;
}

bool Better(const RequirementPoint& a, const RequirementPoint& b) {
  if (a.ok != b.ok) return a.ok;
  if (a.feasible() != b.feasible()) return a.feasible();
  if (a.feasible()) return a.objective < b.objective;
  if (a.worst != b.worst) return a.worst < b.worst;
  return a.objective < b.objective;
}

RequirementEvaluator::RequirementEvaluator(const RequirementProblem& problem, const RequirementOptions& options)
    : problem_(problem), options_(options), start_(Clock::now()) {
  const int m = problem.response->num_residuals();
  for (int k = 0; k < m; ++k) t_.push_back(k * problem.sample_time);
  const StepRequirements& r = problem.requirements;
  if (std::isfinite(r.rise_time)) requirements_.push_back({Characteristic::kRiseTime, r.rise_time});
  if (std::isfinite(r.settling_time)) requirements_.push_back({Characteristic::kSettlingTime, r.settling_time});
  if (std::isfinite(r.overshoot)) requirements_.push_back({Characteristic::kOvershoot, r.overshoot});
  if (std::isfinite(r.steady_state_error)) {
    requirements_.push_back({Characteristic::kSteadyStateError, r.steady_state_error});
  }
  for (const BoundedParameter& p : problem.parameters) {
    lower_.push_back(p.lower / p.scale);
    upper_.push_back(p.upper / p.scale);
    z0_.push_back(p.initial / p.scale);
  }
}

std::vector<double> RequirementEvaluator::ToParameters(const double* z) const {
  std::vector<double> p(z0_.size());
  for (size_t j = 0; j < p.size(); ++j) {
    const BoundedParameter& tp = problem_.parameters[j];
    p[j] = std::clamp(tp.scale * z[j], tp.lower, tp.upper);
  }
  return p;
}

const RequirementPoint& RequirementEvaluator::At(const double* z) {
  if (last_ && std::equal(last_->z.begin(), last_->z.end(), z)) return *last_;
  std::vector<double> y;
  const bool ok = Simulate(z, y);
  return Record(z, ok ? &y : nullptr);
}

bool RequirementEvaluator::Simulate(const double* z, std::vector<double>& y) {
  y.assign(problem_.response->num_residuals(), 0.0);
  const std::vector<double> p = ToParameters(z);
  ++evaluations_;
  if (!problem_.response->Evaluate(p.data(), y.data())) return false;
  // A model outside ResidualModelOf may break the no-NaN contract; treat it as a failure too.
  return std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); });
}

double RequirementEvaluator::Ise(const std::vector<double>& y) const {
  double ise = 0.0;
  for (size_t k = 0; k < t_.size(); ++k) {
    const double e = reference(k) - y[k];
    ise += problem_.sample_time * e * e;
  }
  return ise;
}

const RequirementPoint& RequirementEvaluator::Record(const double* z, const std::vector<double>* y) {
  RequirementPoint point = Assess(y);
  point.z.assign(z, z + z0_.size());
  if (!best_ || Better(point, *best_)) best_ = point;
  last_ = std::move(point);
  if (options_.on_evaluation) options_.on_evaluation(evaluations_, last_->objective, last_->worst);
  return *last_;
}

// g_i = (value_i − bound_i)/bound_i, with the finite stand-ins of the header for a characteristic
// that is infinite, so that the optimisers see a direction back to feasibility.
RequirementPoint RequirementEvaluator::Assess(const std::vector<double>* y) const {
  RequirementPoint point;
  point.g.assign(requirements_.size(), kRequirementFailedViolation);
  if (!y || !std::all_of(y->begin(), y->end(), [](double v) { return std::isfinite(v); })) return point;
  const double target = problem_.target;
  point.ok = true;
  point.ise = Ise(*y);
  point.objective = point.ise / ise0_;
  point.info = ComputeStepInfo(t_, *y, target, problem_.step_time, problem_.requirements.band);
  const double band = problem_.requirements.band;
  const double duration = t_.back() - problem_.step_time;
  point.worst = 0.0;
  for (size_t i = 0; i < requirements_.size(); ++i) {
    double value = 0.0;
    switch (requirements_[i].characteristic) {
      case Characteristic::kRiseTime:
        value = point.info.rise_time;
        if (!std::isfinite(value)) value = duration * (1.0 + (0.9 - point.info.peak / target) / 0.9);
        break;
      case Characteristic::kSettlingTime:
        value = point.info.settling_time;
        if (!std::isfinite(value)) {
          const double excess = std::abs(y->back() - target) / std::abs(target) - band;
          value = duration * (1.0 + std::max(0.0, excess) / band);
        }
        break;
      case Characteristic::kOvershoot: value = point.info.overshoot; break;
      case Characteristic::kSteadyStateError: value = point.info.steady_state_error; break;
    }
    point.g[i] = (value - requirements_[i].bound) / requirements_[i].bound;
    point.worst = std::max(point.worst, point.g[i]);
  }
  return point;
}

}  // namespace derrick::solvers
