#pragma once

#include <array>
#include <string>
#include <vector>

#include "derrick/identification/nonlinearity.h"
#include "derrick/identification/oe_model.h"

namespace derrick::identification {

/// The linear block of a block-oriented model run one sample at a time: the recursion of SimulateOe
/// (oe_model.h), x(t) = −Σ f_i·x(t−i) + Σ b_j·v(t−nk−j+1) + d(t), with the history in fixed
/// ring buffers instead of whole signals, so that a chain of blocks needs no intermediate arrays.
/// T is the output's scalar, U the input's (double for measured data, T inside a model).
///
///   OeStreamFilter<T, double> filter(orders, theta);   // theta = [b…, f…], must outlive the filter
///   for (int t = 0; t < n; ++t) x[t] = filter.Step(u[t]);
///
/// Allocation-free (the buffers live in the object: a few kB for a Jet, so keep it on the stack of
/// one evaluation, not in a shared object: Step mutates it). Orders must satisfy ValidateOeOrders.
template <typename T, typename U>
class OeStreamFilter final {
 public:
  // nk + nb − 1 ≤ 99 past inputs and nf ≤ 50 past outputs are read; powers of two make the ring
  // index a mask.
  static constexpr int kInputHistory = 128, kOutputHistory = 64;

  /// initial_state: the injection d of InitialStateSize(orders) values (oe_model.h), or nullptr
  /// for a start from rest; like theta, it must outlive the filter.
  OeStreamFilter(const OeOrders& orders, const T* theta, const T* initial_state = nullptr)
      : orders_(orders),
        b_(theta),
        f_(theta + orders.nb),
        initial_state_(initial_state),
        initial_size_(initial_state ? InitialStateSize(orders) : 0) {
    in_.fill(U(0.0));
    out_.fill(T(0.0));
  }

  /// x(t) if v(t) were fed now, without feeding it: with nk ≥ 1, x(t) before v(t) is known.
  T Preview(const U& v) const {
    T acc(0.0);
    for (int j = 0; j < orders_.nb; ++j) {
      const int lag = orders_.nk + j;
      acc += b_[j] * (lag == 0 ? v : in_[(t_ - lag) & (kInputHistory - 1)]);
    }
    for (int i = 1; i <= orders_.nf; ++i) acc -= f_[i - 1] * out_[(t_ - i) & (kOutputHistory - 1)];
    if (t_ < initial_size_) acc += initial_state_[t_];
    return acc;
  }

  /// Feeds v(t) and returns x(t).
  T Step(const U& v) {
    const T acc = Preview(v);
    in_[t_ & (kInputHistory - 1)] = v;
    out_[t_ & (kOutputHistory - 1)] = acc;
    ++t_;
    return acc;
  }

