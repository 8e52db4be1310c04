#pragma once

#include <string>
#include <vector>

#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/nonlinearity.h"
#include "derrick/identification/oe_model.h"

namespace derrick::identification {

/// A Wiener–Hammerstein model: a linear OE block, a static nonlinearity h, a second linear OE block,
///
///   x1 = B1/F1·u,   v(t) = h(x1(t)),   ŷ = B2/F2·v     (each block from rest, delays included).
///
/// The form models a sensor or actuator with dynamics on both sides of a nonlinearity (a
/// hydraulic valve between a servo and the hoist). The packed parameter vector is
/// θ = [first_params | nonlinearity_params | second_params], each linear block as [b…, f…].
///
/// Its parameters are less unique than a Hammerstein–Wiener model's, beyond the gains that
/// WienerHammersteinGauge removes: the output depends on the two linear blocks through the
/// nonlinearity only, and poles or zeros can move between B1/F1 and B2/F2 with little change in ŷ
/// when h is close to linear over the data (exactly, when h is a unit gain). A fit is judged by its
/// simulated output (fit %), not by its parameters.
struct WienerHammersteinModel {
  OeOrders first_orders;
  Nonlinearity nonlinearity;
  OeOrders second_orders;
  std::vector<double> first_params, nonlinearity_params, second_params;
  double sample_time = 1.0;  ///< s
};

/// Throws InputError (prefixed by `where`) unless orders and parameter sizes agree, every value is
/// finite and sample_time > 0.
void ValidateWienerHammersteinModel(const WienerHammersteinModel& model, const std::string& where);

int NumParameters(const WienerHammersteinModel& model);
std::vector<double> PackParameters(const WienerHammersteinModel& model);
/// The inverse of PackParameters. theta.size() == NumParameters(model), else InternalError (check.h):
/// a θ of another layout is the caller's bug, not bad input.
void UnpackParameters(const std::vector<double>& theta, WienerHammersteinModel& model);

/// Free-run simulation, ŷ(skip) … ŷ(n−1) into y[0 … n−skip−1], with the structure of `structure`
/// and the packed parameters theta (T = double or a Jet). initial_state: nullptr (from rest) or
/// both blocks' injections, [d1 (InitialStateSize(first_orders)) | d2 (… second_orders)].
/// Allocation-free, const and reentrant; an unstable F1 or F2 makes ŷ grow without bound, so
/// callers check finiteness.
template <typename T>
void SimulateWienerHammerstein(const WienerHammersteinModel& structure, const T* theta, const double* u, int n, T* y,
                               int skip = 0, const T* initial_state = nullptr) {
  const T* first = theta;
  const T* h = first + structure.first_orders.num_parameters();
  const T* second = h + structure.nonlinearity.num_parameters();
  const T* second_state = initial_state ? initial_state + InitialStateSize(structure.first_orders) : nullptr;
  OeStreamFilter<T, double> first_block(structure.first_orders, first, initial_state);
  OeStreamFilter<T, T> second_block(structure.second_orders, second, second_state);
  for (int t = 0; t < n; ++t) {
    const T v = structure.nonlinearity.Evaluate(h, first_block.Step(u[t]));
    const T out = second_block.Step(v);
    if (t >= skip) y[t - skip] = out;
  }
}

/// Both blocks' initial-state sizes together.
inline int InitialStateSize(const WienerHammersteinModel& model) {
  return InitialStateSize(model.first_orders) + InitialStateSize(model.second_orders);
}

/// ŷ for the model's own parameters (double), from rest or from an initial state (initial_state.h).
std::vector<double> Simulate(const WienerHammersteinModel& model, const std::vector<double>& u,
                             const std::vector<double>& initial_state = {});

/// The gain freedoms of a Wiener–Hammerstein model and how the fit removes them:
/// - unit_first_gain: B1(1)/F1(1) = 1, whenever the gain k of the first block can be moved through
///   h: into h's input (AbsorbsAffine: h(k·x) is again a pwlinear, sigmoid or poly block), through
///   h by homogeneity into the second block (saturation and dead zone: h(k·x; lo, hi) =
///   k·h(x; lo/k, hi/k), so (B1·k, limits·k, B2/k) is the same model), or straight into the second
///   block (unit gain: only the product of the gains is identifiable). That is: always;
/// - unit_second_gain: B2(1)/F2(1) = 1, when h can also absorb an output scale (AbsorbsAffine).
/// Each eliminates the last b of its block. A frozen linear block is never renormalised. In this
/// gauge a saturation's limits are in units of the first block's output, which has the input's
/// units when the first block's gain is 1.
struct WienerHammersteinGauge {
  bool unit_first_gain = false;
  bool unit_second_gain = false;
};

WienerHammersteinGauge GaugeFor(const WienerHammersteinModel& model, bool linear_fixed = false);
/// The same from the nonlinearity's kind alone.
WienerHammersteinGauge GaugeFor(NonlinearityKind nonlinearity, bool linear_fixed = false);

/// Rewrites `model` into the equivalent model that satisfies `gauge` (the gains move into h, or
/// through it into the second block). Throws InputError when a block to be normalised
/// has a zero or infinite static gain.
void ApplyGauge(const WienerHammersteinGauge& gauge, WienerHammersteinModel& model);

}  // namespace derrick::identification
