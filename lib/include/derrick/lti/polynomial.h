#pragma once

// Polynomials as coefficient vectors, highest power first, the way MATLAB's `tf`, `conv` and
// `roots` store them: p = [p0 p1 … pN] means p0·x^N + p1·x^(N−1) + … + pN.
//
// The arithmetic (product, sum, power, evaluation) is templated on the scalar so that a controller
// whose design parameters are ceres::Jet (the loop-shaping crossover ωc, for one) can build its
// transfer function and differentiate through the design. Root finding is double only: it is an
// eigenvalue problem, used for analysis (poles, zeros, margins), never inside a residual.

#include <algorithm>
#include <complex>

#include <Eigen/Core>

#include "derrick/scalar.h"

namespace derrick::lti {

/// Degree of p (its length minus one). Leading zeros count: call TrimLeadingZeros first if p may
/// carry them.
template <typename T>
int PolyDegree(const VectorX<T>& p) {
  return static_cast<int>(p.size()) - 1;
}

/// The product a·b (MATLAB `conv`).
template <typename T>
VectorX<T> PolyMultiply(const VectorX<T>& a, const VectorX<T>& b) {
  VectorX<T> c = VectorX<T>::Constant(a.size() + b.size() - 1, T(0.0));
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    for (Eigen::Index j = 0; j < b.size(); ++j) c(i + j) += a(i) * b(j);
  }
  return c;
}

/// The sum a + b, aligned at the constant term (the shorter one is padded at the front).
template <typename T>
VectorX<T> PolySum(const VectorX<T>& a, const VectorX<T>& b) {
  const Eigen::Index n = std::max(a.size(), b.size());
  VectorX<T> c = VectorX<T>::Constant(n, T(0.0));
  c.tail(a.size()) += a;
  c.tail(b.size()) += b;
  return c;
}

/// p^k for k ≥ 0 (p^0 = [1]).
template <typename T>
VectorX<T> PolyPower(const VectorX<T>& p, int k) {
  VectorX<T> r = VectorX<T>::Constant(1, T(1.0));
  for (int i = 0; i < k; ++i) r = PolyMultiply(r, p);
  return r;
}

/// The first-degree polynomial x + a, written [1 a].
template <typename T>
VectorX<T> PolyLinear(const T& a) {
  VectorX<T> p(2);
  p << T(1.0), a;
  return p;
}

/// p(x) by Horner's rule. Works for real and complex arguments, double or Jet coefficients.
template <typename T, typename X>
X PolyEvaluate(const VectorX<T>& p, const X& x) {
  X acc = X(0.0);
  for (Eigen::Index i = 0; i < p.size(); ++i) acc = acc * x + X(p(i));
  return acc;
}

/// p without its leading coefficients whose magnitude is ≤ tol (exact zeros by default), keeping at
/// least one coefficient, so the zero polynomial is [0].
Eigen::VectorXd TrimLeadingZeros(const Eigen::VectorXd& p, double tol = 0.0);

/// The roots of p (MATLAB `roots`): eigenvalues of the companion matrix of p after its leading
/// zeros are trimmed. Trailing zero coefficients give exact zero roots rather than the eigen
/// solver's O(ε) approximations, which keeps integrators exactly at s = 0. The zero polynomial and
/// constants have no roots. Throws InputError if a coefficient is not finite.
///
/// Accuracy: as for any companion-matrix method, a root of multiplicity r is found to about
/// ε^(1/r) relative accuracy.
Eigen::VectorXcd PolyRoots(const Eigen::VectorXd& p);

/// The monic polynomial with the given roots (MATLAB `poly`). Complex roots should come in
/// conjugate pairs; the imaginary parts of the expanded coefficients, rounding errors then, are
/// dropped.
Eigen::VectorXd PolyFromRoots(const Eigen::VectorXcd& roots);

}  // namespace derrick::lti
