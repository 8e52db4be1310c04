// The stick-slip safe region computed on the torsional model: the boundary found by bisection must
// separate sticking from not sticking, and a larger WOB must need at least as much rotary speed.

#include <cmath>
#include <string>

#include "rop/stick_slip_map.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

TEST_CASE("The stick-slip map: WOB rises with hook speed, and so does the minimum safe RPM", "[rop][safe_region]") {
  StickSlipMapSpec s;
  s.hook_speeds = {1.0, 2.5, 5.0};  // m/s: the 9.1.2 jump is to 1000 ft/min = 5.1 m/s
  s.duration = 12.0;
  const StickSlipMap map = ComputeStickSlipMap(s);
  for (const std::string& n : map.notes) WARN(n);
  REQUIRE(map.wob.size() == 3);
  for (size_t i = 0; i < map.wob.size(); ++i) {
    INFO("W = " << map.wob[i] << " N: N_min = " << map.min_speed[i] / 0.10471975511965977 << " rpm");
    if (i > 0) {
      // Sorted by WOB, the points come in the order of their hook speeds: WOB rises with it.
      CHECK(map.hook_speed[i] > map.hook_speed[i - 1]);
      CHECK(map.min_speed[i] >= map.min_speed[i - 1] * (1.0 - 1e-9));
    }
  }
  // The bracket is bisected 8 times: the boundary is known to (max − min)/2^8.
  CHECK(map.simulations == 3 * 2 + 3 * s.bisections);
  // The boundary separates the two: at the middle point's minimum speed the bit does not stick, one
  // bisection step below it, it does.
  const double resolution = (s.max_speed - s.min_speed) / std::pow(2.0, s.bisections);
  REQUIRE(map.min_speed[1] > s.min_speed + resolution);  // bisected, not at the bracket's end
  CHECK_FALSE(SticksAt(s, map.min_speed[1], map.hook_speed[1]));
  CHECK(SticksAt(s, map.min_speed[1] - resolution, map.hook_speed[1]));
}

}  // namespace
}  // namespace derrick::app
