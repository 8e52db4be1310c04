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

/// An identified (or given) OE model: parameters θ = [b1 … b_nb, f1 … f_nf] and the sample time.
struct OeModel {
  OeOrders orders;
  std::vector<double> b, f;  ///< sizes nb and nf
  double sample_time = 1.0;  ///< s
  /// θ in the order SimulateOe takes it.
  std::vector<double> Parameters() const;
};

/// The free-run (simulation) output of the OE model: x(t) = −Σ f_i·x(t−i) + Σ b_j·u(t−nk−j+1),
/// from rest (x and u zero before t = 0), for t = 0 … n−1. U is the input's scalar (double for a
/// linear model, T when the input is itself a function of the parameters, as in Hammerstein
/// models); T is the output's. theta = [b…, f…]. No allocation.
template <typename T, typename U>
void SimulateOe(const OeOrders& o, const T* theta, const U* u, int n, T* y) {
  const T* b = theta;
  const T* f = theta + o.nb;
  for (int t = 0; t < n; ++t) {
    T acc(0.0);
    for (int j = 0; j < o.nb; ++j) {
      const int k = t - o.nk - j;
      if (k >= 0) acc += b[j] * u[k];
    }
    for (int i = 1; i <= o.nf; ++i) {
      if (t - i >= 0) acc -= f[i - 1] * y[t - i];
    }
    y[t] = acc;
  }
}

}  // namespace derrick::identification
