#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// Options of the multi-layer perceptron of the FEL controllers (5.1.4). The defaults are the
/// thesis's network: 8 sigmoid hidden neurons, two inputs (the error and the reference), a linear
/// output, η = 0.5 and α = 0.0001 (text around (5.38), with T = 1e-5 s).
struct MlpOptions {
  int inputs = 2;   ///< number of network inputs (the thesis: error e and reference r)
  int hidden = 8;   ///< sigmoid neurons in the one hidden layer (the thesis: 8)
  /// Initial weights and biases are drawn uniformly from [−init_range, init_range] by a
  /// std::mt19937 seeded with `seed`, so two networks built with the same options are identical.
  double init_range = 0.1;
  std::uint32_t seed = 1;
  /// η of (5.38)–(5.39), per update. The thesis's 0.5 is per sample at T = 1e-5 s; see
  /// ScaledLearningRate() for running at another sample time.
  double learning_rate = 0.5;
  /// α of (5.39)–(5.40), the "momentum" (decay rate of the filtered-error term).
  double momentum = 1e-4;
  /// (5.40) as printed adds Z = α·D, where D accumulates −η·(dys/dX)·e (5.39): that is momentum with
  /// the opposite sign to the classical rule ΔX(t) = η·J·e + α·ΔX(t−T). Set this to use Z = −α·D,
  /// the classical rule. With the thesis's α = 1e-4 the two differ by 2α = 0.02 % of each step.
  bool classical_momentum = false;
  /// Inputs are divided by these before the first layer (empty: all 1), so that e.g. a torque or
  /// a speed of any magnitude reaches the sigmoids in their sensitive range.
  std::vector<double> input_scale;
  /// The network's output is output_scale · (linear output), and the learning signal is divided
  /// by output_scale, so η acts on the normalised network whatever the units of u (N·m here).
  double output_scale = 1.0;
};

/// The thesis's learning constants (text of (5.38)–(5.40)).
inline constexpr double kThesisLearningRate = 0.5;
inline constexpr double kThesisMomentum = 1e-4;
inline constexpr double kThesisLearningSampleTime = 1e-5;

/// η for a sample time h that keeps the adaptation rate η/T of the thesis (0.5 per 1e-5 s) per
/// second: η(h) = η_ref·h/T_ref. Why: (5.38) is a per-sample rule, so the same η at a 100× longer
/// sample time would adapt 100× faster in real time. Warning: the per-sample step of a gradient
/// rule is stable only while η·|dys/dX|² stays below about 2, so at long sample times a scaled η
/// can exceed that; check the result rather than trusting the scaling.
inline double ScaledLearningRate(double sample_time, double eta_ref = kThesisLearningRate,
                                 double sample_time_ref = kThesisLearningSampleTime) {
  return eta_ref * sample_time / sample_time_ref;
}

/// One-hidden-layer perceptron with sigmoid hidden units and a linear output, trained online by the
/// extended gradient rule (5.38)–(5.40):
///
///   ys = s_out·(Σj w2j·σ(Σi w1ji·xi/s_in,i + b1j) + b2),  σ(z) = 1/(1 + e^(−z))
///   X(t+T) = X(t) + η·(dys/dX)·e(t) + Z(t)        (5.38)
///   D(t+T) = α·D(t) − η·(dys/dX)·e(t)             (5.39)
///   Z(t)   = α·D(t)                               (5.40)
///
/// X holds every weight and bias; (dys/dX) is taken on the normalised output ys/s_out and e is
/// divided by s_out (MlpOptions::output_scale), so η is dimensionless. In feedback-error learning
/// (FeedbackErrorLearning) e is the output of the feedback controller: the rule moves ys in the
/// direction of the command the feedback loop still has to supply.
///
/// Usage, once per sample:
///   const double x[2] = {error, reference};
///   const double u_nn = mlp.Evaluate(x);   // forward pass; keeps dys/dX for Train()
///   mlp.Train(u_fb);                       // (5.38)–(5.40) with e = u_fb
/// Evaluate() and Train() do not allocate (all buffers are sized at construction) and are not
/// thread-safe on one object. Train() uses the Jacobian of the last Evaluate(); calling it without
/// a preceding Evaluate() trains on a zero Jacobian (no change apart from the momentum term).
/// Output() is a const forward pass that caches nothing.
///
/// Parameter layout of X (num_parameters() = hidden·(inputs + 2) + 1): for each hidden neuron j,
/// its `inputs` input weights, then its bias; then the `hidden` output weights; then the output bias.
template <typename T>
class Mlp final {
 public:
  explicit Mlp(const MlpOptions& options) : o_(options) {
    if (o_.inputs < 1 || o_.hidden < 1) {
      throw InputError("MLP: inputs and hidden must be >= 1, got inputs = " + std::to_string(o_.inputs) +
                       ", hidden = " + std::to_string(o_.hidden));
    }
    if (!o_.input_scale.empty() && static_cast<int>(o_.input_scale.size()) != o_.inputs) {
      throw InputError("MLP: input_scale has " + std::to_string(o_.input_scale.size()) + " entries, expected " +
                       std::to_string(o_.inputs));
    }
    for (double s : o_.input_scale) {
      if (!(s > 0.0) || !std::isfinite(s)) throw InputError("MLP: every input_scale must be finite and > 0");
    }
    if (!(o_.output_scale > 0.0) || !std::isfinite(o_.output_scale)) {
      throw InputError("MLP: output_scale must be finite and > 0");
    }
    if (!(o_.init_range >= 0.0) || !(o_.learning_rate >= 0.0) || !(o_.momentum >= 0.0 && o_.momentum < 1.0)) {
      throw InputError("MLP: need init_range >= 0, learning_rate >= 0 and 0 <= momentum < 1");
    }
    inv_scale_.assign(o_.inputs, 1.0);
    for (int i = 0; i < static_cast<int>(o_.input_scale.size()); ++i) inv_scale_[i] = 1.0 / o_.input_scale[i];
    const int n = num_parameters();
    x_.resize(n);
    d_.resize(n);
    jac_.resize(n);
    Reset();
  }

