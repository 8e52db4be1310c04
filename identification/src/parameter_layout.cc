#include "parameter_layout.h"

#include <algorithm>
#include <cmath>

namespace derrick::identification::internal {
namespace {

// Typical magnitudes of a nonlinearity's parameters.
std::vector<double> NonlinearScales(const Nonlinearity& n, const std::vector<double>& p) {
  const double lo = n.range_lo(), hi = n.range_hi(), half = 0.5 * (hi - lo);
  const double in = std::max({std::abs(lo), std::abs(hi), 1e-12});
  std::vector<double> s(p.size(), 1.0);
  if (p.empty()) return s;
  const double y_lo = n.Evaluate(p.data(), lo), y_hi = n.Evaluate(p.data(), hi);
  const double out = std::max({std::abs(y_lo), std::abs(y_hi), 0.5 * std::abs(y_hi - y_lo), 1e-12});
  switch (n.kind()) {
    case NonlinearityKind::kPiecewiseLinear: {
      const auto [mn, mx] = std::minmax_element(p.begin(), p.end());
      std::fill(s.begin(), s.end(), std::max(0.5 * (*mx - *mn), 1e-3 * out));
      break;
    }
    case NonlinearityKind::kSaturation:
    case NonlinearityKind::kDeadZone: std::fill(s.begin(), s.end(), half); break;
    case NonlinearityKind::kPolynomial:
      for (size_t j = 0; j < p.size(); ++j) s[j] = std::max(std::abs(p[j]), out / std::pow(in, j));
      break;
    case NonlinearityKind::kSigmoidNetwork:
      s[0] = out;
      s[1] = std::max(std::abs(p[1]), out / half);
      for (int k = 0; k < n.size(); ++k) {
        s[2 + 3 * k] = out;
        s[3 + 3 * k] = std::max(std::abs(p[3 + 3 * k]), 1.0 / half);
        s[4 + 3 * k] = std::max(std::abs(p[4 + 3 * k]), 1.0);
      }
      break;
    case NonlinearityKind::kUnitGain: break;
  }
  return s;
}

// b by its size (at least a tenth of the largest b, so a b that starts at 0 can move); f are the
// coefficients of a monic polynomial with roots in the circle, O(1).
std::vector<double> LinearScales(const OeOrders& o, const std::vector<double>& theta) {
  double b_max = 1e-6;
  for (int j = 0; j < o.nb; ++j) b_max = std::max(b_max, std::abs(theta[j]));
  std::vector<double> s(theta.size(), 0.5);
  for (int j = 0; j < o.nb; ++j) s[j] = std::max(std::abs(theta[j]), 0.1 * b_max);
  return s;
}

}  // namespace

void FullLayout::Append(const std::vector<double>& s, const std::vector<double>& lo, const std::vector<double>& hi) {
  scales.insert(scales.end(), s.begin(), s.end());
  lower.insert(lower.end(), lo.begin(), lo.end());
  upper.insert(upper.end(), hi.begin(), hi.end());
}

void FullLayout::AppendLinear(const OeOrders& o, const std::vector<double>& theta) {
  Append(LinearScales(o, theta), std::vector<double>(theta.size(), -1e300), std::vector<double>(theta.size(), 1e300));
}

void FullLayout::AppendNonlinear(const Nonlinearity& n, const std::vector<double>& p) {
  std::vector<double> lo(p.size(), -1e300), hi(p.size(), 1e300);
  if (n.kind() == NonlinearityKind::kSaturation || n.kind() == NonlinearityKind::kDeadZone) {
    lo.assign(2, n.range_lo());
    hi.assign(2, n.range_hi());
  }
  Append(NonlinearScales(n, p), lo, hi);
}

void FullLayout::AppendPlain(const std::vector<double>& p) {
  double largest = 0.0;
  for (double v : p) largest = std::max(largest, std::abs(v));
  std::vector<double> s(p.size());
  for (size_t i = 0; i < p.size(); ++i) s[i] = p[i] != 0.0 ? std::abs(p[i]) : (largest > 0.0 ? 1e-3 * largest : 1.0);
  Append(s, std::vector<double>(p.size(), -1e300), std::vector<double>(p.size(), 1e300));
}

}  // namespace derrick::identification::internal
