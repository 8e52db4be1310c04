#pragma once

#include <string>
#include <vector>

#include "derrick/input_error.h"

namespace derrick::identification {

/// Orders of a discrete output-error (transfer-function) model, as MATLAB's oe/tfest name them:
///
///   y(t) = B(q)/F(q)·u(t − nk) + e(t),
///   B(q) = b1 + b2·q⁻¹ + … + b_nb·q^−(nb−1),   F(q) = 1 + f1·q⁻¹ + … + f_nf·q^−nf,
///
/// nb ≥ 1 numerator coefficients, nf ≥ 0 poles, nk ≥ 0 samples of input delay.
struct OeOrders {
  int nb = 2;
  int nf = 2;
  int nk = 1;
  int num_parameters() const { return nb + nf; }
};

/// Throws InputError unless nb ≥ 1, nf ≥ 0, nk ≥ 0 (and each ≤ 50).
void ValidateOeOrders(const OeOrders& orders, const std::string& where);

/// An identified (or given) OE model: parameters θ = [b1 … b_nb, f1 … f_nf], an output offset
/// (y = B/F·u + offset, the operating point of a record that was not detrended) and the sample time.
struct OeModel {
  OeOrders orders;
  std::vector<double> b, f;  ///< sizes nb and nf
  double offset = 0.0;       ///< in y's units
  /// u0, in u's units: the model maps u − u0 (the operating point of an integrating plant, whose
  /// input an offset would turn into a drift; OeFitOptions::known_poles estimates it). Every
  /// simulation of the model subtracts it; the fits without known poles leave it 0.
  double input_offset = 0.0;
  double sample_time = 1.0;  ///< s
  /// θ in the order SimulateOe takes it (the offset is not part of it).
  std::vector<double> Parameters() const;
};

/// The number of values that describe the block's initial state: max(nf, nk + nb − 1).
///
/// A record that does not start at rest has unknown x(t − i) and u(t − nk − j) before t = 0. They
/// enter the recursion x(t) = −Σ f_i·x(t−i) + Σ b_j·u(t−nk−j+1) only at t < max(nf, nk + nb − 1),
/// each as an additive term, so every initial state is exactly an injection d(0 … n_x − 1) added to
/// the first n_x outputs of the recursion from rest, after which the recursion runs free (and the
/// injected values propagate through F as a free response). derrick estimates d (initial_state.h),
/// which needs no state-space realisation and is linear in d.
inline int InitialStateSize(const OeOrders& o) { return o.nf > o.nk + o.nb - 1 ? o.nf : o.nk + o.nb - 1; }

/// The model's initial-state size (its orders').
inline int InitialStateSize(const OeModel& model) { return InitialStateSize(model.orders); }

/// The data pointer of an initial state for the simulations: nullptr when `state` is empty (from
/// rest), else state.data() after checking it has `expected` finite values (InputError naming
/// `where` otherwise).
const double* InitialStateOrRest(const std::vector<double>& state, int expected, const std::string& where);

/// The free-run (simulation) output of the OE model: x(t) = −Σ f_i·x(t−i) + Σ b_j·u(t−nk−j+1)
/// + d(t), for t = 0 … n−1, with x and u zero before t = 0 and d the initial-state injection
/// (InitialStateSize(o) values; nullptr: from rest). U is the input's scalar (double for a linear
/// model, T when the input is itself a function of the parameters, as in Hammerstein models); T is
/// the output's. theta = [b…, f…]; the model's offset is the caller's. No allocation.
template <typename T, typename U>
void SimulateOe(const OeOrders& o, const T* theta, const U* u, int n, T* y, const T* initial_state = nullptr) {
  const T* b = theta;
  const T* f = theta + o.nb;
  const int nx = initial_state ? InitialStateSize(o) : 0;
  for (int t = 0; t < n; ++t) {
    T acc(0.0);
    for (int j = 0; j < o.nb; ++j) {
      const int k = t - o.nk - j;
      if (k >= 0) acc += b[j] * u[k];
    }
    for (int i = 1; i <= o.nf; ++i) {
      if (t - i >= 0) acc -= f[i - 1] * y[t - i];
    }
    if (t < nx) acc += initial_state[t];
    y[t] = acc;
  }
}

}  // namespace derrick::identification
