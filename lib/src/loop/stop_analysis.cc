#include "derrick/loop/stop_analysis.h"

#include <algorithm>
#include <cmath>

namespace derrick::loop {
namespace {
constexpr double kTopDriveStandstill = 0.1;  // rad/s, about 1 rpm

// The first row from `from` on after which every row is within ±standstill; `v.size()` when none.
size_t RestRow(const std::vector<double>& v, size_t from, double standstill) {
  size_t rest = v.size();
  for (size_t k = v.size(); k-- > from;) {
    if (std::abs(v[k]) > standstill) break;
    rest = k;
  }
  return rest;
}
}  // namespace

std::optional<StopAnalysis> AnalyseStop(const sim::SignalLog& log,
                                        const std::vector<supervisor::TransitionRecord>& transitions,
                                        double standstill, double top_limit, double bottom_limit) {
  std::optional<StopAnalysis> found;
  for (const supervisor::TransitionRecord& r : transitions) {
    if (r.machine != "emergency_stops" || r.to == "normal") continue;
    if (!found) {
      found = StopAnalysis{};
      found->trigger_time = r.time_s;
      found->category = r.to;
      found->cause = r.cause;
    } else {
      found->escalations.push_back(r);
    }
    found->final_category = r.to;  // escalations come later in the chart's own log
    if (std::isnan(found->torque_off_time) && (r.to == "category_2_brake_only" || r.to == "category_0")) {
      found->torque_off_time = r.time_s;
    }
  }
  const int xi = log.Find("hook_position"), vi = log.Find("hook_speed");
  if (!found || xi < 0 || vi < 0 || log.rows() == 0) return found;
  StopAnalysis& s = *found;
  const std::vector<double>& t = log.time();
  const std::vector<double>& x = log.column(xi);
  const std::vector<double>& v = log.column(vi);
  const size_t n = t.size();
  size_t k0 = 0;
  while (k0 + 1 < n && t[k0] < s.trigger_time) ++k0;
  s.speed_at_trigger = v[k0];
  s.position_at_trigger = x[k0];
  const size_t rest = RestRow(v, k0, standstill);
  double excursion = 0.0;
  for (size_t k = k0; k < n; ++k) excursion = std::max(excursion, std::abs(x[k] - s.position_at_trigger));
  s.came_to_rest = rest < n;
  s.peak_excursion = 0.0;
  for (size_t k = k0; k < std::min(rest + 1, n); ++k) {
    s.peak_excursion = std::max(s.peak_excursion, std::abs(x[k] - s.position_at_trigger));
  }
  if (s.came_to_rest) {
    s.rest_time = t[rest] - s.trigger_time;
    s.stopping_distance = std::abs(x[rest] - s.position_at_trigger);
  } else {
    s.stopping_distance = excursion;
  }
  for (size_t k = k0 + 1; k < n; ++k) {
    const double dt = t[k] - t[k - 1];
    if (dt > 0) s.peak_deceleration = std::max(s.peak_deceleration, std::abs(v[k] - v[k - 1]) / dt);
  }
  if (const int li = log.Find("hook_load_reading"); li >= 0) {
    const std::vector<double>& load = log.column(li);
    s.min_line_pull = *std::min_element(load.begin() + static_cast<long>(k0), load.end());
  }
  if (const int wi = log.Find("top_drive_speed"); wi >= 0) {
    const size_t still = RestRow(log.column(wi), k0, kTopDriveStandstill);
    if (still < n) s.top_drive_rest_time = t[still] - s.trigger_time;
  }
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  s.min_position = *lo;
  s.max_position = *hi;
  s.top_limit = top_limit;
  s.bottom_limit = bottom_limit;
  // Up is negative: a hook moving up heads for TTL, one moving down for DTL.
  s.distance_to_limit = s.speed_at_trigger < 0 ? s.position_at_trigger - top_limit : bottom_limit - s.position_at_trigger;
  s.within_travel_limits = s.min_position >= top_limit && s.max_position <= bottom_limit;
  return found;
}

}  // namespace derrick::loop
