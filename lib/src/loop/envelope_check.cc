#include "derrick/loop/envelope_check.h"

#include <algorithm>
#include <cmath>

#include "derrick/number_format.h"

namespace derrick::loop {

std::vector<std::string> EnvelopeWarnings(const sim::SignalLog& log, const model::RigParams& rig, const std::string& label,
                                          double commands_until) {
  std::vector<std::string> warnings;
  auto peak = [&](const std::string& name) {
    double m = 0;
    for (double v : log.Column(name)) m = std::max(m, std::abs(v));
    return m;
  };
  if (log.Find("hook_speed") >= 0 && peak("hook_speed") > kOverspeedFactor * rig.max_hook_speed) {
    warnings.push_back(label + ": the hook reached " + FormatNumber(peak("hook_speed"), 4) + " m/s (" +
                       FormatNumber(peak("hook_speed") / (0.3048 / 60), 4) + " ft/min), beyond the drawworks' maximum " +
                       FormatNumber(rig.max_hook_speed, 4) + " m/s (max_hook_speed)");
  }
  if (log.Find("top_drive_speed") >= 0 && peak("top_drive_speed") > kOverspeedFactor * rig.max_rotary_speed) {
    warnings.push_back(label + ": the top drive reached " + FormatNumber(peak("top_drive_speed"), 4) + " rad/s (" +
                       FormatNumber(peak("top_drive_speed") / 0.10471975511965977, 4) +
                       " rpm), beyond its maximum " + FormatNumber(rig.max_rotary_speed, 4) + " rad/s (max_rotary_speed)");
  }
  if (log.Find("hook_position") >= 0) {
    const std::vector<double>& x = log.Column("hook_position");
    const double highest = *std::min_element(x.begin(), x.end());  // x is positive down
    if (highest < rig.top_travel_limit) {
      warnings.push_back(label + ": the hook rose to x = " + FormatNumber(highest, 4) + " m, above the top travel limit " +
                         FormatNumber(rig.top_travel_limit, 4) + " m (TTL): beyond the derrick");
    }
  }
  for (const auto& [name, limit] : {std::pair<std::string, double>{"drawworks_command", rig.drawworks_torque_max},
                                    std::pair<std::string, double>{"top_drive_command", rig.top_drive_torque_max}}) {
    if (log.Find(name) < 0) continue;
    const std::vector<double>& u = log.Column(name);
    const double at_limit = 0.999 * limit;  // a copy: clang 14 cannot capture a structured binding
    size_t rows = 0, saturated = 0;
    for (size_t k = 0; k < u.size() && log.time()[k] < commands_until; ++k, ++rows) saturated += std::abs(u[k]) >= at_limit;
    const double fraction = rows == 0 ? 0.0 : static_cast<double>(saturated) / static_cast<double>(rows);
    if (fraction > 0.5) {
      warnings.push_back(label + ": " + name + " sat at its limit " + FormatNumber(limit, 4) + " N.m for " +
                         FormatNumber(100.0 * fraction, 3) + " % of the run" + (std::isfinite(commands_until) ? " before the emergency stop" : "") +
                             ": the loop has lost control authority");
    }
  }
  return warnings;
}

}  // namespace derrick::loop
