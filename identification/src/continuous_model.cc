#include "derrick/identification/continuous_model.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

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

lti::TransferFunction ZohToContinuous(const OeModel& m) {
  if (m.orders.nb > m.orders.nf + 1) {
    throw InputError("d2c ZOH: nb = " + std::to_string(m.orders.nb) + " > nf + 1 = " + std::to_string(m.orders.nf + 1) +
                     " puts poles at z = 0, which have no continuous ZOH equivalent; use Tustin or a lower nb");
  }
  const Eigen::VectorXcd poles = OePoles(m.f);
  for (Eigen::Index k = 0; k < poles.size(); ++k) {
    const std::complex<double> p = poles(k);
    if (std::abs(p.imag()) <= 1e-12 * std::max(1.0, std::abs(p)) && p.real() <= 0.0) {
      throw InputError("d2c ZOH: the model has a pole at z = " + std::to_string(p.real()) +
                       " on the non-positive real axis, which has no real continuous ZOH equivalent; use Tustin");
    }
  }
  Eigen::VectorXd num, den;
  PositivePowers(m, AbsorbedSamples(m, Method::kZoh), &num, &den);
  const lti::StateSpace<double> d = lti::RealizeControllable<double>(num, den, m.sample_time);
  const Eigen::Index n = d.num_states();
  lti::StateSpace<double> c = d;
  c.sample_time = 0.0;
  if (n > 0) {
    // The inverse of c2d's exp([A B; 0 0]·Ts) = [A_d B_d; 0 1].
    Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + 1, n + 1);
    augmented.topLeftCorner(n, n) = d.a;
    augmented.topRightCorner(n, 1) = d.b;
    augmented(n, n) = 1.0;
    const Eigen::MatrixXd log = augmented.log() / m.sample_time;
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
