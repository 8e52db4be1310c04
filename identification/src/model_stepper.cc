#include "derrick/identification/model_stepper.h"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "derrick/check.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

template <typename T>
std::vector<T> Constants(const std::vector<double>& values) {
  std::vector<T> out;
  out.reserve(values.size());
  for (double v : values) out.push_back(T(v));
  return out;
}

void CheckSampled(const std::string& why) { DERRICK_CHECK(why.empty(), "StartSampled on a model it refuses: " + why); }

// y(t) = Σ θ_i Π φ(t) over the model's own past outputs and the inputs fed so far; the first
// max_lag() outputs are the rest state (0), as SimulateNarx from rest.
template <typename T>
class NarxStepper final : public model::SampledModel<T> {
 public:
  explicit NarxStepper(const NarxModel& m) : m_(m), theta_(Constants<T>(m.theta)) {
    y_.fill(T(0.0));
    u_.fill(T(0.0));
    current_ = Compute();
  }
  T Output() const override { return current_; }
  void Advance(const T& u) override {
    y_[t_ & kMask] = current_;
    u_[t_ & kMask] = u;
    ++t_;
    current_ = Compute();
  }

 private:
  static constexpr int kRing = 64, kMask = kRing - 1;  // > the longest lag (ny ≤ 16, nk + nu − 1 ≤ 31)
  T Compute() const {
    const NarxOrders& o = m_.orders;
    if (t_ < o.max_lag()) return T(0.0);
    T phi[kMaxNarxRegressors];
    FillRegressors(o, 0, [&](int, int s) { return y_[s & kMask]; }, [&](int, int s) { return u_[s & kMask]; }, t_, phi);
    return EvaluateTerms(m_.terms, theta_.data(), phi);
  }
  const NarxModel& m_;
  std::vector<T> theta_;
  std::array<T, kRing> y_, u_;
  T current_;
  int t_ = 0;
};

// ŷ = g(B/F·f(u)); with nk ≥ 1 the linear block's x(t) is known before u(t).
template <typename T>
class HammersteinWienerStepper final : public model::SampledModel<T> {
 public:
  explicit HammersteinWienerStepper(const HammersteinWienerModel& m)
      : m_(m),
        theta_(Constants<T>(PackParameters(m))),
        f_params_(theta_.data()),
        g_params_(theta_.data() + m.input.num_parameters() + m.orders.num_parameters()),
        linear_(m.orders, theta_.data() + m.input.num_parameters()) {
    current_ = Compute();
  }
  T Output() const override { return current_; }
  void Advance(const T& u) override {
    linear_.Step(m_.input.Evaluate(f_params_, u));
    current_ = Compute();
  }

 private:
  T Compute() const { return m_.output.Evaluate(g_params_, linear_.Preview(T(0.0))); }
  const HammersteinWienerModel& m_;
  std::vector<T> theta_;
  const T* f_params_;
  const T* g_params_;
  OeStreamFilter<T, T> linear_;
  T current_;
};

// ŷ = B2/F2·h(B1/F1·u); with nk1 + nk2 ≥ 1 the output is known before u(t) (if nk2 ≥ 1 the
// second block ignores its current input, else nk1 ≥ 1 and the first block's output is known).
template <typename T>
class WienerHammersteinStepper final : public model::SampledModel<T> {
 public:
  explicit WienerHammersteinStepper(const WienerHammersteinModel& m)
      : m_(m),
        theta_(Constants<T>(PackParameters(m))),
        h_params_(theta_.data() + m.first_orders.num_parameters()),
        first_(m.first_orders, theta_.data()),
        second_(m.second_orders, h_params_ + m.nonlinearity.num_parameters()) {
    current_ = Compute();
  }
  T Output() const override { return current_; }
  void Advance(const T& u) override {
    second_.Step(m_.nonlinearity.Evaluate(h_params_, first_.Step(u)));
    current_ = Compute();
  }

 private:
  T Compute() const { return second_.Preview(m_.nonlinearity.Evaluate(h_params_, first_.Preview(T(0.0)))); }
  const WienerHammersteinModel& m_;
  std::vector<T> theta_;
  const T* h_params_;
  OeStreamFilter<T, T> first_;
  OeStreamFilter<T, T> second_;
  T current_;
};

