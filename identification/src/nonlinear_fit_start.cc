#include "nonlinear_fit_start.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "derrick/identification/arx.h"
#include "derrick/identification/denominator.h"
#include "derrick/identification/experiment.h"
#include "derrick/input_error.h"

namespace derrick::identification::internal {

std::vector<double> Concatenate(const Experiments& x) {
  std::vector<double> all;
  for (const auto& e : x) all.insert(all.end(), e.begin(), e.end());
  return all;
}

std::vector<double> SimulateLinear(const OeOrders& o, const std::vector<double>& theta, const std::vector<double>& v) {
  std::vector<double> x(v.size());
  SimulateOe(o, theta.data(), v.data(), static_cast<int>(v.size()), x.data());
  return x;
}

std::pair<double, double> FitAffine(const Experiments& x, const Experiments& y, int init) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t e = 0; e < x.size(); ++e) {
    for (size_t t = init; t < x[e].size(); ++t) {
      n += 1;
      sx += x[e][t];
      sy += y[e][t];
      sxx += x[e][t] * x[e][t];
      sxy += x[e][t] * y[e][t];
    }
  }
  const double var = sxx - sx * sx / n;
  if (!(var > 1e-300)) return {1.0, 0.0};
  const double a = (sxy - sx * sy / n) / var;
  return {a, (sy - a * sx) / n};
}

std::vector<double> ArxStart(const Experiments& v, const Experiments& y, const OeOrders& o, int init) {
  const int first = std::max({init, o.nf, o.nk + o.nb - 1});
  const int unknowns = o.nb + o.nf + 1;
  int rows = 0;
  for (const auto& e : v) rows += std::max(0, static_cast<int>(e.size()) - first);
  // Twice the unknowns at least: a start fitted to barely enough rows is fitted to the noise.
  if (rows < 2 * unknowns) {
    throw InputError("nonlinear fit: too few samples for the ARX start of the linear block (" + std::to_string(rows) +
                     " regression rows for " + std::to_string(unknowns) + " unknowns); give an initial linear block");
  }
  std::vector<Experiment> data;
  for (size_t e = 0; e < v.size(); ++e) data.push_back({v[e], y[e]});
  try {
    // The sample time does not enter the regression; the caller's model carries its own.
    return FitArx(o, data, 1.0, ArxOptions{init, true}).Parameters();
  } catch (const InputError& e) {
    throw InputError(std::string("nonlinear fit: the ARX start of the linear block failed (") + e.what() +
                     "); give an initial linear block");
  }
}

void StabilizeStart(const OeOrders& o, std::vector<double>& theta) {
  const std::vector<double> f(theta.begin() + o.nb, theta.begin() + o.nb + o.nf);
  const std::vector<double> g = StabilizeDenominator(f, kMaxStartPoleRadius);
  std::copy(g.begin(), g.end(), theta.begin() + o.nb);
}

void PerturbPoles(double* f, int nf, double delta, Uniform& rng) {
  if (nf == 0) return;
  const Eigen::VectorXcd poles = OePoles(std::vector<double>(f, f + nf));
  std::vector<std::complex<double>> moved;
  for (Eigen::Index k = 0; k < poles.size(); ++k) {
    const std::complex<double> p = poles(k);
    const double r = std::abs(p), limit = 0.5 * (1.0 + std::min(r, kMaxStartPoleRadius));
    if (std::abs(p.imag()) <= 1e-12 * std::max(1.0, r)) {
      moved.emplace_back(std::clamp(p.real() + 0.5 * delta * rng(), -limit, limit), 0.0);
    } else if (p.imag() > 0.0) {
      const std::complex<double> q =
          std::polar(std::clamp(r + 0.5 * delta * rng(), 0.0, limit), std::arg(p) + delta * rng());
      moved.push_back(q);
      moved.push_back(std::conj(q));
    }
  }
  if (static_cast<int>(moved.size()) != nf) return;  // a conjugate pair the solver split: leave F
  const std::vector<double> g =
      DenominatorFromPoles(Eigen::Map<const Eigen::VectorXcd>(moved.data(), static_cast<Eigen::Index>(nf)));
  std::copy(g.begin(), g.end(), f);
}

}  // namespace derrick::identification::internal
