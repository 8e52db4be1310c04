#pragma once

// Gain synthesis for extended state observers (ESO) of any order by the bandwidth (binomial)
// parameterisation of 5.1.2, continuous and discrete. These functions are the one place where the
// gains are made; the ESO of the ADRC (extended_state_observer.h) and the estimators of the drill
// string call them for observers of any order.
//
// The observer model is the integrator chain of (5.12)–(5.13) and (5.25)–(5.26):
//
//   ż1 = z2 + b0·u (input row: see ExtendedStateObserver), ż2 = z3, …, żn = h ≈ 0,   y = z1,
//
// so A is the n×n shift matrix and C = [1 0 … 0]. The error dynamics A − L·C do not depend on
// where the input enters, so the gains depend only on n, the bandwidth ω0 and (discrete) h.
//
// Usage:
//   VectorX<double> beta = control::BinomialEsoGains(3, 48.4);          // (5.16): 3ω0, 3ω0², ω0³
//   VectorX<double> l = control::DiscreteEsoGains(3, 48.4, 1e-4);        // poles at e^(−ω0·h)
//
// The functions are templated on the scalar, so gains in ceres::Jet carry ∂L/∂ω0 for tuning. They
// allocate (they return dynamic vectors): call them when an observer is built, not per sample.

#include <Eigen/Core>

#include "derrick/scalar.h"

namespace derrick::control {

/// Largest observer order that the gain synthesis and ExtendedStateObserver support.
inline constexpr int kMaxEsoOrder = 10;

/// n!/(k!(n−k)!), exact in double for n ≤ kMaxEsoOrder.
double BinomialCoefficient(int n, int k);

/// Throws InputError unless 1 ≤ order ≤ kMaxEsoOrder (`who` names the caller in the message).
void CheckEsoOrder(int order, const char* who);

/// (5.10)–(5.11), (5.16), (5.24), (5.29): the continuous observer gains that place every pole of
/// A − L·C at −ω0, i.e. s^n + β1·s^(n−1) + … + βn = (s + ω0)^n, so βi = C(n, i)·ω0^i, i = 1…n.
/// Entry i − 1 of the result is βi. (5.16) writes C(n, n − i), which is the same number.
template <typename T>
VectorX<T> BinomialEsoGains(int order, const T& omega0) {
  CheckEsoOrder(order, "BinomialEsoGains");
  VectorX<T> beta(order);
  T power = omega0;
  for (int i = 1; i <= order; ++i) {
    beta[i - 1] = T(BinomialCoefficient(order, i)) * power;
    power = power * omega0;
  }
  return beta;
}

/// How a discrete observer uses the sample y[k].
enum class EsoForm {
  /// Current estimator (Franklin–Powell; Miklosovic, Radke & Gao 2006 for the ESO):
  ///   z̄[k] = Φ·ẑ[k−1] + Γ·u[k−1],   ẑ[k] = z̄[k] + L·(y[k] − C·z̄[k]),
  /// so the estimate at k already uses y[k]. Error dynamics e[k] = (I − L·C)·Φ·e[k−1].
  kCurrent,
  /// Predictor: ẑ[k+1] = Φ·ẑ[k] + Γ·u[k] + L·(y[k] − C·ẑ[k]); the estimate lags one sample.
  /// Error dynamics e[k+1] = (Φ − L·C)·e[k].
  kPredictor,
};

/// Coefficients behind the discrete gains, in the time-scaled coordinates wi = h^(i−1)·zi where Φ
/// does not depend on h (Φw = exp(S), entries 1/(j − i)!). By Ackermann's formula
/// Lw = (Φw − z0·I)^n·q with q = O⁻¹·e_n, O the observability matrix of (Φw, C) (predictor) or
/// (Φw, C·Φw) (current). O is a Vandermonde matrix times diag(1/j!), so q follows in closed form
/// from the Lagrange basis polynomial of its last node; no matrix is inverted. Exposed for tests.
VectorX<double> EsoAckermannVector(int order, EsoForm form);

/// The n×n matrix Φw − I = exp(S) − I of the scaled chain (strictly upper triangular, 1/(j − i)!).
Eigen::MatrixXd ScaledChainStepMinusIdentity(int order);

/// Discrete gains that put every eigenvalue of the error dynamics (see EsoForm) at z0, for the
/// zero-order-hold discretisation Φ = e^(A·h) of the chain. Pass `one_minus_pole` = 1 − z0
/// (computed accurately by the caller: for z0 = e^(−ω0·h) it is −expm1(−ω0·h)); the repeated
/// pole is built as ((1 − z0)·I + (Φw − I))^n·q, which keeps full relative accuracy when ω0·h ≪ 1,
/// where expanding (Φw − z0·I)^n in powers of z0 would cancel catastrophically.
template <typename T>
VectorX<T> DiscreteEsoGainsForPole(int order, const T& one_minus_pole, double sample_time, EsoForm form) {
  CheckEsoOrder(order, "DiscreteEsoGainsForPole");
  const VectorX<double> q = EsoAckermannVector(order, form);
  const Eigen::MatrixXd n_step = ScaledChainStepMinusIdentity(order);
  VectorX<T> w(order), next(order);
  for (int i = 0; i < order; ++i) w[i] = T(q[i]);
  for (int pass = 0; pass < order; ++pass) {
    for (int i = 0; i < order; ++i) {
      T acc = one_minus_pole * w[i];
      for (int j = i + 1; j < order; ++j) acc += T(n_step(i, j)) * w[j];
      next[i] = acc;
    }
    w = next;
  }
  // Back from the scaled coordinates: zi = wi / h^(i−1).
  double scale = 1.0;
  for (int i = 0; i < order; ++i, scale *= sample_time) w[i] = w[i] / T(scale);
  return w;
}

/// The discrete counterpart of (5.16): every pole of the error dynamics at z0 = e^(−ω0·h), the
/// image of s = −ω0 under the sampling (matched pole). The thesis states only the continuous
/// observer (5.15), (5.28); this discrete form is derrick's (see ExtendedStateObserver).
template <typename T>
VectorX<T> DiscreteEsoGains(int order, const T& omega0, double sample_time, EsoForm form = EsoForm::kCurrent) {
  using std::expm1;
  const T one_minus_pole = -expm1(T(-omega0 * T(sample_time)));
  return DiscreteEsoGainsForPole(order, one_minus_pole, sample_time, form);
}

/// Φ = e^(A·h) of the n-state chain: Φij = h^(j−i)/(j−i)! for j ≥ i (exact: A is nilpotent).
Eigen::MatrixXd ChainTransition(int order, double sample_time);

/// The continuous error dynamics A − L·C (companion form), for pole checks.
Eigen::MatrixXd ContinuousEsoErrorMatrix(const VectorX<double>& beta);

/// The discrete error dynamics (I − L·C)·Φ (kCurrent) or Φ − L·C (kPredictor) of the ZOH chain.
Eigen::MatrixXd DiscreteEsoErrorMatrix(const VectorX<double>& gains, double sample_time, EsoForm form);

}  // namespace derrick::control
