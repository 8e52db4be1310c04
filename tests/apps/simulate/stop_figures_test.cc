#include "simulate/stop_report.h"

#include <algorithm>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/units/units.h"

// The stop figures draw the threshold a stop tripped on beside the signal that crossed it (the
// overload stop's torque panel showed the torque jump with no limit to read it against), and only
// then: from a hand-made log and stop, checked on the PlotSpecs.

namespace derrick::app {
namespace {

// A top drive that stops 1 s after a trigger at 1 s, its torque 75 kN.m after it.
loop::CaseResult TopDriveStop() {
  loop::CaseResult r;
  r.log.Reset({"hook_speed", "hook_position", "top_drive_speed", "top_drive_torque"}, {"m/s", "m", "rad/s", "N.m"}, 3001);
  for (int k = 0; k <= 3000; ++k) {
    const double t = 1e-3 * k;
    const double row[] = {0.0, 0.0, t < 1.0 ? 10.0 : std::max(0.0, 10.0 * (2.0 - t)), t < 1.0 ? 5e3 : 7.5e4};
    r.log.Append(t, row);
  }
  return r;
}

loop::StopAnalysis StopOn(const std::string& cause) {
  loop::StopAnalysis s;
  s.trigger_time = 1.0;
  s.cause = cause;
  s.category = s.final_category = "category_2";
  s.came_to_rest = true;
  s.rest_time = 0.01;
  s.stopping_distance = 0.0;
  s.top_drive_rest_time = 1.0;
  return s;
}

const PlotSeries* Labelled(const std::vector<SimulateFigure>& figures, const std::string& base, const std::string& start) {
  for (const SimulateFigure& f : figures) {
    if (f.base != base) continue;
    for (const PlotSeries& s : f.spec.series) {
      if (s.label.rfind(start, 0) == 0) return &s;
    }
  }
  return nullptr;
}

TEST_CASE("stop figures: the top-drive torque limit drawn in the torque panel of a stop that tripped on it, not otherwise",
          "[app][simulate][estop]") {
  SimulateSpec spec;
  spec.faults.stops.topdrive_torque_limit = 6e4;  // N.m
  const loop::CaseResult r = TopDriveStop();
  const std::vector<SimulateFigure> tripped = StopFigures(spec, r, StopOn("topdrive torque above limit"));
  const PlotSeries* limit = Labelled(tripped, "emergency_stop_top_drive", "top-drive torque limit");
  REQUIRE(limit != nullptr);
  CHECK(limit->label == "top-drive torque limit (60 kN.m)");
  CHECK(limit->axis == PlotAxis::kLower);  // with the torque, in kN.m
  CHECK(limit->y == std::vector<double>{60.0, 60.0});
  CHECK(limit->dashed);
  // A stop by the pushbutton: the torque limit is not what it is about.
  const std::vector<SimulateFigure> button = StopFigures(spec, r, StopOn("emergency pushbutton"));
  CHECK(Labelled(button, "emergency_stop_top_drive", "top-drive torque limit") == nullptr);
  CHECK(Labelled(button, "emergency_stop_top_drive", "top-drive motor torque") != nullptr);
}

TEST_CASE("stop figures: the drawworks' maximum speed drawn in the hook-speed panel where the hook went past it",
          "[app][simulate][estop]") {
  SimulateSpec spec;
  const double max_speed = spec.rig.params.max_hook_speed;  // m/s
  REQUIRE(max_speed > 0.0);
  loop::CaseResult r = TopDriveStop();
  const std::vector<SimulateFigure> within = StopFigures(spec, r, StopOn("emergency pushbutton"));
  CHECK(Labelled(within, "emergency_stop", "the drawworks' maximum") == nullptr);
  // The hook lowered at twice the maximum after the trigger (+ down).
  loop::CaseResult past;
  past.log.Reset({"hook_speed", "hook_position", "top_drive_speed", "top_drive_torque"}, {"m/s", "m", "rad/s", "N.m"}, 3001);
  for (size_t k = 0; k < r.log.rows(); ++k) {
    const double row[] = {k > 1000 ? 2.0 * max_speed : 0.0, 0.0, r.log.Column("top_drive_speed")[k],
                          r.log.Column("top_drive_torque")[k]};
    past.log.Append(r.log.time()[k], row);
  }
  const std::vector<SimulateFigure> figures = StopFigures(spec, past, StopOn("emergency pushbutton"));
  const PlotSeries* line = Labelled(figures, "emergency_stop", "the drawworks' maximum");
  REQUIRE(line != nullptr);
  CHECK(line->y[0] == Approx(max_speed / units::kFeetPerMinute).epsilon(1e-12));  // in the panel's ft/min
  CHECK(line->colour == PlotColour::kGrey);
}

}  // namespace
}  // namespace derrick::app
