// What AnalyseStop reads from a case's log (the figures a stop is checked by, 6.4 / 10.2.4): on a
// hand-made log whose numbers are known by construction.

#include "derrick/loop/stop_analysis.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

namespace derrick::loop {
namespace {

// A hook moving down at 0.1 m/s until t = 1 s (the trigger), then overshooting: x − x(1) =
// 0.05·sin(π(t − 1)) for t in [1, 2] (up to 0.05 m at 1.5 s, back to 0 at 2 s) and at rest after,
// so its stopping distance is 0 but it went 0.05 m.
sim::SignalLog OvershootLog() {
  sim::SignalLog log;
  const int rows = 301;
  log.Reset({"hook_position", "hook_speed"}, {"m", "m/s"}, rows);
  for (int k = 0; k < rows; ++k) {
    const double t = 0.01 * k;
    double x = 0.0, v = 0.0;
    if (t < 1.0) {
      x = 0.1 * (t - 1.0);
      v = 0.1;
    } else if (t < 2.0) {
      x = 0.05 * std::sin(M_PI * (t - 1.0));
      v = 0.05 * M_PI * std::cos(M_PI * (t - 1.0));
    }
    const double values[2] = {x, v};
    log.Append(t, values);
  }
  return log;
}

TEST_CASE("a stop that overshoots and settles back: stopping distance, peak excursion, escalations", "[stop]") {
  const std::vector<supervisor::TransitionRecord> transitions = {
      {"travel_stations", 0.5, "a", "b", "passed"},
      {"emergency_stops", 1.0, "normal", "category_2", "hook load below minimum"},
      {"emergency_stops", 1.4, "category_2", "category_2_brake_only", "hook overspeed"}};
  const std::optional<StopAnalysis> s = AnalyseStop(OvershootLog(), transitions, 1e-3, -10.0, 10.0);
  REQUIRE(s);
  CHECK(s->trigger_time == 1.0);
  CHECK(s->category == "category_2");
  CHECK(s->final_category == "category_2_brake_only");
  CHECK(s->torque_off_time == 1.4);
  REQUIRE(s->escalations.size() == 1);
  CHECK(s->escalations[0].time_s == 1.4);
  CHECK(s->escalations[0].cause == "hook overspeed");
  REQUIRE(s->came_to_rest);
  // At rest from the first row with |v| <= 1e-3 m/s to the end: t = 2.00 (v = -0.157 at 1.99).
  CHECK(s->rest_time == Approx(1.0).margin(1e-9));
  CHECK(s->stopping_distance == Approx(0.0).margin(1e-12));
  // The sine's crest at t = 1.5 s, which the 10-ms rows hit exactly.
  CHECK(s->peak_excursion == Approx(0.05).epsilon(1e-12));
  CHECK(s->within_travel_limits);
}

TEST_CASE("no stop when the chart never leaves normal", "[stop]") {
  CHECK_FALSE(AnalyseStop(OvershootLog(), {{"emergency_stops", 1.0, "category_2", "normal", "reset"}}, 1e-3, -10, 10));
}

}  // namespace
}  // namespace derrick::loop
