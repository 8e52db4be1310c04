#include "derrick/sim/excitation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "derrick/input_error.h"

namespace derrick::sim {

double Multisine::operator()(double t) const {
  double y = offset;
  for (size_t k = 0; k < frequencies_hz.size(); ++k) {
    y += amplitudes[k] * std::sin(2.0 * std::numbers::pi * frequencies_hz[k] * t + phases_rad[k]);
  }
  return y;
}

Multisine SchroederMultisine(double f0, double f1, int components, double peak, double period) {
  if (!(f0 > 0.0) || !(f1 >= f0) || !std::isfinite(f1)) {
    throw InputError("multisine: the band must satisfy 0 < f0 <= f1, got [" + std::to_string(f0) + ", " +
                     std::to_string(f1) + "] Hz");
  }
  if (!(period > 0.0) || !std::isfinite(period)) throw InputError("multisine: the period must be > 0 s");
  if (components < 1) throw InputError("multisine: at least one component is needed");
  if (!(peak > 0.0) || !std::isfinite(peak)) throw InputError("multisine: the peak must be > 0");
  const double df = 1.0 / period;
  const int first = static_cast<int>(std::ceil(f0 / df - 1e-9));
  const int last = static_cast<int>(std::floor(f1 / df + 1e-9));
  if (last < first || last < 1) {
    throw InputError("multisine: no harmonic of 1/period = " + std::to_string(df) + " Hz lies in the band");
  }
  const int available = last - std::max(first, 1) + 1;
  const int k_count = std::min(components, available);
  Multisine m;
  for (int k = 0; k < k_count; ++k) {
    // Evenly spread harmonic numbers from the first to the last in the band.
    const double position = k_count == 1 ? 0.0 : static_cast<double>(k) * (available - 1) / (k_count - 1);
    const int harmonic = std::max(first, 1) + static_cast<int>(std::lround(position));
    m.frequencies_hz.push_back(harmonic * df);
    m.amplitudes.push_back(1.0);
    m.phases_rad.push_back(-std::numbers::pi * (k + 1) * k / k_count);
  }
  // Scale to the requested peak, measured on a fine grid over one period.
  double max_abs = 0.0;
  const int grid = 20000;
  for (int i = 0; i < grid; ++i) max_abs = std::max(max_abs, std::abs(m(period * i / grid)));
  for (double& a : m.amplitudes) a *= peak / max_abs;
  return m;
}

std::vector<double> Measure(const std::vector<double>& truth, const SensorModel& s) {
  if (!(s.noise_std >= 0.0) || !(s.resolution >= 0.0)) {
    throw InputError("sensor model: noise and resolution must be >= 0");
  }
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> out(truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    double v = truth[i] + (s.noise_std > 0.0 ? s.noise_std * noise(rng) : 0.0);
    if (s.resolution > 0.0) v = s.resolution * std::round(v / s.resolution);
    out[i] = v;
  }
  return out;
}

}  // namespace derrick::sim
