#pragma once

// Continuous to discrete conversion (MATLAB `c2d`) at a sample time h:
//
//   zero-order hold (ZOH): the exact discretisation of the plant seen through a D/A converter that
//     holds u constant over each sample: Ad = e^{Ah}, Bd = ∫₀ʰ e^{Aτ} dτ · B, both read from
//     exp([A B; 0 0]·h). A pole p maps to e^{ph}; the DC gain is preserved.
//   Tustin (bilinear): s = α (z − 1)/(z + 1) with α = 2/h, or with prewarping at ω0,
//     α = ω0 / tan(ω0 h / 2), so that the discrete frequency response equals the continuous one
//     exactly at ω0. A pole p maps to (α + p)/(α − p); stable maps to stable; the DC gain is preserved.
//
// Use ZOH for plants (what a sampled controller sees) and Tustin for controllers designed in
// continuous time (what the thesis's Simulink "discrete" blocks do). The Tustin functions are
// templated so a controller designed in ceres::Jet keeps its derivatives through discretisation;
// ZOH needs a matrix exponential and is double only.
//
// Misuse: h must be positive and, for prewarping, 0 < ω0 < π/h (the Nyquist frequency); both throw
// InputError otherwise. Discretising an already discrete system throws InputError too.

#include <cmath>
#include <sstream>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/lti/polynomial.h"
#include "derrick/lti/state_space.h"
#include "derrick/lti/transfer_function.h"
#include "derrick/scalar.h"

namespace derrick::lti {

/// The Tustin scale α: 2/h without prewarping (prewarp_frequency = 0), ω0/tan(ω0·h/2) with it.
double TustinScale(double sample_time, double prewarp_frequency = 0.0);

/// Exact ZOH discretisation of a continuous state-space system (matrix exponential of the augmented
/// matrix by Padé scaling and squaring, Eigen's MatrixFunctions).
StateSpace<double> C2dZoh(const StateSpace<double>& sys, double sample_time);

/// ZOH discretisation of a transfer function: realised, discretised, converted back. A pure
/// integrator 1/s becomes h/(z − 1); a first-order lag a/(s + a) becomes (1 − e^{−ah})/(z − e^{−ah}).
TransferFunction C2dZoh(const TransferFunction& g, double sample_time);

/// Tustin discretisation of a transfer function by polynomial substitution (MATLAB
/// `c2d(g, h, 'tustin')`, or with `prewarp` its 'PrewarpFrequency' option).
TransferFunction C2dTustin(const TransferFunction& g, double sample_time, double prewarp_frequency = 0.0);

namespace internal {

// Solves M X = R in place (R becomes X) by Gaussian elimination with partial pivoting on the values,
// for small dense systems in any scalar, so Jets need nothing from Eigen's decompositions.
template <typename T>
void SolveInPlace(Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> m, Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& r) {
  const Eigen::Index n = m.rows();
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index pivot = k;
    for (Eigen::Index i = k + 1; i < n; ++i) {
      if (std::abs(ValueOf(m(i, k))) > std::abs(ValueOf(m(pivot, k)))) pivot = i;
    }
    if (ValueOf(m(pivot, k)) == 0.0) throw InputError("Tustin discretisation: I − A/α is singular (a pole at s = α)");
    m.row(k).swap(m.row(pivot));
    r.row(k).swap(r.row(pivot));
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const T f = m(i, k) / m(k, k);
      m.row(i) -= f * m.row(k);
      r.row(i) -= f * r.row(k);
    }
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    for (Eigen::Index j = k + 1; j < n; ++j) r.row(k) -= m(k, j) * r.row(j);
    r.row(k) /= m(k, k);
  }
}

inline void CheckContinuous(double sample_time_of_input, double sample_time) {
  if (sample_time_of_input > 0.0) throw InputError("c2d: the system is already discrete");
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    std::ostringstream msg;
    msg << "c2d: sample time " << sample_time << " s, expected a positive time";
    throw InputError(msg.str());
  }
}

}  // namespace internal

/// Tustin substitution on coefficient vectors: num(s)/den(s) with s = α (z − 1)/(z + 1), both
/// multiplied by (z + 1)^N, N = max(deg num, deg den), which gives numerator and denominator of
/// degree N in z. Any scalar; α from TustinScale.
template <typename T>
void TustinPolynomials(const VectorX<T>& num, const VectorX<T>& den, double alpha, VectorX<T>* num_z,
                       VectorX<T>* den_z) {
  const int order = static_cast<int>(std::max(num.size(), den.size())) - 1;
  const auto substitute = [&](const VectorX<T>& p) {
    VectorX<T> out = VectorX<T>::Constant(order + 1, T(0.0));
    const int degree = PolyDegree(p);
    VectorX<T> z_minus(2), z_plus(2);
    z_minus << T(1.0), T(-1.0);
    z_plus << T(1.0), T(1.0);
    for (int i = 0; i <= degree; ++i) {
      const int power = degree - i;  // p(i) multiplies s^power
      const VectorX<T> term =
          PolyMultiply(PolyPower(z_minus, power), PolyPower(z_plus, order - power)) * (p(i) * T(std::pow(alpha, power)));
      out += term;
    }
    return out;
  };
  *num_z = substitute(num);
  *den_z = substitute(den);
}

/// Tustin discretisation of a continuous state-space system, in any scalar:
///
///   Ad = (I − A/α)⁻¹ (I + A/α),  Bd = (2/α)·(I − A/α)⁻¹ B,  Cd = C (I − A/α)⁻¹,
///   Dd = D + C (I − A/α)⁻¹ B / α,
///
/// whose transfer function is exactly the continuous one at s = α (z − 1)/(z + 1). It works on the
/// matrices, not on the characteristic polynomial, so poles clustered near z = 1 (integrators and
/// slow corners at a fast sample rate) keep their accuracy.
template <typename T>
StateSpace<T> C2dTustin(const StateSpace<T>& sys, double sample_time, double prewarp_frequency = 0.0) {
  internal::CheckContinuous(sys.sample_time, sample_time);
  const double alpha = TustinScale(sample_time, prewarp_frequency);
  using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = sys.a.rows();
  StateSpace<T> out;
  out.sample_time = sample_time;
  if (n == 0) {
    out.a = Mat(0, 0);
    out.b.resize(0);
    out.c.resize(0);
    out.d = sys.d;
    return out;
  }
  const Mat identity = Mat::Identity(n, n);
  const Mat scaled = sys.a / T(alpha);
  // One solve gives (I − A/α)⁻¹ applied to [I + A/α, B]; Cd needs the inverse from the left, which
  // is the transpose problem.
  Mat rhs(n, n + 1);
  rhs.leftCols(n) = identity + scaled;
  rhs.col(n) = sys.b;
  internal::SolveInPlace<T>(identity - scaled, rhs);
  Mat rhs_t = sys.c.transpose();
  internal::SolveInPlace<T>(Mat((identity - scaled).transpose()), rhs_t);
  out.a = rhs.leftCols(n);
  out.b = rhs.col(n) * T(2.0 / alpha);
  out.c = rhs_t.transpose();
  out.d = sys.d + (sys.c * rhs.col(n))(0) / T(alpha);
  return out;
}

}  // namespace derrick::lti
