#pragma once

// What an emergency stop did, read from a case's log: when the chart tripped and why, how long and
// how far the hook took to come to rest, the deceleration on the way, and whether the hook stayed
// inside the rig's travel limits (TTL ≤ x ≤ DTL, 6.2). The numbers a drilling engineer checks a
// stop sequence by, against the rig's limits.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "derrick/sim/signal_log.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

struct StopAnalysis {
  double trigger_time = 0;   ///< s, the chart's first transition out of normal
  /// s, the first transition to a category that takes the torque away (Cat 2 brake only, Cat 0);
  /// NaN when none did (a soft trip or Cat 2 keeps the loop in control).
  double torque_off_time = NAN;
  std::string category;      ///< the category it went to (the most severe one reached is `final_category`)
  std::string final_category;
  std::string cause;         ///< the condition that tripped it
  double speed_at_trigger = 0;     ///< m/s, positive down
  double position_at_trigger = 0;  ///< m
  bool came_to_rest = false;       ///< |v| ≤ standstill from some time to the end of the run
  double rest_time = NAN;          ///< s after the trigger; NaN unless came_to_rest
  double stopping_distance = NAN;  ///< m travelled from the trigger to rest (the largest excursion when no rest)
  /// m, the largest |x − x_trigger| from the trigger to rest (to the end when no rest): a hook that
  /// overshoots and settles back has a stopping distance below how far it went.
  double peak_excursion = 0;
  /// The chart's later transitions (escalations, e.g. Cat 2 -> Cat 2 brake only), in order.
  std::vector<supervisor::TransitionRecord> escalations;
  double peak_deceleration = 0;    ///< m/s², the largest |dv/dt| after the trigger, from the logged rows
  double min_position = 0, max_position = 0;  ///< m over the whole run
  double top_limit = -std::numeric_limits<double>::infinity();   ///< TTL, m
  double bottom_limit = std::numeric_limits<double>::infinity();  ///< DTL, m
  /// m from the trigger position to the limit the hook was moving towards (infinite without stations).
  double distance_to_limit = std::numeric_limits<double>::infinity();
  bool within_travel_limits = true;
  /// N, the smallest hook_load_reading after the trigger (the load cell's reading: the true line
  /// pull unless the load cell is the frozen sensor; NaN when not logged). Below zero the model's
  /// rigid lines pushed the hook: a real rig's lines would slacken there.
  double min_line_pull = NAN;
  /// s after the trigger until the top drive is at rest (|ω| ≤ 0.1 rad/s to the end); NaN when it
  /// is not logged or does not come to rest.
  double top_drive_rest_time = NAN;
};

/// The stop of a case, or nothing when its chart never left normal. `standstill` in m/s; the
/// limits TTL and DTL in m (infinite: no stations).
std::optional<StopAnalysis> AnalyseStop(const sim::SignalLog& log,
                                        const std::vector<supervisor::TransitionRecord>& transitions,
                                        double standstill, double top_limit, double bottom_limit);

}  // namespace derrick::loop
