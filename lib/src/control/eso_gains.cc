#include "derrick/control/eso_gains.h"

#include <string>

#include "derrick/input_error.h"

namespace derrick::control {
namespace {

double Factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

}  // namespace

double BinomialCoefficient(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  return Factorial(n) / (Factorial(k) * Factorial(n - k));
}

void CheckEsoOrder(int order, const char* who) {
  if (order < 1 || order > kMaxEsoOrder) {
    throw InputError(std::string(who) + ": observer order must be in 1.." + std::to_string(kMaxEsoOrder) + ", got " +
                     std::to_string(order));
  }
}

VectorX<double> EsoAckermannVector(int order, EsoForm form) {
  CheckEsoOrder(order, "EsoAckermannVector");
  // Row k of the observability matrix is C·Φw^k with entries k^j/j!, k = 0…n−1 (predictor) or
  // k = 1…n (current). O = V·diag(1/j!) with the Vandermonde V of those nodes, so O⁻¹·e_n =
  // diag(j!)·c, where c are the coefficients of the Lagrange polynomial that is 1 at the last node
  // and 0 at the others: ℓ(x) = Π_{m ≠ last}(x − m)/(last − m).
  const int first = form == EsoForm::kCurrent ? 1 : 0;
  const int last = first + order - 1;
  VectorX<double> c = VectorX<double>::Zero(order);
  c[0] = 1.0;
  double denominator = 1.0;
  int degree = 0;
  for (int m = first; m < last; ++m) {
    // Multiply the polynomial by (x − m).
    for (int j = degree + 1; j >= 1; --j) c[j] = c[j - 1] - m * c[j];
    c[0] = -m * c[0];
    ++degree;
    denominator *= (last - m);
  }
  VectorX<double> q(order);
  for (int j = 0; j < order; ++j) q[j] = Factorial(j) * c[j] / denominator;
  return q;
}

Eigen::MatrixXd ScaledChainStepMinusIdentity(int order) {
  CheckEsoOrder(order, "ScaledChainStepMinusIdentity");
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(order, order);
  for (int i = 0; i < order; ++i) {
    for (int j = i + 1; j < order; ++j) n(i, j) = 1.0 / Factorial(j - i);
  }
  return n;
}

Eigen::MatrixXd ChainTransition(int order, double sample_time) {
  CheckEsoOrder(order, "ChainTransition");
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(order, order);
  for (int i = 0; i < order; ++i) {
    double p = 1.0;
    for (int j = i; j < order; ++j) {
      phi(i, j) = p / Factorial(j - i);
      p *= sample_time;
    }
  }
  return phi;
}

Eigen::MatrixXd ContinuousEsoErrorMatrix(const VectorX<double>& beta) {
  const int n = static_cast<int>(beta.size());
  CheckEsoOrder(n, "ContinuousEsoErrorMatrix");
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) m(i, i + 1) = 1.0;
  m.col(0) -= beta;
  return m;
}

Eigen::MatrixXd DiscreteEsoErrorMatrix(const VectorX<double>& gains, double sample_time, EsoForm form) {
  const int n = static_cast<int>(gains.size());
  CheckEsoOrder(n, "DiscreteEsoErrorMatrix");
  const Eigen::MatrixXd phi = ChainTransition(n, sample_time);
  Eigen::MatrixXd lc = Eigen::MatrixXd::Zero(n, n);
  lc.col(0) = gains;  // L·C, since C = [1 0 … 0]
  if (form == EsoForm::kCurrent) return (Eigen::MatrixXd::Identity(n, n) - lc) * phi;
  return phi - lc;
}

}  // namespace derrick::control
