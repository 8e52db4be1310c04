#include "derrick/lti/margins.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/lti/polynomial.h"

namespace derrick::lti {
namespace {

constexpr double kRelativeWidth = 1e-12;

// Bisection in log ω on a continuous function f with f(lo), f(hi) of opposite sign.
template <class F>
double Bisect(F f, double lo, double hi) {
  double f_lo = f(lo);
  for (int i = 0; i < 200 && hi - lo > kRelativeWidth * hi; ++i) {
    const double mid = std::sqrt(lo * hi);
    const double f_mid = f(mid);
    if ((f_mid < 0.0) == (f_lo < 0.0)) {
      lo = mid;
      f_lo = f_mid;
    } else {
      hi = mid;
    }
  }
  return std::sqrt(lo * hi);
}

// 180° + ∠L wrapped to (−180°, 180°].
double PhaseMarginOf(std::complex<double> l) {
  double pm = 180.0 + std::arg(l) * 180.0 / M_PI;
  while (pm > 180.0) pm -= 360.0;
  while (pm <= -180.0) pm += 360.0;
  return pm;
}

}  // namespace

std::pair<double, double> AutomaticFrequencyRange(const TransferFunction& loop) {
  std::vector<double> corners;
  const double h = loop.sample_time();
  const auto add_roots = [&](const Eigen::VectorXcd& roots) {
    for (Eigen::Index i = 0; i < roots.size(); ++i) {
      // A discrete root z corresponds to the continuous s = log(z)/h.
      const double w = loop.is_discrete() ? std::abs(std::log(roots(i))) / h : std::abs(roots(i));
      if (w > 0.0 && std::isfinite(w)) corners.push_back(w);
    }
  };
  add_roots(loop.Poles());
  add_roots(loop.Zeros());
  if (!loop.is_discrete()) {
    // Where the asymptotes |L| ≈ c·ω^(−k) of the two ends reach 1: a crossover can lie beyond every
    // corner (L = 1e6/s crosses at 1e6 rad/s and has no nonzero corner at all).
    const Eigen::VectorXd& num = loop.numerator();
    const Eigen::VectorXd& den = loop.denominator();
    const int r = loop.relative_degree();
    if (r != 0 && num(0) != 0.0) corners.push_back(std::pow(std::abs(num(0) / den(0)), 1.0 / r));
    Eigen::Index zn = num.size() - 1, zd = den.size() - 1;
    while (zn > 0 && num(zn) == 0.0) --zn;
    while (zd > 0 && den(zd) == 0.0) --zd;
    const int k = static_cast<int>(den.size() - 1 - zd) - static_cast<int>(num.size() - 1 - zn);
    if (k != 0 && num(zn) != 0.0) corners.push_back(std::pow(std::abs(num(zn) / den(zd)), 1.0 / k));
  }
  double lo = 1.0, hi = 1.0;
  if (!corners.empty()) {
    lo = *std::min_element(corners.begin(), corners.end());
    hi = *std::max_element(corners.begin(), corners.end());
  }
  lo *= 1e-2;
  hi *= 1e2;
  if (loop.is_discrete()) {
    const double nyquist = M_PI / h;
    hi = nyquist;
    lo = std::min(lo, 1e-3 * nyquist);
  }
  return {lo, hi};
}

StabilityMargins Margins(const std::function<std::complex<double>(double)>& loop_at, const MarginOptions& options) {
  const double lo = options.min_frequency, hi = options.max_frequency;
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi)) || options.points_per_decade < 2) {
    std::ostringstream msg;
    msg << "margins: frequency grid " << lo << " to " << hi << " rad/s with " << options.points_per_decade
        << " points per decade, expected 0 < min < max and at least 2 points per decade";
    throw InputError(msg.str());
  }
  const int points = std::max(2, static_cast<int>(std::ceil(std::log10(hi / lo) * options.points_per_decade)) + 1);
  std::vector<double> w(static_cast<size_t>(points));
  for (int i = 0; i < points; ++i) w[static_cast<size_t>(i)] = lo * std::pow(hi / lo, static_cast<double>(i) / (points - 1));
  w.back() = hi;
  std::vector<std::complex<double>> l(w.size());
  for (size_t i = 0; i < w.size(); ++i) l[i] = loop_at(w[i]);

  StabilityMargins m;
  const auto log_gain = [&](double x) { return std::log(std::abs(loop_at(x))); };
  const auto imag = [&](double x) { return loop_at(x).imag(); };
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const std::complex<double> a = l[i], b = l[i + 1];
    if (!std::isfinite(std::abs(a)) || !std::isfinite(std::abs(b))) continue;
    if ((std::abs(a) < 1.0) != (std::abs(b) < 1.0)) {
      const double wc = Bisect(log_gain, w[i], w[i + 1]);
      const double pm = PhaseMarginOf(loop_at(wc));
      if (std::abs(pm) < std::abs(m.phase_margin_deg)) {
        m.phase_margin_deg = pm;
        m.gain_crossover = wc;
      }
    }
    if (a.real() < 0.0 && b.real() < 0.0 && (a.imag() < 0.0) != (b.imag() < 0.0)) {
      const double wp = Bisect(imag, w[i], w[i + 1]);
      const std::complex<double> lp = loop_at(wp);
      if (lp.real() < 0.0) {
        const double gm = -20.0 * std::log10(std::abs(lp));
        if (std::abs(gm) < std::abs(m.gain_margin_db)) {
          m.gain_margin_db = gm;
          m.phase_crossover = wp;
        }
      }
    }
  }
  return m;
}

StabilityMargins Margins(const TransferFunction& loop, const MarginOptions& options) {
  const auto [auto_lo, auto_hi] = AutomaticFrequencyRange(loop);
  MarginOptions o = options;
  if (o.min_frequency == 0.0) o.min_frequency = auto_lo;
  if (o.max_frequency == 0.0) o.max_frequency = auto_hi;
  StabilityMargins m = Margins([&](double w) { return loop.FrequencyResponseAt(w); }, o);
  if (loop.is_discrete() && o.max_frequency >= M_PI / loop.sample_time() * (1.0 - 1e-12)) {
    // At the Nyquist frequency a discrete L is real. If it is negative there, that is a phase
    // crossover which the sign test above cannot see (Im L touches zero without changing sign).
    const std::complex<double> at_nyquist = loop.Evaluate(-1.0);
    if (std::isfinite(std::abs(at_nyquist)) && at_nyquist.real() < 0.0) {
      const double gm = -20.0 * std::log10(std::abs(at_nyquist));
      if (std::abs(gm) < std::abs(m.gain_margin_db)) {
        m.gain_margin_db = gm;
        m.phase_crossover = M_PI / loop.sample_time();
      }
    }
  }
  return m;
}

}  // namespace derrick::lti
