#include "derrick/identification/denominator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/check.h"
#include "derrick/lti/polynomial.h"

namespace derrick::identification {
namespace {

constexpr int kMaxOrder = 50;  // ValidateOeOrders' bound; sizes the stack buffers of the recursion

}  // namespace

Eigen::VectorXcd OePoles(const std::vector<double>& f) {
  Eigen::VectorXd p(static_cast<Eigen::Index>(f.size()) + 1);
  p(0) = 1.0;
  for (size_t i = 0; i < f.size(); ++i) p(static_cast<Eigen::Index>(i) + 1) = f[i];
  return lti::PolyRoots(p);
}

bool IsStableDenominator(const double* f, int nf) {
  DERRICK_CHECK(nf >= 0 && nf <= kMaxOrder,
                "nf = " + std::to_string(nf) + ", outside the orders ValidateOeOrders admits (0.." +
                    std::to_string(kMaxOrder) + ")");
  // Step-down recursion: with a = [1 f1 … f_m], k = a_m must satisfy |k| < 1 and
  // a_i ← (a_i − k·a_{m−i})/(1 − k²) gives the next lower order.
  double a[kMaxOrder + 1];
  a[0] = 1.0;
  for (int i = 1; i <= nf; ++i) a[i] = f[i - 1];
  for (int m = nf; m >= 1; --m) {
    const double k = a[m];
    if (!(std::abs(k) < 1.0)) return false;  // also rejects NaN
    const double d = 1.0 - k * k;
    double next[kMaxOrder + 1];
    for (int i = 0; i < m; ++i) next[i] = (a[i] - k * a[m - i]) / d;
    for (int i = 0; i < m; ++i) a[i] = next[i];
  }
  return true;
}

bool IsStableDenominator(const std::vector<double>& f) {
  return IsStableDenominator(f.data(), static_cast<int>(f.size()));
}

std::vector<double> DenominatorFromPoles(const Eigen::VectorXcd& poles) {
  Eigen::VectorXd p = Eigen::VectorXd::Ones(1);
  for (Eigen::Index k = 0; k < poles.size(); ++k) {
    const std::complex<double> r = poles(k);
    const double tol = 1e-12 * std::max(1.0, std::abs(r));
    if (std::abs(r.imag()) <= tol) {
      p = lti::PolyMultiply<double>(p, lti::PolyLinear<double>(-r.real()));
    } else if (r.imag() > 0.0) {
      Eigen::VectorXd q(3);
      q << 1.0, -2.0 * r.real(), std::norm(r);
      p = lti::PolyMultiply<double>(p, q);
    }
  }
  return std::vector<double>(p.data() + 1, p.data() + p.size());
}

std::vector<double> ReflectUnstablePoles(const std::vector<double>& f) {
  if (f.empty() || IsStableDenominator(f)) return f;
  return MovePoles(f, [](std::complex<double> p) { return std::abs(p) > 1.0 ? 1.0 / std::conj(p) : p; });
}

std::vector<double> StabilizeDenominator(const std::vector<double>& f, double reflected_radius, double max_radius) {
  const bool stable = IsStableDenominator(f);
  const bool pull = max_radius < 1.0 && !f.empty() && OePoles(f).cwiseAbs().maxCoeff() > max_radius;
  if (stable && !pull) return f;
  // Two passes, each from the roots of its own input: the pull sees where the reflection put the poles.
  const std::vector<double> reflected = stable ? f : MovePoles(f, [reflected_radius](std::complex<double> p) {
    const double r = std::abs(p);
    if (!(r >= 1.0)) return p;
    return 1.0 / r <= reflected_radius ? 1.0 / std::conj(p) : std::polar(reflected_radius, std::arg(p));
  });
  if (!(max_radius < 1.0)) return reflected;
  return MovePoles(reflected, [max_radius](std::complex<double> p) {
    const double r = std::abs(p);
    return r > max_radius ? p * (max_radius / r) : p;
  });
}

}  // namespace derrick::identification