// x(t+1) = Ax + Bu + a + Eζ, ŷ = Cx + c + Fη(x) in normalised coordinates; a state beyond the
// simulator's bound makes every later output NaN, as Simulate's.
template <typename T>
class StateSpaceStepper final : public model::SampledModel<T> {
 public:
  explicit StateSpaceStepper(const NonlinearStateSpaceModel& m) : m_(m), theta_(Constants<T>(m.theta)) {
    for (T& v : z_) v = T(0.0);
    current_ = Compute();
  }
  T Output() const override { return current_; }
  void Advance(const T& u) override {
    const int nx = m_.states;
    z_[nx] = (u - T(m_.u_mean[0])) / T(m_.u_scale[0]);
    T next[kMax];
    StepNonlinearStateSpace(m_, theta_.data(), z_.data(), static_cast<T*>(nullptr), next);
    for (int i = 0; i < nx; ++i) {
      z_[i] = next[i];
      const double value = ValueOf(z_[i]);
      if (!(value < kNonlinearStateSpaceStateBound && value > -kNonlinearStateSpaceStateBound)) diverged_ = true;
    }
    current_ = Compute();
  }

 private:
  static constexpr int kMax = 32;
  T Compute() const {
    if (diverged_) return T(std::numeric_limits<double>::quiet_NaN());
    // The output does not read the input (WhyNotSampledPlant): z's input slot is whatever it holds.
    T y[1], next[kMax];
    StepNonlinearStateSpace(m_, theta_.data(), z_.data(), y, next);
    return y[0];
  }
  const NonlinearStateSpaceModel& m_;
  std::vector<T> theta_;
  std::array<T, kMax> z_;
  T current_;
  bool diverged_ = false;
};

}  // namespace

std::string WhyNotSampledPlant(const NarxModel& model) {
  if (model.orders.inputs != 1 || model.orders.outputs != 1) {
    return "it has " + std::to_string(model.orders.inputs) + " inputs and " + std::to_string(model.orders.outputs) +
           " outputs; the loop's plant maps one torque to one speed";
  }
  if (model.orders.InputDelay(0, 0) == 0) return "its input acts in the same sample (nk = 0): a controller around it would be an algebraic loop";
  return "";
}

std::string WhyNotSampledPlant(const HammersteinWienerModel& model) {
  if (model.orders.nk == 0) return "its input acts in the same sample (nk = 0): a controller around it would be an algebraic loop";
  return "";
}

std::string WhyNotSampledPlant(const WienerHammersteinModel& model) {
  if (model.first_orders.nk + model.second_orders.nk == 0) {
    return "its input acts in the same sample (nk = 0 in both blocks): a controller around it would be an algebraic loop";
  }
  return "";
}

std::string WhyNotSampledPlant(const NonlinearStateSpaceModel& model) {
  if (model.inputs != 1 || model.outputs != 1) {
    return "it has " + std::to_string(model.inputs) + " inputs and " + std::to_string(model.outputs) +
           " outputs; the loop's plant maps one torque to one speed";
  }
  if (model.feedthrough) return "its output depends on the input of the same sample (feedthrough D): a controller around it would be an algebraic loop";
  for (const NarxTerm& term : model.output_terms) {
    for (int q : term) {
      if (q >= model.states) {
        return "its output polynomial depends on the input of the same sample: a controller around it would be an algebraic loop";
      }
    }
  }
  return "";
}

// Every model starts the same way: refused with its reason, or stepped from rest by its stepper.
template <template <typename> class Stepper, typename T, class Model>
std::unique_ptr<model::SampledModel<T>> StartStepper(const Model& model) {
  CheckSampled(WhyNotSampledPlant(model));
  return std::make_unique<Stepper<T>>(model);
}

template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const NarxModel& m) {
  return StartStepper<NarxStepper, T>(m);
}
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const HammersteinWienerModel& m) {
  return StartStepper<HammersteinWienerStepper, T>(m);
}
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const WienerHammersteinModel& m) {
  return StartStepper<WienerHammersteinStepper, T>(m);
}
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const NonlinearStateSpaceModel& m) {
  return StartStepper<StateSpaceStepper, T>(m);
}

#define DERRICK_INSTANTIATE_STEPPERS(T)                                                           \
  template std::unique_ptr<model::SampledModel<T>> StartSampled<T>(const NarxModel&);             \
  template std::unique_ptr<model::SampledModel<T>> StartSampled<T>(const HammersteinWienerModel&); \
  template std::unique_ptr<model::SampledModel<T>> StartSampled<T>(const WienerHammersteinModel&); \
  template std::unique_ptr<model::SampledModel<T>> StartSampled<T>(const NonlinearStateSpaceModel&);
DERRICK_INSTANTIATE_STEPPERS(double)
DERRICK_INSTANTIATE_STEPPERS(solvers::TuningJet)
#undef DERRICK_INSTANTIATE_STEPPERS

}  // namespace derrick::identification
