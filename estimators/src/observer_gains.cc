#include "derrick/estimators/observer_gains.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/SparseLU>

#include "derrick/control/eso_gains.h"
#include "derrick/input_error.h"

namespace derrick::estimators {
namespace {

using Complex = std::complex<double>;

// log C(n, k) by lgamma: (7.10)'s coefficients overflow no double before ω^k does, but C(200, 100)
// ≈ 9e58 is past control::BinomialCoefficient's exact range (order ≤ 10).
double Binomial(int n, int k) {
  if (n <= control::kMaxEsoOrder) return control::BinomialCoefficient(n, k);
  return std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0));
}

void CheckCovariance(const Eigen::MatrixXd& m, int n, const std::string& what) {
  if (m.rows() != n || m.cols() != n) {
    throw InputError("Kalman gain: " + what + " is " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
                     ", expected " + std::to_string(n) + "x" + std::to_string(n));
  }
  if (!m.allFinite() || (m - m.transpose()).norm() > 1e-12 * std::max(1.0, m.norm())) {
    throw InputError("Kalman gain: " + what + " must be finite and symmetric");
  }
}

}  // namespace

Eigen::MatrixXd ThesisBinomialGain(int order, double omega1, double omega2) {
  if (order < 2 || order % 2 != 0) {
    throw InputError("thesis observer gain (7.10): order must be even and >= 2 (2n + 2), got " + std::to_string(order));
  }
  if (!(omega1 > 0.0) || !(omega2 > 0.0) || !std::isfinite(omega1) || !std::isfinite(omega2)) {
    throw InputError("thesis observer gain (7.10): the bandwidths w1, w2 must be positive rad/s");
  }
  Eigen::MatrixXd l(order, 2);
  for (int k = 1; k <= order; ++k) {
    const double c = Binomial(order, order - k);
    l(k - 1, 0) = c * std::pow(omega1, k);
    l(k - 1, 1) = c * std::pow(omega2, k);
  }
  return l;
}

Eigen::VectorXcd NearBinomialPoles(int ns, double omega) {
  Eigen::VectorXcd p(ns);
  for (int k = 0; k < ns; ++k) p(k) = Complex(-omega * (1.0 + 0.5 * k / ns), 0.0);
  return p;
}

Eigen::VectorXcd ShiftedPoles(const ObserverModel& m, double shift) {
  if (!(shift > 0.0) || !std::isfinite(shift)) throw InputError("shifted poles: the shift must be a positive rate (1/s)");
  Eigen::VectorXcd p = Eigen::EigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(m.a), false).eigenvalues();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    // Exact conjugates (the real solver returns them so) and exactly real poles stay so.
    p(i) -= shift;
  }
  return p;
}

