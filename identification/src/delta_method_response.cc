#include "delta_method_response.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"

namespace derrick::identification::internal {

FrequencyResponseBounds DeltaMethodResponse(
    double sample_time, int points, const std::vector<std::vector<double>>& covariance,
    const std::function<void(double, std::complex<double>&, std::vector<std::complex<double>>&)>& response) {
  const int p = static_cast<int>(covariance.size());
  if (points < 2) throw InputError("frequency response: at least 2 frequencies, got " + std::to_string(points));
  FrequencyResponseBounds r;
  const double nyquist = 0.5 / sample_time;
  double previous_phase = 0.0, unwrap = 0.0;
  std::vector<std::complex<double>> dg(p);
  std::vector<double> gm(p), gp(p);
  for (int k = 0; k < points; ++k) {
    const double f = nyquist * std::pow(10.0, -3.0 + 3.0 * k / (points - 1));
    std::complex<double> g;
    std::fill(dg.begin(), dg.end(), std::complex<double>(0.0));
    response(2.0 * M_PI * f * sample_time, g, dg);
    const double mag = std::abs(g);
    // At a zero of G (|G| = 0) its phase is undefined: no bounds there (NaN, a gap in the plot).
    for (int i = 0; i < p; ++i) {
      const std::complex<double> c = std::conj(g) * dg[i];
      gm[i] = mag > 0.0 ? c.real() / mag : NAN;
      gp[i] = mag > 0.0 ? c.imag() / (mag * mag) : NAN;
    }
    double vm = 0.0, vp = 0.0;
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) vm += gm[i] * covariance[i][j] * gm[j], vp += gp[i] * covariance[i][j] * gp[j];
    }
    double phase = std::arg(g) * 180.0 / M_PI;
    if (k > 0) {
      while (phase + unwrap - previous_phase > 180.0) unwrap -= 360.0;
      while (phase + unwrap - previous_phase < -180.0) unwrap += 360.0;
    }
    phase += unwrap;
    previous_phase = phase;
    r.frequency_hz.push_back(f);
    r.magnitude.push_back(mag);
    r.magnitude_sigma.push_back(std::isnan(vm) ? vm : std::sqrt(std::max(vm, 0.0)));
    r.phase_deg.push_back(phase);
    r.phase_sigma_deg.push_back(std::isnan(vp) ? vp : std::sqrt(std::max(vp, 0.0)) * 180.0 / M_PI);
  }
  return r;
}

}  // namespace derrick::identification::internal
