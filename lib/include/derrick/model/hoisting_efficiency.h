#pragma once

#include <cmath>

namespace derrick::model {

/// (3.10) hoisting efficiency factor E = K·(1 − Kⁿ)/(n·(1 − K)); K = 0.9615 and n = 6 give 0.8736.
/// K = 1 (a lossless sheave, the prototype) is the limit E = 1.
inline double HoistingEfficiency(double sheave_efficiency, double lines) {
  const double k = sheave_efficiency;
  if (std::abs(1.0 - k) < 1e-12) return 1.0;
  return k * (1.0 - std::pow(k, lines)) / (lines * (1.0 - k));
}

/// (3.11) fastline tension while hoisting is impending: Ff = Ws/(E·n), N.
inline double FastlineTension(double submerged_weight, double efficiency, double lines) {
  return submerged_weight / (efficiency * lines);
}

/// (3.12) in SI: the hook power is Ph = E·Pi, so the maximum hoisting speed is vmax = E·Pi/Ws (m/s, W, N).
/// The thesis's 2446.5 is this relation in ft/s, hp and N.
inline double MaxHoistingSpeed(double input_power, double efficiency, double submerged_weight) {
  return efficiency * input_power / submerged_weight;
}

/// (3.12) solved for the drawworks input power needed to reach `speed` with the load Ws, W.
inline double RequiredInputPower(double speed, double efficiency, double submerged_weight) {
  return speed * submerged_weight / efficiency;
}

}  // namespace derrick::model
