#pragma once

// A single-input single-output state-space system
//
//   continuous:  ẋ = A x + B u,        y = C x + D u
//   discrete:    x[k+1] = A x[k] + B u[k],  y[k] = C x[k] + D u[k]   (sample_time > 0)
//
// and its realisation from a transfer function in controllable canonical form. The struct is
// templated on the scalar so that a design carried out in ceres::Jet (see discretization.h and
// discrete_filter.h) keeps its derivatives; analysis uses StateSpace<double>.

#include <complex>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/lti/transfer_function.h"
#include "derrick/scalar.h"

namespace derrick::lti {

template <typename T>
struct StateSpace {
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> a;
  Eigen::Matrix<T, Eigen::Dynamic, 1> b;
  Eigen::Matrix<T, 1, Eigen::Dynamic> c;
  T d = T(0.0);
  double sample_time = 0.0;  ///< 0 for continuous, seconds for discrete

  int num_states() const { return static_cast<int>(a.rows()); }
  bool is_discrete() const { return sample_time > 0.0; }
};

/// Controllable canonical form of num(x)/den(x) (MATLAB `tf2ss`'s ordering). With the denominator
/// made monic, x^N + a1 x^(N−1) + … + aN, and the numerator padded to N + 1 coefficients
/// b0 x^N + … + bN:
///
///   A = [−a1 −a2 … −aN; I(N−1) 0],  B = [1 0 … 0]ᵀ,  C = [b1 − a1·b0, …, bN − aN·b0],  D = b0.
///
/// A constant function gives a system with no states and D = num/den. Throws InputError if the
/// function is improper (numerator degree above the denominator's) or the leading denominator
/// coefficient is zero.
///
/// The form is exact but poorly conditioned for high orders or widely spread poles; it is meant for
/// the low-order controllers and plants of the thesis (up to about 6 states). For discrete
/// controllers with poles clustered near z = 1, realise the continuous function and discretise the
/// state space (C2dTustin on StateSpace) rather than realising a discretised polynomial.
template <typename T>
StateSpace<T> RealizeControllable(const VectorX<T>& num, const VectorX<T>& den, double sample_time = 0.0) {
  const Eigen::Index n = den.size() - 1;
  if (den.size() == 0 || ValueOf(den(0)) == 0.0) {
    throw InputError("state-space realisation: the leading denominator coefficient is zero or missing");
  }
  if (num.size() > den.size()) {
    std::ostringstream msg;
    msg << "state-space realisation: the transfer function is improper (numerator degree " << num.size() - 1
        << " above denominator degree " << n << ")";
    throw InputError(msg.str());
  }
  const T lead = den(0);
  VectorX<T> b = VectorX<T>::Constant(n + 1, T(0.0));
  b.tail(num.size()) = num / lead;
  StateSpace<T> sys;
  sys.sample_time = sample_time;
  sys.a = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, T(0.0));
  sys.b = Eigen::Matrix<T, Eigen::Dynamic, 1>::Constant(n, T(0.0));
  sys.c = Eigen::Matrix<T, 1, Eigen::Dynamic>::Constant(n, T(0.0));
  sys.d = b(0);
  for (Eigen::Index j = 0; j < n; ++j) {
    const T aj = den(j + 1) / lead;
    sys.a(0, j) = -aj;
    sys.c(j) = b(j + 1) - aj * b(0);
  }
  for (Eigen::Index i = 1; i < n; ++i) sys.a(i, i - 1) = T(1.0);
  if (n > 0) sys.b(0) = T(1.0);
  return sys;
}

/// RealizeControllable for a TransferFunction, keeping its sample time.
StateSpace<double> Realize(const TransferFunction& tf);

/// The transfer function of a state-space system: den = det(xI − A), num = C adj(xI − A) B +
/// D det(xI − A), by the Faddeev–LeVerrier recursion (no eigenvalues, so repeated poles at z = 1 lose
/// nothing). Meant for the low-order systems of this library (up to about 8 states); leading
/// numerator coefficients that are rounding residue (below 1e-12 of their terms) are dropped.
TransferFunction ToTransferFunction(const StateSpace<double>& sys);

/// C (xI − A)⁻¹ B + D at a complex x (s or z), by a linear solve rather than through the
/// characteristic polynomial, so it stays accurate where an expanded polynomial would not (poles
/// clustered near z = 1 evaluated near z = 1).
std::complex<double> Evaluate(const StateSpace<double>& sys, std::complex<double> x);
/// The frequency response at ω rad/s: s = jω, or z = e^{jωh} for a discrete system.
std::complex<double> FrequencyResponseAt(const StateSpace<double>& sys, double omega);

/// y/u at steady state: D + C (I − A)⁻¹ B (discrete) or D − C A⁻¹ B (continuous).
/// Throws InputError when the matrix is singular (an integrator or a pole at z = 1).
double DcGain(const StateSpace<double>& sys);

}  // namespace derrick::lti
