#include "derrick/model/rop_model.h"

#include <cmath>

#include "derrick/input_error.h"

namespace derrick::model {

double OptimumWobPerDiameter(const BourgoyneYoungCoefficients& c, double h1, double max_wob_per_diameter,
                             double threshold) {
  const double a5 = c.a[4], a6 = c.a[5];
  if (!(a5 > 0.0) || !(a6 > 0.0) || !(h1 > 0.0) || !(max_wob_per_diameter > threshold)) {
    throw InputError("optimum WOB (3.38): needs a5, a6, H1 > 0 and (W/d)max > (W/d)t");
  }
  return (a5 * h1 * max_wob_per_diameter + a6 * threshold) / (a5 * h1 + a6);
}

double WearFootageIntegral(double a, double h2, double hf) {
  const double x = a * hf;
  if (std::abs(x) < 1e-4) {
    // e^(−ah) ≈ 1 − ah + (ah)²/2: the closed form below cancels catastrophically here.
    return hf - a * hf * hf / 2.0 + a * a * hf * hf * hf / 6.0 +
           h2 * (hf * hf / 2.0 - a * hf * hf * hf / 3.0 + a * a * hf * hf * hf * hf / 8.0);
  }
  const double e = std::exp(-x);
  return (1.0 - e) / a + h2 * (1.0 - e * (1.0 + x)) / (a * a);
}

}  // namespace derrick::model
