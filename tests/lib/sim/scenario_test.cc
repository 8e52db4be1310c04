// DESIGN.md §4: scenarios as data, with latched switches (the 9.1.2 hook-speed jump).

#include <cmath>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/sim/scenario.h"

namespace derrick::sim {
namespace {

TEST_CASE("a latched switch replaces a channel once its watch crosses, and stays", "[sim][scenario]") {
  Scenario s;
  s.Set("hook_speed", Signal::Constant(1.0));
  s.Set("rock", Signal::Ramp(0.0, 2.0, 0.0));
  s.AddSwitch({"hook_speed", "bit_speed", 3.0, true, Signal::Constant(100.0)});
  ScenarioPlayer player(s, {"top_speed", "bit_speed"});
  player.Evaluate(0.5);
  CHECK(player.value(0) == 1.0);
  CHECK(player.value(1) == Approx(1.0));
  double watched[2] = {10.0, 2.9};
  CHECK_FALSE(player.Watch(0.5, watched));
  watched[1] = 3.0;
  CHECK(player.Watch(0.6, watched));
  player.Evaluate(0.7);
  CHECK(player.value(0) == 100.0);
  watched[1] = 0.0;  // falling back below the threshold does not unlatch
  CHECK_FALSE(player.Watch(0.8, watched));
  player.Evaluate(0.9);
  CHECK(player.value(0) == 100.0);
  CHECK(player.switch_times()[0] == 0.6);
}

TEST_CASE("a falling switch triggers at or below its threshold", "[sim][scenario]") {
  Scenario s;
  s.Set("x", Signal::Constant(0.0));
  s.AddSwitch({"x", "w", 1.0, false, Signal::Constant(5.0)});
  ScenarioPlayer player(s, {"w"});
  double w = 2.0;
  CHECK_FALSE(player.Watch(0.0, &w));
  w = 1.0;
  CHECK(player.Watch(0.1, &w));
  player.Evaluate(0.2);
  CHECK(player.value(0) == 5.0);
  CHECK(std::isnan(ScenarioPlayer(s, {"w"}).switch_times()[0]));
}

TEST_CASE("a switch on an unknown channel or watch is an InputError", "[sim][scenario][errors]") {
  Scenario s;
  s.Set("x", Signal::Constant(0.0));
  s.AddSwitch({"y", "w", 1.0, true, Signal::Constant(5.0)});
  CHECK_THROWS_AS(ScenarioPlayer(s, {"w"}), InputError);
  Scenario t;
  t.Set("x", Signal::Constant(0.0));
  t.AddSwitch({"x", "v", 1.0, true, Signal::Constant(5.0)});
  CHECK_THROWS_WITH(ScenarioPlayer(t, {"w"}), Catch::Contains("cannot watch 'v'"));
}

}  // namespace
}  // namespace derrick::sim