  int inputs() const { return o_.inputs; }
  int hidden() const { return o_.hidden; }
  int num_parameters() const { return o_.hidden * (o_.inputs + 2) + 1; }
  const MlpOptions& options() const { return o_; }

  /// Back to the seeded initial weights, with D = 0 and a zero Jacobian.
  void Reset() {
    std::mt19937 rng(o_.seed);
    std::uniform_real_distribution<double> u(-o_.init_range, o_.init_range);
    for (int i = 0; i < num_parameters(); ++i) x_[i] = T(o_.init_range > 0.0 ? u(rng) : 0.0);
    d_.setConstant(T(0.0));
    jac_.setConstant(T(0.0));
  }

  /// Forward pass that also stores dys/dX (normalised) for the next Train().
  T Evaluate(std::span<const T> in) {
    CheckSize(in);
    const int ni = o_.inputs, nh = o_.hidden, stride = ni + 1;
    const int out0 = nh * stride;
    T y = x_[out0 + nh];  // output bias
    jac_[out0 + nh] = T(1.0);
    for (int j = 0; j < nh; ++j) {
      const T* w = x_.data() + j * stride;
      T z = w[ni];
      for (int i = 0; i < ni; ++i) z += w[i] * (in[i] * T(inv_scale_[i]));
      const T a = Sigmoid(z);
      const T w2 = x_[out0 + j];
      y += w2 * a;
      jac_[out0 + j] = a;
      // dσ/dz = σ(1 − σ): the back-propagated sensitivity of this neuron's weights.
      const T delta = w2 * a * (T(1.0) - a);
      T* g = jac_.data() + j * stride;
      for (int i = 0; i < ni; ++i) g[i] = delta * (in[i] * T(inv_scale_[i]));
      g[ni] = delta;
    }
    return T(o_.output_scale) * y;
  }
  T Evaluate(std::initializer_list<T> in) { return Evaluate(std::span<const T>(in.begin(), in.size())); }

  /// The same output as Evaluate(), without touching any state.
  T Output(std::span<const T> in) const {
    CheckSize(in);
    const int ni = o_.inputs, nh = o_.hidden, stride = ni + 1;
    const int out0 = nh * stride;
    T y = x_[out0 + nh];
    for (int j = 0; j < nh; ++j) {
      const T* w = x_.data() + j * stride;
      T z = w[ni];
      for (int i = 0; i < ni; ++i) z += w[i] * (in[i] * T(inv_scale_[i]));
      y += x_[out0 + j] * Sigmoid(z);
    }
    return T(o_.output_scale) * y;
  }

  /// (5.38)–(5.40) with the learning signal e (same units as the output).
  void Train(const T& e) {
    const T eta_e = T(o_.learning_rate) * e / T(o_.output_scale);
    const T alpha(o_.momentum);
    const T z_sign(o_.classical_momentum ? -1.0 : 1.0);
    for (int k = 0; k < num_parameters(); ++k) {
      const T step = eta_e * jac_[k];
      const T z = z_sign * alpha * d_[k];  // (5.40), from D(t) before its update
      x_[k] += step + z;                   // (5.38)
      d_[k] = alpha * d_[k] - step;        // (5.39)
    }
  }

  /// X, in the layout documented on the class.
  const VectorX<T>& parameters() const { return x_; }
  /// Replaces X (e.g. a trained network); the size must be num_parameters().
  void set_parameters(const VectorX<T>& x) {
    if (x.size() != x_.size()) {
      throw InputError("MLP: set_parameters got " + std::to_string(x.size()) + " values, expected " +
                       std::to_string(x_.size()));
    }
    x_ = x;
  }
  /// dys/dX of the last Evaluate(), on the normalised output.
  const VectorX<T>& jacobian() const { return jac_; }

 private:
  // Two algebraically equal forms, picked by sign so that exp never overflows: a saturated neuron
  // then has σ' → 0 instead of inf/inf = NaN in a Jet's derivative part.
  static T Sigmoid(const T& z) {
    using std::exp;
    if (ValueOf(z) >= 0.0) return T(1.0) / (T(1.0) + exp(-z));
    const T ez = exp(z);
    return ez / (T(1.0) + ez);
  }
  void CheckSize(std::span<const T> in) const {
    if (static_cast<int>(in.size()) != o_.inputs) {
      throw InputError("MLP: got " + std::to_string(in.size()) + " inputs, expected " + std::to_string(o_.inputs));
    }
  }

  MlpOptions o_;
  std::vector<double> inv_scale_;
  VectorX<T> x_;    // X: weights and biases
  VectorX<T> d_;    // D of (5.39)
  VectorX<T> jac_;  // dys/dX of the last Evaluate()
};

}  // namespace derrick::control
