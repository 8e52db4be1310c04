#include "derrick/identification/limit_cycle.h"

#include <algorithm>
#include <cmath>

#include "derrick/input_error.h"

namespace derrick::identification {

LimitCycleStats MeasureLimitCycle(const std::vector<double>& w, double sample_time, double stick_threshold, int skip) {
  const int n = static_cast<int>(w.size());
  if (!(sample_time > 0) || !(stick_threshold >= 0) || skip < 0 || n - skip < 3) {
    throw InputError("limit-cycle statistics: need sample_time > 0, stick_threshold >= 0 and 3 samples after skip");
  }
  LimitCycleStats s;
  double sum = 0, sq = 0;
  int stuck = 0;
  for (int k = skip; k < n; ++k) {
    sum += w[k], sq += w[k] * w[k];
    stuck += std::abs(w[k]) < stick_threshold ? 1 : 0;
  }
  const int m = n - skip;
  s.mean = sum / m;
  s.stick_fraction = static_cast<double>(stuck) / m;
  const double sd = std::sqrt(std::max(0.0, sq / m - s.mean * s.mean));
  const double low = s.mean - 0.1 * sd, high = s.mean + 0.1 * sd;
  std::vector<int> crossings;
  bool armed = w[skip] < low;
  for (int k = skip + 1; k < n; ++k) {
    if (w[k] < low) armed = true;
    if (armed && w[k] > high) {
      crossings.push_back(k);
      armed = false;
    }
  }
  s.cycles = static_cast<int>(crossings.size()) - 1;
  if (s.cycles < 1) {
    s.period_s = s.mean_peak = NAN;
    s.cycles = 0;
    return s;
  }
  double peaks = 0;
  for (int c = 0; c < s.cycles; ++c) {
    peaks += *std::max_element(w.begin() + crossings[c], w.begin() + crossings[c + 1]);
  }
  s.period_s = (crossings.back() - crossings.front()) * sample_time / s.cycles;
  s.mean_peak = peaks / s.cycles;
  return s;
}

}  // namespace derrick::identification
