#include "derrick/control/stick_slip_mitigation.h"

#include <algorithm>
#include <limits>
#include <string>

namespace derrick::control {

double StickSlipSeverity(std::span<const double> bit_speed) {
  if (bit_speed.empty()) throw InputError("stick-slip severity: the window of bit-speed samples is empty");
  double lo = bit_speed[0], hi = bit_speed[0], sum = 0.0;
  for (size_t i = 0; i < bit_speed.size(); ++i) {
    const double w = bit_speed[i];
    if (!std::isfinite(w)) {
      throw InputError("stick-slip severity: bit-speed sample " + std::to_string(i) + " is not finite");
    }
    lo = std::min(lo, w);
    hi = std::max(hi, w);
    sum += w;
  }
  const double mean = sum / static_cast<double>(bit_speed.size());
  if (!(mean > 0.0)) return std::numeric_limits<double>::infinity();
  return (hi - lo) / (2.0 * mean);
}

}  // namespace derrick::control