PolePlacement PlaceObserverPoles(const ObserverModel& m, const Eigen::VectorXcd& poles) {
  const int ns = m.num_states();
  if (poles.size() != ns) {
    throw InputError("pole placement: " + std::to_string(poles.size()) + " poles for an observer of order " +
                     std::to_string(ns));
  }
  // Conjugate pairs: every complex pole must have its conjugate in the list (matched in order).
  std::vector<int> partner(ns, -1);
  for (int i = 0; i < ns; ++i) {
    if (!std::isfinite(poles(i).real()) || !std::isfinite(poles(i).imag())) throw InputError("pole placement: a pole is not finite");
    if (std::abs(poles(i).imag()) <= 1e-12 * std::max(1.0, std::abs(poles(i)))) continue;
    if (partner[i] >= 0) continue;
    for (int j = i + 1; j < ns; ++j) {
      if (partner[j] < 0 && std::abs(poles(j) - std::conj(poles(i))) <= 1e-12 * std::max(1.0, std::abs(poles(i)))) {
        partner[i] = j;
        partner[j] = i;
        break;
      }
    }
    if (partner[i] < 0) throw InputError("pole placement: the complex pole at index " + std::to_string(i) + " has no conjugate");
  }
  const Eigen::SparseMatrix<Complex> at = Eigen::SparseMatrix<double>(m.a.transpose()).cast<Complex>();
  Eigen::SparseMatrix<Complex> identity(ns, ns);
  identity.setIdentity();
  const Eigen::MatrixXcd ct = m.c.transpose().cast<Complex>();
  // Fixed directions g_j (seeded), conjugated for the partner of a complex pole so that X's columns
  // come in conjugate pairs and L is real.
  std::mt19937 rng(20261213u);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXcd g(2, ns), x(ns, ns);
  for (int j = 0; j < ns; ++j) {
    if (partner[j] >= 0 && partner[j] < j) {
      g.col(j) = g.col(partner[j]).conjugate();
      x.col(j) = x.col(partner[j]).conjugate();
      continue;
    }
    g.col(j) << uniform(rng), uniform(rng);
    Eigen::SparseLU<Eigen::SparseMatrix<Complex>> lu;
    lu.compute(Eigen::SparseMatrix<Complex>(at - poles(j) * identity));
    if (lu.info() != Eigen::Success) {
      throw InputError("pole placement: the pole " + std::to_string(poles(j).real()) + (poles(j).imag() >= 0 ? "+" : "") +
                       std::to_string(poles(j).imag()) + "i is an eigenvalue of A; move it");
    }
    x.col(j) = lu.solve(Eigen::VectorXcd(ct * g.col(j)));
  }
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(x);
  PolePlacement out;
  const Eigen::VectorXd s = svd.singularValues();
  out.condition = s(s.size() - 1) > 0.0 ? s(0) / s(s.size() - 1) : std::numeric_limits<double>::infinity();
  // Lᵀ = G·X⁻¹, i.e. L = X⁻ᵀ·Gᵀ: solve Xᵀ·L = Gᵀ.
  const Eigen::MatrixXcd lc = x.transpose().fullPivLu().solve(g.transpose());
  out.gain = lc.real();
  return out;
}

void CheckPolesPlaced(const Eigen::VectorXcd& poles, const ObserverAnalysis& analysis, double condition) {
  // Each target takes the nearest eigenvalue no other target took (one eigenvalue near two
  // targets met both, and a pole left behind went unseen).
  double worst = 0.0;
  int worst_pole = 0;
  std::vector<bool> taken(static_cast<size_t>(analysis.eigenvalues.size()), false);
  for (int j = 0; j < poles.size(); ++j) {
    double nearest = std::numeric_limits<double>::infinity();
    int at = -1;
    for (int i = 0; i < analysis.eigenvalues.size(); ++i) {
      const double d = std::abs(analysis.eigenvalues(i) - poles(j));
      if (!taken[static_cast<size_t>(i)] && d < nearest) nearest = d, at = i;
    }
    if (at >= 0) taken[static_cast<size_t>(at)] = true;
    const double miss = nearest / std::max(1.0, std::abs(poles(j)));
    if (!(miss <= worst)) worst = miss, worst_pole = j;
  }
  if (worst <= 1e-3) return;
  std::ostringstream os;
  os << "pole placement: the pole " << poles(worst_pole).real() << (poles(worst_pole).imag() >= 0 ? "+" : "")
     << poles(worst_pole).imag() << "i was missed by " << 100.0 * worst << " % of its size (the eigenvector matrix's condition "
     << condition << "): poles this far from the string's cannot be placed in double precision; ask for slower ones";
  throw InputError(os.str());
}

Eigen::MatrixXd TorqueProcessNoise(const ObserverModel& m, double torque_variance, double angle_variance) {
  if (!(torque_variance > 0.0) || !(angle_variance >= 0.0)) {
    throw InputError("process noise: the torque variance must be > 0 and the angle variance >= 0");
  }
  const int ns = m.num_states();
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(ns, ns);
  for (int lump = 0; lump < m.inertia.size(); ++lump) {
    const int row = 2 * lump + 1;
    const double inverse_inertia = 1.0 / m.inertia(lump);
    q(row, row) = torque_variance * inverse_inertia * inverse_inertia;
    q(row - 1, row - 1) = angle_variance;
  }
  return q;
}