 private:
  OeOrders orders_;
  const T* b_;
  const T* f_;
  const T* initial_state_;
  int initial_size_;
  std::array<U, kInputHistory> in_;
  std::array<T, kOutputHistory> out_;
  int t_ = 0;
};

/// The static gain B(1)/F(1) of an OE block θ = [b…, f…] (infinite when F(1) = 0).
double OeStaticGain(const OeOrders& orders, const double* theta);

/// A Hammerstein–Wiener model (MATLAB's idnlhw): an input nonlinearity f, a linear output-error
/// block B/F (orders as in oe_model.h) and an output nonlinearity g,
///
///   v(t) = f(u(t)),   x = B(q)/F(q)·v  (q^−nk delay included, from rest),   ŷ(t) = g(x(t)).
///
/// This is the structure of the thesis's Figure 10.26 (w = f(u), x = (N/D)·w, y = h(x)), fitted
/// there with MATLAB's nlhw for the models SHW1 … SHW12 of Table 10.1 (nonlinearities of 6 … 40
/// units). A Hammerstein model is the case g = unit gain, a Wiener model f = unit gain, a plain OE
/// model both. The packed parameter vector of the simulation is θ = [input_params | oe_params |
/// output_params], with oe_params = [b1 … b_nb, f1 … f_nf].
///
/// Not every θ is identifiable (see HammersteinWienerGauge): f·k with B/k, and x·k into g with B·k,
/// give the same output. FitHammersteinWiener (nonlinear_fit.h) removes these freedoms; compare
/// fitted and reference models after ApplyGauge has put both in the same gauge.
struct HammersteinWienerModel {
  Nonlinearity input, output;  ///< f and g
  OeOrders orders;
  std::vector<double> input_params, oe_params, output_params;
  double sample_time = 1.0;  ///< s
};

/// Throws InputError (prefixed by `where`) unless the orders are valid, each parameter vector has
/// the size its block takes, every value is finite and sample_time > 0.
void ValidateHammersteinWienerModel(const HammersteinWienerModel& model, const std::string& where);

int NumParameters(const HammersteinWienerModel& model);
/// θ = [input_params | oe_params | output_params].
std::vector<double> PackParameters(const HammersteinWienerModel& model);
/// The inverse of PackParameters. theta.size() == NumParameters(model), else InternalError (check.h):
/// a θ of another layout is the caller's bug, not bad input.
void UnpackParameters(const std::vector<double>& theta, HammersteinWienerModel& model);

/// Free-run simulation ŷ = g(B/F·f(u)) for t = 0 … n−1, writing ŷ(skip) … ŷ(n−1) to
/// y[0 … n−skip−1] (skip > 0 drops an initialisation window without storing it). The structure
/// (kinds, breakpoints, orders) comes from `structure`; its parameter vectors are ignored and theta
/// (NumParameters values, packed as above, T = double or a Jet) is used instead. initial_state: the
/// linear block's injection (InitialStateSize values, oe_model.h), nullptr from rest.
/// Allocation-free, const and reentrant. An unstable F makes ŷ grow without bound; callers check
/// finiteness.
template <typename T>
void SimulateHammersteinWiener(const HammersteinWienerModel& structure, const T* theta, const double* u, int n, T* y,
                               int skip = 0, const T* initial_state = nullptr) {
  const int n_input = structure.input.num_parameters();
  const T* f_params = theta;
  const T* oe = theta + n_input;
  const T* g_params = oe + structure.orders.num_parameters();
  OeStreamFilter<T, T> linear(structure.orders, oe, initial_state);
  for (int t = 0; t < n; ++t) {
    const T x = linear.Step(structure.input.Evaluate(f_params, u[t]));
    if (t >= skip) y[t - skip] = structure.output.Evaluate(g_params, x);
  }
}

/// The size of the initial state the simulation takes: the linear block's.
inline int InitialStateSize(const HammersteinWienerModel& model) { return InitialStateSize(model.orders); }

/// ŷ for the model's own parameters (double), from rest or from an initial state (initial_state.h).
std::vector<double> Simulate(const HammersteinWienerModel& model, const std::vector<double>& u,
                             const std::vector<double>& initial_state = {});

/// The equivalent-model freedoms of a Hammerstein–Wiener model and how the fit removes them.
///
/// - unit_linear_gain: B(1)/F(1) = 1. Needed when f or g can absorb a gain (AbsorbsAffine: pwlinear,
///   sigmoid, poly), because then (f, B, g) and (k·f, B/k, g) or (f, k·B, g(·/k)) are the same model.
///   The fit eliminates b_nb = F(1) − Σ_{j<nb} b_j. It is off when neither block can absorb a gain
///   (saturation, dead zone and unit gain have slope 1 built in, so the linear gain is identifiable),
///   and when the linear block is frozen. It cannot represent a linear block with B(1) = 0 (a pure
///   differentiator); such a plant needs a non-absorbing f and g, or a frozen linear block.
/// - unit_input_slope: (f(range_hi) − f(range_lo))/(range_hi − range_lo) = 1, f's mean slope over
///   its data range held at the identity's. Needed when f and g both absorb affine maps, because
///   (k·f, B, g(·/k)) is then the same model for every k ≠ 0. The fit eliminates one of f's
///   parameters (pwlinear: y_N; poly: c_1; sigmoid: l). An f that takes the same value at both ends
///   (an even f on a symmetric range) cannot be written in this gauge.
/// Offsets are not fixed: f + c and g(· − c·B(1)/F(1)) agree only once the linear block has settled
/// after its start from rest, so the data do identify them, if weakly (use init_samples to leave
/// that transient out of the fit when it matters). For a pwlinear g the input scale moves g's
/// breakpoints, which the fit keeps fixed, so there the second freedom is only approximate; fixing
/// it anyway costs nothing and avoids a near-singular Jacobian.
struct HammersteinWienerGauge {
  bool unit_linear_gain = false;
  bool unit_input_slope = false;
};

/// The gauge for this structure; linear_fixed: the linear block will not be estimated. It depends on
/// the kinds only, hence the second form, for building a start before the blocks exist.
HammersteinWienerGauge GaugeFor(const HammersteinWienerModel& model, bool linear_fixed = false);
HammersteinWienerGauge GaugeFor(NonlinearityKind input, NonlinearityKind output, bool linear_fixed = false);

/// Rewrites `model` into an equivalent one (the same ŷ for every u, up to round-off) that satisfies
/// `gauge`: the linear gain moves into g (or f, when g cannot take it), f's mean slope into g.
/// Throws InputError when the gauge cannot be reached (B(1) = 0 or F(1) = 0 with unit_linear_gain;
/// f(range_lo) = f(range_hi) with unit_input_slope).
void ApplyGauge(const HammersteinWienerGauge& gauge, HammersteinWienerModel& model);

}  // namespace derrick::identification
