#pragma once

// A single-input single-output rational transfer function, continuous (in s) or discrete (in z,
// with a sample time), stored as MATLAB's `tf` stores it: numerator and denominator coefficients,
// highest power first.
//
//   // G(s) = 1 / (s (s + 1) (s + 2)) = 1 / (s³ + 3s² + 2s)
//   const TransferFunction g(Coefficients({1.0}), Coefficients({1.0, 3.0, 2.0, 0.0}));
//   const TransferFunction t = Feedback(g);          // G / (1 + G)
//   std::complex<double> g_at = g.FrequencyResponseAt(1.0);  // G(j·1)
//
// The algebra (product, sum, feedback, inverse) multiplies polynomials and never cancels common
// factors, as MATLAB does without `minreal`: the order of a product is the sum of the orders, and a
// pole-zero cancellation stays in the coefficients, exact where the arithmetic is exact. Frequency
// evaluation is unaffected by such a pair; Poles() and Zeros() list both members of it.
//
// This class is double only. It is the analysis side of derrick::lti (Bode plots, margins, poles).
// Designs that must be differentiated build their coefficients with the templated polynomial
// functions of polynomial.h and discretise them with the templated functions of discretization.h.

#include <complex>
#include <initializer_list>

#include <Eigen/Core>

namespace derrick::lti {

/// Polynomial coefficients from a braced list, highest power first: Coefficients({1.0, 3.0, 2.0})
/// is s² + 3s + 2.
inline Eigen::VectorXd Coefficients(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

class TransferFunction final {
 public:
  /// num(x)/den(x), x = s (sample_time = 0) or x = z (sample_time > 0, seconds).
  /// Leading zeros of the numerator are dropped. Throws InputError if either polynomial is empty or
  /// has a non-finite coefficient, if the leading denominator coefficient is zero (give the
  /// denominator without leading zeros), or if the sample time is negative or not finite.
  TransferFunction(Eigen::VectorXd numerator, Eigen::VectorXd denominator, double sample_time = 0.0);

  /// The static gain k, continuous unless a sample time is given.
  static TransferFunction Gain(double k, double sample_time = 0.0);

  const Eigen::VectorXd& numerator() const { return num_; }
  const Eigen::VectorXd& denominator() const { return den_; }
  double sample_time() const { return sample_time_; }
  bool is_discrete() const { return sample_time_ > 0.0; }
  /// Degree of the denominator: the number of poles.
  int order() const { return static_cast<int>(den_.size()) - 1; }
  /// Degree of the denominator minus degree of the numerator; negative for an improper function.
  int relative_degree() const { return static_cast<int>(den_.size() - num_.size()); }
  bool is_proper() const { return relative_degree() >= 0; }
  /// True for a function with a constant numerator and denominator.
  bool is_static_gain() const { return num_.size() == 1 && den_.size() == 1; }

  /// num(x)/den(x) at a complex x (s for continuous, z for discrete). At a pole this is inf or NaN,
  /// as complex division gives.
  std::complex<double> Evaluate(std::complex<double> x) const;

  /// The frequency response at ω rad/s: G(jω) for continuous, G(e^{jωh}) for discrete.
  std::complex<double> FrequencyResponseAt(double omega) const;

  /// Roots of the denominator and of the numerator (companion-matrix eigenvalues, see PolyRoots).
  Eigen::VectorXcd Poles() const;
  Eigen::VectorXcd Zeros() const;

  /// The steady-state gain: G(0) continuous, G(1) discrete. ±inf if a pole sits there (an
  /// integrator), NaN if a pole and a zero both do.
  double DcGain() const;

  /// 1/G: numerator and denominator swapped. The result may be improper. Throws InputError if the
  /// numerator is identically zero.
  TransferFunction Inverse() const;

  /// The same function with a monic denominator (numerator and denominator divided by its leading
  /// coefficient).
  TransferFunction Normalized() const;

 private:
  Eigen::VectorXd num_;
  Eigen::VectorXd den_;
  double sample_time_;
};

// Binary operations need equal sample times, except that a continuous static gain combines with
// anything (it takes the other operand's sample time). Mixed sample times throw InputError.

/// Series connection a·b.
TransferFunction operator*(const TransferFunction& a, const TransferFunction& b);
/// Parallel connection a + b = (na·db + nb·da)/(da·db).
TransferFunction operator+(const TransferFunction& a, const TransferFunction& b);
TransferFunction operator-(const TransferFunction& a, const TransferFunction& b);
TransferFunction operator-(const TransferFunction& a);

/// The closed loop of `forward` with `feedback` in the return path (MATLAB `feedback`):
/// forward/(1 + forward·feedback) for sign = −1 (negative feedback, the default), and
/// forward/(1 − forward·feedback) for sign = +1. Throws InputError for any other sign.
TransferFunction Feedback(const TransferFunction& forward, const TransferFunction& feedback,
                          int sign = -1);
/// Unity negative feedback: forward/(1 + forward).
TransferFunction Feedback(const TransferFunction& forward);

}  // namespace derrick::lti
