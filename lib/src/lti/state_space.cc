#include "derrick/lti/state_space.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/LU>

#include "derrick/input_error.h"

namespace derrick::lti {
namespace {

// The resolvent expansion adj(xI − A) = Σ_k M_k x^(n−k) and det(xI − A) = Σ_k c_k x^(n−k) by the
// Faddeev–LeVerrier recursion, M_1 = I, c_0 = 1, c_k = −tr(A M_k)/k, M_(k+1) = A M_k + c_k I. Unlike
// characteristic polynomials from eigenvalues, it involves no root finding, so poles clustered at
// z = 1 (discretised integrators) cost nothing in accuracy. The recursion loses accuracy for large
// or badly scaled A; the systems here have at most a handful of states.
struct Resolvent {
  std::vector<Eigen::MatrixXd> m;  // M_1 … M_n
  Eigen::VectorXd c;               // c_0 … c_n
};

Resolvent FaddeevLeVerrier(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Resolvent r;
  r.c = Eigen::VectorXd::Zero(n + 1);
  r.c(0) = 1.0;
  Eigen::MatrixXd mk = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index k = 1; k <= n; ++k) {
    r.m.push_back(mk);
    const Eigen::MatrixXd am = a * mk;
    r.c(k) = -am.trace() / static_cast<double>(k);
    mk = am + r.c(k) * Eigen::MatrixXd::Identity(n, n);
  }
  return r;
}

}  // namespace

StateSpace<double> Realize(const TransferFunction& tf) {
  return RealizeControllable<double>(tf.numerator(), tf.denominator(), tf.sample_time());
}

TransferFunction ToTransferFunction(const StateSpace<double>& sys) {
  const Eigen::Index n = sys.num_states();
  if (n == 0) return TransferFunction(Coefficients({sys.d}), Coefficients({1.0}), sys.sample_time);
  const Resolvent r = FaddeevLeVerrier(sys.a);
  // num = C adj(xI − A) B + D det(xI − A): coefficient of x^(n−k) is C M_k B + D c_k (M_0 = 0).
  Eigen::VectorXd num(n + 1);
  Eigen::VectorXd scale(n + 1);
  num(0) = sys.d;
  scale(0) = std::abs(sys.d);
  for (Eigen::Index k = 1; k <= n; ++k) {
    const Eigen::MatrixXd& mk = r.m[static_cast<size_t>(k - 1)];
    num(k) = (sys.c * mk * sys.b)(0) + sys.d * r.c(k);
    scale(k) = (sys.c.cwiseAbs() * mk.cwiseAbs() * sys.b.cwiseAbs())(0) + std::abs(sys.d * r.c(k));
  }
  // For a relative degree above 1 the leading C M_k B vanish in exact arithmetic but may come out as
  // rounding residue; left in, each would put a spurious zero near infinity.
  Eigen::Index first = 0;
  while (first + 1 < num.size() && std::abs(num(first)) <= 1e-12 * scale(first)) ++first;
  return TransferFunction(num.tail(num.size() - first), r.c, sys.sample_time);
}

std::complex<double> Evaluate(const StateSpace<double>& sys, std::complex<double> x) {
  if (sys.num_states() == 0) return sys.d;
  const Eigen::Index n = sys.num_states();
  const Eigen::MatrixXcd m = x * Eigen::MatrixXcd::Identity(n, n) - sys.a.cast<std::complex<double>>();
  const Eigen::VectorXcd v = m.partialPivLu().solve(sys.b.cast<std::complex<double>>());
  return sys.d + (sys.c.cast<std::complex<double>>() * v)(0);
}

std::complex<double> FrequencyResponseAt(const StateSpace<double>& sys, double omega) {
  if (sys.is_discrete()) return Evaluate(sys, std::polar(1.0, omega * sys.sample_time));
  return Evaluate(sys, std::complex<double>(0.0, omega));
}

double DcGain(const StateSpace<double>& sys) {
  if (sys.num_states() == 0) return sys.d;
  const Eigen::Index n = sys.num_states();
  const Eigen::MatrixXd m = sys.is_discrete() ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n) - sys.a)
                                              : Eigen::MatrixXd(-sys.a);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
  if (!lu.isInvertible()) {
    throw InputError("state-space DC gain: the system has a pole at s = 0 (z = 1), the gain is unbounded");
  }
  return sys.d + (sys.c * lu.solve(sys.b))(0);
}

}  // namespace derrick::lti
