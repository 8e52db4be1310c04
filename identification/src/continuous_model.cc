#include "derrick/identification/continuous_model.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <complex>
#include <string>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>

#include "derrick/identification/denominator.h"
#include "derrick/input_error.h"
#include "derrick/lti/discretization.h"
#include "derrick/lti/polynomial.h"
#include "derrick/lti/state_space.h"

namespace derrick::identification {
namespace {

// Rounding residue, relative to the magnitudes a coefficient is summed from (as lti's
// ToTransferFunction judges it).
constexpr double kResidue = 1e-12;

void ValidateModel(const OeModel& m, const std::string& where) {
  ValidateOeOrders(m.orders, where);
  if (static_cast<int>(m.b.size()) != m.orders.nb || static_cast<int>(m.f.size()) != m.orders.nf) {
    throw InputError(where + ": the model has " + std::to_string(m.b.size()) + " b and " + std::to_string(m.f.size()) +
                     " f coefficients for orders nb = " + std::to_string(m.orders.nb) +
                     ", nf = " + std::to_string(m.orders.nf));
  }
  if (!(m.sample_time > 0.0) || !std::isfinite(m.sample_time)) {
    throw InputError(where + ": sample time " + std::to_string(m.sample_time) + " s, expected a positive time");
  }
}

// Samples of the delay that the ZOH conversion takes into the rational part (see the header).
int AbsorbedSamples(const OeModel& m, Method method) {
  return method == Method::kZoh && m.orders.nk >= 1 && m.orders.nb <= m.orders.nf ? 1 : 0;
}

// q^−delay·B/F in positive powers of z: both polynomials of degree max(nf, nb − 1 + delay).
void PositivePowers(const OeModel& m, int delay, Eigen::VectorXd* num, Eigen::VectorXd* den) {
  const int nb = m.orders.nb, nf = m.orders.nf;
  const int degree = std::max(nf, nb - 1 + delay);
  *num = Eigen::VectorXd::Zero(degree + 1);
  *den = Eigen::VectorXd::Zero(degree + 1);
  for (int j = 0; j < nb; ++j) (*num)(delay + j) = m.b[j];
  (*den)(0) = 1.0;
  for (int i = 0; i < nf; ++i) (*den)(i + 1) = m.f[i];
}

// Σ_i p_i (s + α)^(m−i) (α − s)^i: the substitution z = (α + s)/(α − s) times (α − s)^m. `bound`
// receives the same sum with |p_i| and (s + α)^m, coefficientwise an upper bound of the terms.
Eigen::VectorXd InverseBilinear(const Eigen::VectorXd& p, double alpha, Eigen::VectorXd* bound) {
  const int m = static_cast<int>(p.size()) - 1;
  Eigen::VectorXd plus(2), minus(2);
  plus << 1.0, alpha;
  minus << -1.0, alpha;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(m + 1);
  *bound = Eigen::VectorXd::Zero(m + 1);
  const Eigen::VectorXd all_plus = lti::PolyPower<double>(plus, m);
  for (int i = 0; i <= m; ++i) {
    out += p(i) * lti::PolyMultiply<double>(lti::PolyPower<double>(plus, m - i), lti::PolyPower<double>(minus, i));
    *bound += std::abs(p(i)) * all_plus;
  }
  return out;
}

Eigen::VectorXd TrimResidue(const Eigen::VectorXd& p, const Eigen::VectorXd& bound) {
  Eigen::Index first = 0;
  while (first + 1 < p.size() && std::abs(p(first)) <= kResidue * bound(first)) ++first;
  return p.tail(p.size() - first);
}

lti::TransferFunction TustinToContinuous(const OeModel& m) {
  Eigen::VectorXd num, den, num_bound, den_bound;
  PositivePowers(m, 0, &num, &den);
  const double alpha = 2.0 / m.sample_time;
  Eigen::VectorXd num_s = InverseBilinear(num, alpha, &num_bound);
  const Eigen::VectorXd den_s = InverseBilinear(den, alpha, &den_bound);
  // The s^m coefficient of the denominator is F(−1)·(−1)^m: zero for a pole at z = −1, i.e. s = ∞.
  if (std::abs(den_s(0)) <= kResidue * den_bound(0)) {
    throw InputError("d2c Tustin: the model has a pole at z = -1, which maps to s = infinity");
  }
  num_s = TrimResidue(num_s, num_bound);
  return lti::TransferFunction(num_s / den_s(0), den_s / den_s(0));
}

// A real logarithm of M whose eigenvalue −a (a > 0) is semisimple of even multiplicity 2k on the
// subspace spanned by `negative` (the rest of M's spectrum off the non-positive real axis): on that
// subspace M = −a·I, and ln(a)·I + π·J, J a real complex structure (J² = −I, here blocks
// [0 1; −1 0]), is a real logarithm of it (Culver 1966: a real logarithm exists exactly when each
// negative eigenvalue's Jordan blocks come in pairs). The complement is range(M + a·I), invariant.
Eigen::MatrixXd RealLogarithm(const Eigen::MatrixXd& m, double a) {
  const Eigen::Index n = m.rows();
  const Eigen::MatrixXd shifted = m + a * Eigen::MatrixXd::Identity(n, n);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(shifted, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double tol = 1e-9 * std::max(1.0, svd.singularValues()(0));
  Eigen::Index rank = 0;
  while (rank < n && svd.singularValues()(rank) > tol) ++rank;
  const Eigen::Index k = n - rank;  // the eigenspace of −a
  if (k % 2 != 0) {
    // The twin was added to pair the pole; an odd dimension means another pole lies within rounding of it.
    throw InputError("d2c ZOH: the negative real pole at z = " + std::to_string(-a) +
                     " cannot be separated from a pole next to it; use Tustin");
  }
  Eigen::MatrixXd v(n, n);
  v.leftCols(rank) = svd.matrixU().leftCols(rank);  // range(M + aI): invariant, without −a
  v.rightCols(k) = svd.matrixV().rightCols(k);       // null(M + aI): the eigenspace of −a
  const Eigen::MatrixXd block = v.inverse() * m * v;
  Eigen::MatrixXd log_block = Eigen::MatrixXd::Zero(n, n);
  if (rank > 0) log_block.topLeftCorner(rank, rank) = block.topLeftCorner(rank, rank).log();
  for (Eigen::Index i = 0; i < k; i += 2) {
    const Eigen::Index r = rank + i;
    log_block(r, r) = log_block(r + 1, r + 1) = std::log(a);
    log_block(r, r + 1) = M_PI;
    log_block(r + 1, r) = -M_PI;
  }
  return v * log_block * v.inverse();
}

lti::TransferFunction ZohToContinuous(const OeModel& m) {
  if (m.orders.nb > m.orders.nf + 1) {
    throw InputError("d2c ZOH: nb = " + std::to_string(m.orders.nb) + " > nf + 1 = " + std::to_string(m.orders.nf + 1) +
                     " puts poles at z = 0, which have no continuous ZOH equivalent; use Tustin or a lower nb");
  }
  // Negative real poles have no real logarithm of the same order; each (a distinct one, simple) gets
  // an unobservable twin state, and the pair maps to the complex pair (ln a ± iπ)/Ts, which the hold
  // samples back onto −a twice, with the twin cancelled: the exact answer, of one order more
  // (MATLAB's d2c does the same).
  const Eigen::VectorXcd poles = OePoles(m.f);
  std::vector<double> negative;
  for (Eigen::Index k = 0; k < poles.size(); ++k) {
    const std::complex<double> p = poles(k);
    if (std::abs(p.imag()) > 1e-12 * std::max(1.0, std::abs(p)) || p.real() > 0.0) continue;
    if (std::abs(p.real()) <= 1e-12) {
      throw InputError("d2c ZOH: the model has a pole at z = 0, which has no continuous ZOH equivalent (it is a pure "
                       "delay); use Tustin, or a model without it");
    }
    negative.push_back(p.real());
  }
  if (negative.size() > 1) {
    throw InputError("d2c ZOH: the model has " + std::to_string(negative.size()) +
                     " negative real poles (a repeated one counts twice); the augmented real form is built for one; use Tustin");
  }
  Eigen::VectorXd num, den;
  PositivePowers(m, AbsorbedSamples(m, Method::kZoh), &num, &den);
  const lti::StateSpace<double> d = lti::RealizeControllable<double>(num, den, m.sample_time);
  const Eigen::Index n0 = d.num_states(), extra = static_cast<Eigen::Index>(negative.size()), n = n0 + extra;
  lti::StateSpace<double> c;
  c.sample_time = 0.0;
  c.a = Eigen::MatrixXd::Zero(n, n);
  c.b = Eigen::MatrixXd::Zero(n, 1);
  c.c = Eigen::MatrixXd::Zero(1, n);
  c.c.leftCols(n0) = d.c;
  c.d = d.d;
  if (n > 0) {
    // The inverse of c2d's exp([A B; 0 0]·Ts) = [A_d B_d; 0 1], the twins appended as unobservable,
    // unexcited states of A_d = −a.
    Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + 1, n + 1);
    augmented.topLeftCorner(n0, n0) = d.a;
    augmented.block(0, n, n0, 1) = d.b;
    for (Eigen::Index i = 0; i < extra; ++i) augmented(n0 + i, n0 + i) = negative[i];
    augmented(n, n) = 1.0;
    Eigen::MatrixXd log = negative.empty() ? Eigen::MatrixXd(augmented.log()) : RealLogarithm(augmented, -negative[0]);
    log /= m.sample_time;
    if (!log.allFinite()) throw InputError("d2c ZOH: the matrix logarithm of the realisation is not finite");
    c.a = log.topLeftCorner(n, n);
    c.b = log.topRightCorner(n, 1);
  }
  return lti::ToTransferFunction(c).Normalized();
}

}  // namespace

lti::TransferFunction DiscreteTransferFunction(const OeModel& model) {
  ValidateModel(model, "OE model as a transfer function");
  Eigen::VectorXd num, den;
  PositivePowers(model, model.orders.nk, &num, &den);
  return lti::TransferFunction(num, den, model.sample_time);
}

lti::TransferFunction ToContinuous(const OeModel& model, Method method) {
  ValidateModel(model, "d2c");
  return method == Method::kTustin ? TustinToContinuous(model) : ZohToContinuous(model);
}

double ContinuousDeadTime(const OeModel& model, Method method) {
  ValidateModel(model, "d2c dead time");
  return (model.orders.nk - AbsorbedSamples(model, method)) * model.sample_time;
}

OeModel ToDiscrete(const lti::TransferFunction& continuous, double sample_time, Method method, int nk) {
  if (continuous.is_discrete()) throw InputError("c2d to an OE model: the transfer function is already discrete");
  if (!continuous.is_proper()) throw InputError("c2d to an OE model: the transfer function is improper");
  if (nk < 0 || nk > 50) throw InputError("c2d to an OE model: nk must be in 0..50, got " + std::to_string(nk));
  const int order = continuous.order();
  const bool strictly_proper = continuous.relative_degree() > 0;
  const bool absorbs = method == Method::kZoh && strictly_proper;
  if (absorbs && nk < 1) {
    throw InputError(
        "c2d ZOH to an OE model: a strictly proper function sampled through a hold has at least one "
        "sample of delay, expected nk >= 1, got 0");
  }
  const lti::TransferFunction g =
      method == Method::kZoh ? lti::C2dZoh(continuous, sample_time) : lti::C2dTustin(continuous, sample_time);
  // Pad the numerator at the front to the degree the OE structure expects: N − 1 when the hold's
  // sample is absorbed into nk, N otherwise.
  const int nb = absorbs ? order : order + 1;
  const Eigen::VectorXd& num = g.numerator();
  const Eigen::VectorXd& den = g.denominator();
  if (num.size() > nb) {
    throw InputError("c2d to an OE model: the discretised numerator has degree " + std::to_string(num.size() - 1) +
                     ", expected at most " + std::to_string(nb - 1));
  }
  OeModel m;
  m.orders = OeOrders{nb, order, nk};
  m.sample_time = sample_time;
  m.b.assign(static_cast<size_t>(nb), 0.0);
  for (Eigen::Index i = 0; i < num.size(); ++i) m.b[static_cast<size_t>(nb - num.size() + i)] = num(i) / den(0);
  m.f.resize(static_cast<size_t>(order));
  for (int i = 0; i < order; ++i) m.f[static_cast<size_t>(i)] = den(i + 1) / den(0);
  return m;
}

}  // namespace derrick::identification
