#include "derrick/lti/frequency_response.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "derrick/input_error.h"
#include "derrick/lti/polynomial.h"

namespace derrick::lti {
namespace {

// Poles minus zeros at s = 0 (continuous) or z = 1 (discrete): the integrator count that fixes the
// low-frequency phase branch.
int IntegratorCount(const TransferFunction& g) {
  if (!g.is_discrete()) {
    const auto trailing_zeros = [](const Eigen::VectorXd& p) {
      int k = 0;
      for (Eigen::Index i = p.size() - 1; i > 0 && p(i) == 0.0; --i) ++k;
      return k;
    };
    return trailing_zeros(g.denominator()) - trailing_zeros(g.numerator());
  }
  // A discretised integrator lands at z = 1 only to rounding; 1e-6 accepts the ε^(1/r) accuracy
  // of a root of multiplicity r ≤ 2 and is far below any real pole's distance from 1 at the sample
  // rates used here.
  const auto near_one = [](const Eigen::VectorXcd& roots) {
    int k = 0;
    for (Eigen::Index i = 0; i < roots.size(); ++i) k += std::abs(roots(i) - 1.0) < 1e-6 ? 1 : 0;
    return k;
  };
  return near_one(g.Poles()) - near_one(g.Zeros());
}

}  // namespace

std::vector<double> LogSpace(double first, double last, int points) {
  if (!(first > 0.0 && last > first && std::isfinite(last)) || points < 2) {
    std::ostringstream msg;
    msg << "log-spaced grid from " << first << " to " << last << " with " << points
        << " points, expected 0 < first < last and at least 2 points";
    throw InputError(msg.str());
  }
  std::vector<double> omega(static_cast<size_t>(points));
  const double a = std::log10(first);
  const double step = (std::log10(last) - a) / (points - 1);
  for (int i = 0; i < points; ++i) omega[static_cast<size_t>(i)] = std::pow(10.0, a + step * i);
  // The end points exactly as asked, not as pow(10, log10(x)) returns them.
  omega.front() = first;
  omega.back() = last;
  return omega;
}

void UnwrapDegrees(std::vector<double>& phase_deg) {
  for (size_t i = 1; i < phase_deg.size(); ++i) {
    const double jump = phase_deg[i] - phase_deg[i - 1];
    phase_deg[i] -= 360.0 * std::round(jump / 360.0);
  }
}

FrequencyResponse Bode(const TransferFunction& g, const std::vector<double>& omega) {
  FrequencyResponse r;
  r.omega = omega;
  const double nyquist = g.is_discrete() ? M_PI / g.sample_time() : std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < omega.size(); ++i) {
    const double w = omega[i];
    if (!(w > 0.0) || (i > 0 && !(w > omega[i - 1])) || w > nyquist * (1.0 + 1e-12)) {
      std::ostringstream msg;
      msg << "Bode: frequency " << i << " is " << w << " rad/s, expected positive, ascending"
          << (g.is_discrete() ? " and at most the Nyquist frequency" : "");
      throw InputError(msg.str());
    }
    const std::complex<double> v = g.FrequencyResponseAt(w);
    r.value.push_back(v);
    r.magnitude_db.push_back(20.0 * std::log10(std::abs(v)));
    r.phase_deg.push_back(std::arg(v) * 180.0 / M_PI);
  }
  if (r.phase_deg.empty()) return r;
  UnwrapDegrees(r.phase_deg);
  const double expected = -90.0 * IntegratorCount(g);
  const double shift = 360.0 * std::round((expected - r.phase_deg.front()) / 360.0);
  for (double& p : r.phase_deg) p += shift;
  return r;
}

}  // namespace derrick::lti
