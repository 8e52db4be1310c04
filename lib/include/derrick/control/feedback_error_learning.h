#pragma once

#include <array>
#include <concepts>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "derrick/control/loop_input.h"
#include "derrick/control/mlp.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// The loop signals that can be fed to the network, in the order given by FelOptions::inputs.
enum class FelSignal {
  kError,          ///< e = r − y (the thesis's first input)
  kReference,      ///< r (the thesis's second input)
  kReferenceRate,  ///< ṙ of the shaped reference
  kMeasurement,    ///< y
};

struct FelOptions {
  /// Network inputs, in order. The thesis (5.1.4): "in addition to the error term, the reference
  /// input is processed in the ANN". At most kMaxInputs entries.
  std::vector<FelSignal> inputs = {FelSignal::kError, FelSignal::kReference};
  /// |u_fb + u_nn| ≤ u_max. The base controller clamps its own output; this clamps the sum.
  double u_max = std::numeric_limits<double>::infinity();
  /// false freezes the network (it still contributes u_nn); for evaluating a trained controller.
  bool learn = true;
  static constexpr int kMaxInputs = 8;
};

/// Feedback-error learning (5.1.4, Fig. 5.8): u = u_fb + u_nn, where u_fb is the output of any base
/// speed-loop controller and u_nn that of an MLP trained online by (5.38)–(5.40) with the feedback
/// output as its error signal, e = u_fb.
///
/// Why u_fb is the learning signal: whatever torque the feedback loop still has to supply is, by
/// definition, what the feedforward network failed to predict. Training on it drives u_nn toward
/// the inverse-model command and u_fb toward zero, so the feedback controller is left with the
/// unpredictable part (disturbances, noise). Because u_fb is in torque units, the rule needs no
/// knowledge of the sign of the plant gain (the drawworks' is negative (5.31)): the base controller
/// already carries it.
///
/// FEL1 is FeedbackErrorLearning<Pid, T> and FEL2 FeedbackErrorLearning<Adrc, T> (Appendix B tunes
/// the base gains P, D, N of each); any type modelling LoopController works, e.g.
///
///   FeedbackErrorLearning<MyPid<double>, double> fel1(MyPid<double>(gains, h), MlpOptions{}, FelOptions{});
///   const double u = fel1.Update(LoopInput<double>{r, y, r_dot, torque});
///
/// The network's defaults are the thesis's (8 sigmoid neurons, η = 0.5, α = 1e-4, inputs e and r).
/// MlpOptions::inputs is overwritten with FelOptions::inputs.size(). Set MlpOptions::input_scale
/// and output_scale to the loop's magnitudes (e.g. the speed range and the torque range): the
/// thesis's η = 0.5 is for a normalised network at T = 1e-5 s, and an unscaled torque of 1e5 N·m
/// as the learning signal would make the first step of (5.38) explode.
///
/// Saturation: while the clamped sum is at ±u_max and u_fb pushes further out, the network does
/// not learn (conditional learning, like conditional integration), so it cannot wind up.
/// Update() does not allocate.
template <class Base, typename T>
  requires LoopController<Base, T>
class FeedbackErrorLearning final {
 public:
  FeedbackErrorLearning(Base base, MlpOptions mlp, FelOptions options)
      : base_(std::move(base)), net_(WithInputs(std::move(mlp), options)), o_(std::move(options)) {
    if (!(o_.u_max > 0.0)) throw InputError("FEL: u_max must be > 0");
  }

  /// One sample: returns the held command u = clamp(u_fb + u_nn, ±u_max).
  T Update(const LoopInput<T>& in) {
    const T u_fb = T(base_.Update(in));
    std::array<T, FelOptions::kMaxInputs> x;
    const int n = static_cast<int>(o_.inputs.size());
    for (int i = 0; i < n; ++i) x[i] = Signal(o_.inputs[i], in);
    const T u_nn = net_.Evaluate(std::span<const T>(x.data(), n));
    const T sum = u_fb + u_nn;
    const double push = ValueOf(u_fb);
    const bool saturating = (ValueOf(sum) > o_.u_max && push > 0.0) || (ValueOf(sum) < -o_.u_max && push < 0.0);
    if (o_.learn && !saturating) net_.Train(u_fb);
    feedback_ = u_fb;
    learned_ = u_nn;
    return Clamp(sum, T(-o_.u_max), T(o_.u_max));
  }

  /// Resets the base controller and the network (back to its seeded initial weights).
  void Reset() {
    base_.Reset();
    net_.Reset();
    feedback_ = learned_ = T(0.0);
  }

  /// u_fb and u_nn of the last Update().
  const T& feedback() const { return feedback_; }
  const T& learned() const { return learned_; }

  Base& base() { return base_; }
  const Base& base() const { return base_; }
  Mlp<T>& network() { return net_; }
  const Mlp<T>& network() const { return net_; }
  const FelOptions& options() const { return o_; }

 private:
  static MlpOptions WithInputs(MlpOptions m, const FelOptions& o) {
    const int n = static_cast<int>(o.inputs.size());
    if (n < 1 || n > FelOptions::kMaxInputs) {
      throw InputError("FEL: between 1 and " + std::to_string(FelOptions::kMaxInputs) + " network inputs, got " +
                       std::to_string(n));
    }
    m.inputs = n;
    return m;
  }
  static T Signal(FelSignal s, const LoopInput<T>& in) {
    switch (s) {
      case FelSignal::kError: return in.reference - in.measurement;
      case FelSignal::kReference: return in.reference;
      case FelSignal::kReferenceRate: return in.reference_rate;
      case FelSignal::kMeasurement: return in.measurement;
    }
    return T(0.0);
  }

  Base base_;
  Mlp<T> net_;
  FelOptions o_;
  T feedback_ = T(0.0);
  T learned_ = T(0.0);
};

}  // namespace derrick::control