KalmanGain SteadyStateKalmanGain(const ObserverModel& m, const Eigen::MatrixXd& q, const Eigen::Matrix2d& r) {
  const int ns = m.num_states();
  CheckCovariance(q, ns, "Q");
  CheckCovariance(r, 2, "R");
  const Eigen::LLT<Eigen::Matrix2d> r_llt(r);
  if (r_llt.info() != Eigen::Success) throw InputError("Kalman gain: R must be positive definite");
  const Eigen::MatrixXd a = Eigen::MatrixXd(m.a);
  const Eigen::MatrixXd g = m.c.transpose() * r_llt.solve(m.c);  // Cᵀ R⁻¹ C
  // H = [Aᵀ, −CᵀR⁻¹C; −Q, −A]: its stable invariant subspace is span [I; P].
  Eigen::MatrixXd z(2 * ns, 2 * ns);
  z << a.transpose(), -g, -q, -a;
  KalmanGain out;
  bool converged = false;
  for (int it = 1; it <= 100 && !converged; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(z);
    // Determinant scaling c = |det Z|^(1/2ns), by logs: det overflows long before the iteration ends.
    double log_det = 0.0;
    for (int i = 0; i < 2 * ns; ++i) log_det += std::log(std::abs(lu.matrixLU()(i, i)));
    const double c = std::exp(log_det / (2.0 * ns));
    const Eigen::MatrixXd next = 0.5 * (z / c + c * lu.inverse());
    const double change = (next - z).lpNorm<1>();
    converged = change <= 1e-12 * next.lpNorm<1>();
    z = next;
    out.iterations = it;
  }
  if (!converged || !z.allFinite()) {
    throw InputError("Kalman gain: the Riccati equation has no stabilising solution (the matrix-sign iteration did not "
                     "converge: a mode on the imaginary axis that the surface measurements cannot see?)");
  }
  // (W + I)·[I; P] = 0  ⇒  [W12; W22 + I]·P = −[W11 + I; W21], solved in least squares.
  Eigen::MatrixXd lhs(2 * ns, ns), rhs(2 * ns, ns);
  lhs << z.topRightCorner(ns, ns), z.bottomRightCorner(ns, ns) + Eigen::MatrixXd::Identity(ns, ns);
  rhs << -(z.topLeftCorner(ns, ns) + Eigen::MatrixXd::Identity(ns, ns)), -z.bottomLeftCorner(ns, ns);
  Eigen::MatrixXd p = lhs.colPivHouseholderQr().solve(rhs);
  p = 0.5 * (p + p.transpose());
  out.covariance = p;
  out.gain = p * m.c.transpose() * r.inverse();
  const Eigen::MatrixXd res = a * p + p * a.transpose() - p * g * p + q;
  out.residual = res.norm() / std::max(q.norm(), 1e-300);
  return out;
}

ObserverAnalysis AnalyseObserver(const ObserverModel& m, const Eigen::MatrixXd& l) {
  if (l.rows() != m.num_states() || l.cols() != 2) {
    throw InputError("observer analysis: L is " + std::to_string(l.rows()) + "x" + std::to_string(l.cols()) +
                     ", expected " + std::to_string(m.num_states()) + "x2");
  }
  ObserverAnalysis a;
  const Eigen::EigenSolver<Eigen::MatrixXd> es(ObserverMatrix(m, l), false);
  a.eigenvalues = es.eigenvalues();
  std::vector<Complex> v(a.eigenvalues.data(), a.eigenvalues.data() + a.eigenvalues.size());
  std::sort(v.begin(), v.end(), [](Complex x, Complex y) { return x.real() > y.real(); });
  for (size_t i = 0; i < v.size(); ++i) a.eigenvalues(static_cast<Eigen::Index>(i)) = v[i];
  a.max_real_part = v.empty() ? 0.0 : v.front().real();
  a.stable = std::isfinite(a.max_real_part) && a.max_real_part < 0.0;
  for (const Complex& x : v) a.max_magnitude = std::max(a.max_magnitude, std::abs(x));
  return a;
}

}  // namespace derrick::estimators
