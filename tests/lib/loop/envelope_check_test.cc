// The rig's envelope after a simulation (issue 13, item 14): what leaves it is said, what stays
// inside is not.

#include "derrick/loop/envelope_check.h"

#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/model/rig_params.h"

namespace derrick::loop {
namespace {

sim::SignalLog Log(double top_drive_speed, double hook_speed, double hook_position, double command, int saturated_rows) {
  sim::SignalLog log;
  log.Reset({"top_drive_speed", "hook_speed", "hook_position", "top_drive_command"}, {"rad/s", "m/s", "m", "N.m"}, 10);
  for (int k = 0; k < 10; ++k) {
    const double u = k < saturated_rows ? command : 0.0;
    const double row[] = {k == 5 ? top_drive_speed : 0.0, k == 5 ? hook_speed : 0.0, k == 5 ? hook_position : 0.0, u};
    log.Append(0.1 * k, row);
  }
  return log;
}

TEST_CASE("EnvelopeWarnings names each way out of the rig's envelope, and nothing inside it", "[simulate][envelope]") {
  const model::RigParams rig = model::FieldRig();  // 220 rpm, 120 ft/min, TTL -99.5 ft, 1e5 N.m
  CHECK(EnvelopeWarnings(Log(0.63, 0.2, -10.0, -1e5, 5), rig, "ok").empty());  // half the run at the limit is not "most"
  // 1.05 x the rating is an overshoot, not an overspeed.
  CHECK(EnvelopeWarnings(Log(1.05 * rig.max_rotary_speed, 1.05 * rig.max_hook_speed, -10.0, 0, 0), rig, "ok").empty());

  const std::vector<std::string> w = EnvelopeWarnings(Log(-58.8, 34.0, -40.0, -1e5, 9), rig, "PI");
  REQUIRE(w.size() == 4);
  CHECK_THAT(w[0], Catch::StartsWith("PI: the hook reached 34 m/s") && Catch::Contains("max_hook_speed"));
  CHECK_THAT(w[1], Catch::Contains("the top drive reached 58.8 rad/s") && Catch::Contains("561.5 rpm"));
  CHECK_THAT(w[2], Catch::Contains("above the top travel limit") && Catch::Contains("beyond the derrick"));
  CHECK_THAT(w[3], Catch::Contains("top_drive_command sat at its limit") && Catch::Contains("90 % of the run"));
}

TEST_CASE("EnvelopeWarnings judges the commands before an emergency stop only", "[simulate][envelope][estop]") {
  const model::RigParams rig = model::FieldRig();
  // The command at its limit on rows 0-8 of 10 (t = 0 ... 0.8 s).
  const sim::SignalLog log = Log(0.63, 0.2, -10.0, -1e5, 9);
  // A stop at t = 0: no row before it, nothing to judge.
  CHECK(EnvelopeWarnings(log, rig, "stop", 0.0).empty());
  // A stop at 0.45 s: rows 0-4, all at the limit, and the warning says so.
  const std::vector<std::string> w = EnvelopeWarnings(log, rig, "stop", 0.45);
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("100 % of the run before the emergency stop"));
}

}  // namespace
}  // namespace derrick::loop
