#include <catch2/catch.hpp>
#include <cmath>
#include <optional>

#include "derrick/loop/run_case.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/rig_params.h"
#include "derrick/sim/rk4_stability.h"

namespace derrick::loop {
namespace {

// The hoist's mud friction Kf (3.14) enters its speed as −Kf·v/M (M the equivalent mass of
// (3.18)): with Kf far above every other rate that mode is −Kf/M, and RK4's step limit on it is
// 2.7853·M/Kf, the bound a simulate job refuses a dt above.
TEST_CASE("the hoist's linearised step limit is the mud-friction mode -Kf/M", "[rk4][loop]") {
  SimulationSetup s;
  s.plant = "hoist";
  s.rig.params = model::RigPreset("field");
  s.rig.pipes = 100;
  s.rig.params.mud_friction = 1e12;
  s.initial_hook_position = -15.0;
  s.clock.dt = 1e-4;
  const auto plant = model::MakeHoistPlant<double>(s.rig.params, s.rig.pipes, false);
  double signals[6];
  plant.EvaluateSignals(plant.RestingState(s.initial_hook_position, 0.0), {}, signals);
  const double mass = signals[4];  // equivalent_mass, kg
  const std::optional<sim::Rk4ModeLimit> limit = CasePlantStepLimit(s, 2);
  REQUIRE(limit);
  CHECK(limit->mode.real() == Approx(-1e12 / mass).epsilon(1e-3));
  CHECK(limit->mode.imag() == 0.0);
  CHECK(limit->largest_step == Approx(2.785293563405 * mass / 1e12).epsilon(1e-3));

  // The field rig as given is integrated at the dt its jobs use; an identified plant is not checked.
  s.rig.params.mud_friction = model::RigPreset("field").mud_friction;
  CHECK(CasePlantStepLimit(s, 2)->largest_step == s.clock.dt);
  for (const char* plant_name : {"torsional", "drilling"}) {
    s.plant = plant_name;
    s.clock.dt = 1e-5;
    CHECK(CasePlantStepLimit(s, 10)->largest_step == s.clock.dt);
  }
  s.plant = "identified";
  CHECK_FALSE(CasePlantStepLimit(s, 2));
}

}  // namespace
}  // namespace derrick::loop
