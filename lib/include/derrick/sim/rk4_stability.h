#pragma once

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>

namespace derrick::sim {

/// The factor classic RK4 multiplies the mode x' = λx by in one step h, at z = λ·h:
/// R(z) = 1 + z + z²/2 + z³/6 + z⁴/24. The mode is integrated stably where |R(z)| ≤ 1: on the
/// negative real axis up to |z| ≈ 2.785, on the imaginary axis up to |z| = 2√2, between the two
/// elsewhere, so a complex pole's limit is not that of a real one of the same size.
inline double Rk4Amplification(std::complex<double> z) {
  return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))));
}

/// The largest step h ≤ h_max at which RK4 integrates the mode λ (Re λ < 0) stably: |R(λh)| ≤ 1
/// for every step up to it. Found on the ray of λ scaled to unit size (the region lies within
/// |z| < 3, so the search works on z and the answer holds for λ = 1e300 too): a scan in 3000 steps
/// for the first unstable z, then bisection between it and the last stable one. h_max when λ = 0;
/// 0 when Re λ ≥ 0 otherwise (conservative on the imaginary axis, part of which RK4 integrates).
inline double Rk4LargestStableStep(std::complex<double> lambda, double h_max) {
  if (lambda == 0.0) return h_max;
  if (!(lambda.real() < 0.0)) return 0.0;
  const double size = std::abs(lambda);
  const std::complex<double> unit = lambda / size;
  // The first crossing of the boundary from 0, so that a step is never reported stable beyond an
  // unstable one nearer the origin.
  const double z_max = std::min(3.0, h_max * size);
  const int scan = 3000;
  double lo = 0.0, hi = z_max;
  bool crossed = false;
  for (int i = 1; i <= scan; ++i) {
    const double z = z_max * i / scan;
    if (Rk4Amplification(unit * z) > 1.0) {
      hi = z;
      crossed = true;
      break;
    }
    lo = z;
  }
  if (!crossed) return h_max;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (Rk4Amplification(unit * mid) <= 1.0 ? lo : hi) = mid;
  }
  return lo / size;
}

/// `step` shown with 3 significant digits, rounded down, so that a step a message suggests is one
/// that integrates (rounding to nearest can round up past the limit).
inline double ShownStepBelow(double step) {
  if (!(step > 0.0) || !std::isfinite(step)) return step;
  const double unit = std::pow(10.0, std::floor(std::log10(step)) - 2.0);
  return std::floor(step / unit) * unit;
}

/// The mode of a linearisation x' = J·x that limits RK4's step most, and that step (≤ h_max).
struct Rk4ModeLimit {
  double largest_step = 0;            ///< s
  std::complex<double> mode = 0.0;    ///< 1/s, the eigenvalue of J it belongs to
};

/// Over the eigenvalues of `jacobian` that decay (Re λ < 0): the smallest Rk4LargestStableStep;
/// an undamped oscillation (|Re λ| ≤ 1e-9·|λ|) limits the step to 2√2/|λ|. Modes that grow
/// (integrators, physically unstable ones) limit nothing: RK4 follows a growing mode as the plant
/// does. h_max when no mode limits it.
Rk4ModeLimit Rk4LimitOfJacobian(const Eigen::MatrixXd& jacobian, double h_max);

/// The central-difference Jacobian of plant.CalcDerivatives at (x, u), column by column with a
/// step relative to each state's size.
template <class Plant>
Eigen::MatrixXd NumericJacobian(const Plant& plant, const typename Plant::State& x, const typename Plant::Input& u) {
  using State = typename Plant::State;
  const Eigen::Index n = x.size();
  Eigen::MatrixXd jacobian(n, n);
  State plus = x, minus = x, f_plus = x, f_minus = x;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(x[j]));
    plus = x;
    minus = x;
    plus[j] += step;
    minus[j] -= step;
    plant.CalcDerivatives(plus, u, f_plus);
    plant.CalcDerivatives(minus, u, f_minus);
    for (Eigen::Index i = 0; i < n; ++i) jacobian(i, j) = (f_plus[i] - f_minus[i]) / (2.0 * step);
  }
  return jacobian;
}

}  // namespace derrick::sim
