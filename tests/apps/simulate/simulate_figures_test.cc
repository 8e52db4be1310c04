#include "simulate/simulate_figures.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/units/units.h"

// The figures `derrick simulate` draws for a request, from hand-made logs: what they add to the
// signals a request names (limits, a second axis, errors, a zoom), checked on the PlotSpecs.

namespace derrick::app {
namespace {

using loop::CaseResult;

// One case whose log holds `names` (in `units`) over 0 ... 2 s at 1 ms, each from value(name, t).
CaseResult CaseOf(const std::vector<std::string>& names, const std::vector<std::string>& units,
                  const std::function<double(const std::string&, double)>& value) {
  CaseResult r;
  r.label = "case";
  r.log.Reset(names, units, 2001);
  std::vector<double> row(names.size());
  for (int k = 0; k <= 2000; ++k) {
    const double t = 1e-3 * k;
    for (size_t i = 0; i < names.size(); ++i) row[i] = value(names[i], t);
    r.log.Append(t, row.data());
  }
  return r;
}

const PlotSeries* Find(const PlotSpec& ps, const std::string& label_start) {
  for (const PlotSeries& s : ps.series) {
    if (s.label.rfind(label_start, 0) == 0) return &s;
  }
  return nullptr;
}

TEST_CASE("simulate figures: the WOB limiter's limit and the autonomous set-point drawn on a WOB figure, in its unit",
          "[app][simulate]") {
  SimulateSpec spec;
  spec.supervision.enabled = true;
  spec.supervision.wob_limiter = "rpm_then_rop";
  spec.supervision.wob_max = 650 * units::kPoundForce;
  const std::vector<CaseResult> cases = {CaseOf({"wob"}, {"N"}, [](const std::string&, double t) { return 3000 * t; })};
  const PlotRequest p{"wob", "weight on bit (limit 650 lb)", {"wob"}, "lbf", false};
  std::vector<SimulateFigure> f = SimulateFigures(spec, p, cases);
  REQUIRE(f.size() == 1);
  CHECK(f[0].base == "wob");
  const PlotSeries* limit = Find(f[0].spec, "WOB limit");
  REQUIRE(limit != nullptr);
  CHECK(limit->label.find("650 lbf") != std::string::npos);
  CHECK(limit->dashed);
  REQUIRE(limit->y.size() == 2);
  CHECK(limit->y[0] == Approx(650.0));
  CHECK(limit->y[1] == Approx(650.0));
  CHECK(limit->x == std::vector<double>{0.0, 2.0});
  CHECK(Find(f[0].spec, "WOB set-point") == nullptr);

  spec.supervision.wob_limiter = "none";
  spec.supervision.autonomous = "wob2";
  spec.supervision.wob_setpoint = 50 * units::kPoundForce;
  f = SimulateFigures(spec, p, cases);
  CHECK(Find(f[0].spec, "WOB limit") == nullptr);
  const PlotSeries* setpoint = Find(f[0].spec, "WOB set-point");
  REQUIRE(setpoint != nullptr);
  CHECK(setpoint->y.front() == Approx(50.0));

  spec.supervision.enabled = false;  // no supervisor: nothing it would hold the WOB to
  f = SimulateFigures(spec, p, cases);
  CHECK(f[0].spec.series.size() == 1);
}

TEST_CASE("simulate figures: WOB and bit torque on two axes, each labelled with its unit", "[app][simulate]") {
  const std::vector<CaseResult> cases = {
      CaseOf({"wob", "bit_torque"}, {"N", "N.m"}, [](const std::string& n, double t) { return n == "wob" ? 0.0 : t; })};
  const std::vector<SimulateFigure> f =
      SimulateFigures(SimulateSpec{}, PlotRequest{"wob_tob", "WOB and TOB", {"wob", "bit_torque"}, "", false}, cases);
  REQUIRE(f.size() == 1);
  const PlotSpec& ps = f[0].spec;
  CHECK(ps.y_label == "wob [N]");
  CHECK(ps.y2_label == "bit_torque [N.m]");
  CHECK(Find(ps, "wob")->axis == PlotAxis::kY1);
  CHECK(Find(ps, "bit_torque")->axis == PlotAxis::kY2);
}

TEST_CASE("simulate figures: a command dashed over the torque that follows it, their difference below",
          "[app][simulate]") {
  const std::vector<CaseResult> cases = {CaseOf({"motor_torque", "drawworks_command"}, {"N.m", "N.m"},
                                                [](const std::string& n, double t) { return n == "motor_torque" ? t : t + 0.01; })};
  const std::vector<SimulateFigure> f = SimulateFigures(
      SimulateSpec{}, PlotRequest{"motor_torque", "torque", {"motor_torque", "drawworks_command"}, "N.m", false}, cases);
  REQUIRE(f.size() == 1);
  const PlotSpec& ps = f[0].spec;
  CHECK_FALSE(Find(ps, "motor_torque")->dashed);
  CHECK(Find(ps, "drawworks_command")->dashed);
  const PlotSeries* error = Find(ps, "error drawworks_command - motor_torque");
  REQUIRE(error != nullptr);
  CHECK(error->axis == PlotAxis::kLower);
  CHECK(error->y[1000] == Approx(0.01));
  CHECK(ps.lower_label == "error [N.m]");
}

TEST_CASE("simulate figures: the friction phase on a fixed scale with its phases named", "[app][simulate]") {
  const std::vector<CaseResult> cases = {CaseOf({"friction_phase"}, {"1"}, [](const std::string&, double) { return 2.0; })};
  const std::vector<SimulateFigure> f =
      SimulateFigures(SimulateSpec{}, PlotRequest{"friction_phase", "phases", {"friction_phase"}, "", false}, cases);
  REQUIRE(f.size() == 1);
  REQUIRE(f[0].spec.y_range.has_value());
  CHECK(f[0].spec.y_range->first < 0.0);
  CHECK(f[0].spec.y_range->second > 2.0);
  CHECK(f[0].spec.y_label.find("stick") != std::string::npos);
  CHECK(f[0].spec.y_label.find("slip") != std::string::npos);
}

TEST_CASE("simulate figures: a zoom from 0.5 s where a start-up spike sets the scale, none after a step",
          "[app][simulate]") {
  const PlotRequest p{"torques", "friction torques", {"applied_torque", "static_friction"}, "N.m", false};
  // A 9000 N.m spike in the first 0.1 s, then about 65 N.m and 82 N.m.
  const std::vector<CaseResult> spike = {CaseOf({"applied_torque", "static_friction"}, {"N.m", "N.m"},
                                                [](const std::string& n, double t) {
                                                  if (n == "static_friction") return 82.0;
                                                  return t < 0.1 ? 9000.0 * std::sin(M_PI * t / 0.1) : 65.0 + t;
                                                })};
  std::vector<SimulateFigure> f = SimulateFigures(SimulateSpec{}, p, spike);
  REQUIRE(f.size() == 2);
  CHECK(f[1].base == "torques_steady");
  CHECK(f[1].spec.title.find("from t = 0.5 s") != std::string::npos);
  for (const PlotSeries& s : f[1].spec.series) {
    CHECK(s.x.front() == Approx(0.5));
    CHECK(*std::max_element(s.y.begin(), s.y.end()) < 100.0);
  }
  CHECK(Find(f[0].spec, "static_friction")->dashed);  // the limit over the dynamic friction equal to it

  // A step to a level that then holds: the level sets the scale, there is nothing to zoom on.
  const std::vector<CaseResult> step = {CaseOf({"applied_torque", "static_friction"}, {"N.m", "N.m"},
                                               [](const std::string&, double t) { return t < 0.1 ? 0.0 : 65.0 + 0.1 * t; })};
  f = SimulateFigures(SimulateSpec{}, p, step);
  CHECK(f.size() == 1);
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

TEST_CASE("simulate figures: every case's ISE on one axis per closed loop, none for a single case", "[app][simulate]") {
  const auto zero = [](const std::string&, double) { return 0.0; };
  std::vector<CaseResult> cases = {CaseOf({"hook_speed"}, {"m/s"}, zero), CaseOf({"hook_speed"}, {"m/s"}, zero)};
  cases[0].label = "CPID", cases[1].label = "SMC";
  for (CaseResult& r : cases) r.has_hoist = true;
  cases[0].hoist.ise = 4e-9, cases[1].hoist.ise = 2e-7;
  CHECK(CaseMeasureFigures({cases[0]}, {false}).empty());
  const std::vector<SimulateFigure> f = CaseMeasureFigures(cases, {false, false});
  REQUIRE(f.size() == 1);  // no top-drive loop in these cases
  CHECK(f[0].base == kHookIseByCaseFile);
  CHECK(f[0].spec.x_tick_labels == std::vector<std::string>{"CPID", "SMC"});
  REQUIRE(f[0].spec.series.size() == 1);
  CHECK(f[0].spec.series[0].y == std::vector<double>{4e-9, 2e-7});
  CHECK(f[0].spec.log_y);  // five decades between the best controller and the worst in Table 9.1
  cases[0].hoist.ise = 0.0;  // a zero ISE cannot go on a log axis
  CHECK_FALSE(CaseMeasureFigures(cases, {false, false})[0].spec.log_y);
  // A case that left the rig's envelope is drawn apart: its ISE is no good ISE.
  cases[0].hoist.ise = 4e-9;
  const PlotSpec marked = CaseMeasureFigures(cases, {false, true})[0].spec;
  REQUIRE(marked.series.size() == 2);
  CHECK(marked.series[0].y[0] == 4e-9);
  CHECK(std::isnan(marked.series[0].y[1]));
  CHECK(std::isnan(marked.series[1].y[0]));
  CHECK(marked.series[1].y[1] == 2e-7);
  CHECK(marked.series[1].label.find("outside the rig's envelope") != std::string::npos);
  CHECK(marked.log_y);
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

TEST_CASE("simulate figures: three or more overlaid cases get their tracking errors in one panel each, with their RMS",
          "[app][simulate]") {
  const PlotRequest p{"hook_speed", "hook speed", {"hook_speed"}, "", true};
  std::vector<CaseResult> cases;
  for (double offset : {0.0, 0.1, -0.3}) {
    cases.push_back(CaseOf({"hook_speed", "hook_speed_reference"}, {"m/s", "m/s"}, [offset](const std::string& n, double t) {
      return n == "hook_speed_reference" ? 1.0 : 1.0 - offset * t;  // error = offset * t
    }));
  }
  cases[0].label = "CPID", cases[1].label = "ADRC", cases[2].label = "FEL1";
  const std::vector<SimulateFigure> f = SimulateFigures(SimulateSpec{}, p, cases);
  const auto panels = std::find_if(f.begin(), f.end(), [](const SimulateFigure& s) { return s.base == "hook_speed_error_by_case"; });
  REQUIRE(panels != f.end());
  // Each panel on its own scale, its RMS beside its name: |offset| times the RMS of t over 0 ... 2 s.
  CHECK(panels->spec.panel_own_y_range);
  REQUIRE(panels->spec.panel_labels.size() == 3);
  double mean_t2 = 0.0;
  for (int k = 0; k <= 2000; ++k) mean_t2 += 1e-6 * k * k / 2001.0;
  const std::vector<std::string> names = {"CPID", "ADRC", "FEL1"};
  const std::vector<double> offsets = {0.0, 0.1, 0.3};
  for (size_t i = 0; i < 3; ++i) {
    const std::string& label = panels->spec.panel_labels[i];
    const std::string head = names[i] + "\nRMS (whole run)\n";
    REQUIRE(label.rfind(head, 0) == 0);
    CHECK(std::stod(label.substr(head.size())) == Approx(offsets[i] * std::sqrt(mean_t2)).margin(1e-12).epsilon(5e-3));
  }
  REQUIRE(panels->spec.series.size() == 3);
  for (size_t i = 0; i < 3; ++i) {
    const PlotSeries& s = panels->spec.series[i];
    CHECK(s.panel == i);
    CHECK(s.axis == PlotAxis::kY1);
    CHECK(s.y.back() == Approx(std::vector<double>{0.0, 0.1, -0.3}[i] * 2.0));  // reference - signal at 2 s
  }
  // The colours are the overlay's, case by case, and a thesis controller's by its name wherever it
  // stands in the job: FEL1 orange at index 2 and at index 0.
  const auto overlay = std::find_if(f.begin(), f.end(), [](const SimulateFigure& s) { return s.base == "hook_speed"; });
  REQUIRE(overlay != f.end());
  for (size_t i = 0; i < 3; ++i) CHECK(Find(overlay->spec, cases[i].label)->colour == panels->spec.series[i].colour);
  CHECK(Find(overlay->spec, "FEL1")->colour == PlotColour::kOrange);
  CHECK(Find(overlay->spec, "CPID")->colour == PlotColour::kBlue);
  std::vector<CaseResult> reordered = {cases[2], cases[0], cases[1]};
  const std::vector<SimulateFigure> r = SimulateFigures(SimulateSpec{}, p, reordered);
  const auto again = std::find_if(r.begin(), r.end(), [](const SimulateFigure& s) { return s.base == "hook_speed"; });
  REQUIRE(again != r.end());
  CHECK(Find(again->spec, "FEL1")->colour == PlotColour::kOrange);
  CHECK(Find(again->spec, "ADRC")->colour == PlotColour::kRed);
  // Two cases: the overlay alone shows them; no panels.
  cases.pop_back();
  const std::vector<SimulateFigure> two = SimulateFigures(SimulateSpec{}, p, cases);
  CHECK(std::none_of(two.begin(), two.end(), [](const SimulateFigure& s) { return s.base == "hook_speed_error_by_case"; }));
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

TEST_CASE("simulate figures: the drawworks' maximum hook speed drawn where a run went past it, on that side only",
          "[app][simulate]") {
  SimulateSpec spec;
  const double limit = spec.rig.params.max_hook_speed;  // m/s
  REQUIRE(limit > 0.0);
  const PlotRequest p{"hook_speed", "hook speed", {"hook_speed"}, "", false};
  const auto past = std::vector<CaseResult>{
      CaseOf({"hook_speed"}, {"m/s"}, [limit](const std::string&, double t) { return 1.5 * limit * std::sin(t); })};
  const std::vector<SimulateFigure> f = SimulateFigures(spec, p, past);
  REQUIRE(!f.empty());
  const PlotSeries* level = Find(f[0].spec, "the drawworks' maximum (max_hook_speed; flagged beyond 1.1x)");
  REQUIRE(level != nullptr);
  CHECK(level->y == std::vector<double>{limit, limit});
  CHECK(level->colour == PlotColour::kGrey);
  int count = 0;
  for (const PlotSeries& s : f[0].spec.series) count += s.label.rfind("the drawworks' maximum", 0) == 0;
  CHECK(count == 1);  // sin(t) >= 0 on 0 ... 2 s: the lower side was not passed
  const auto within = std::vector<CaseResult>{
      CaseOf({"hook_speed"}, {"m/s"}, [limit](const std::string&, double t) { return 0.5 * limit * std::sin(t); })};
  CHECK(Find(SimulateFigures(spec, p, within)[0].spec, "the drawworks' maximum") == nullptr);
}

TEST_CASE("simulate figures: the overspeed limit an emergency stop tripped on drawn beside the envelope, on the hook's side",
          "[app][simulate][estop]") {
  SimulateSpec spec;
  spec.faults.stops.overspeed_limit = 2.0;  // m/s
  const PlotRequest p{"hook_speed", "hook speed", {"hook_speed"}, "", false};
  // Hoisting (v < 0, + down) past -2 m/s at t = 1 s, where the chart trips on the overspeed.
  std::vector<CaseResult> tripped{CaseOf({"hook_speed"}, {"m/s"}, [](const std::string&, double t) { return -2.5 * t; })};
  tripped[0].transitions.push_back({"emergency_stops", 1.0, "normal", "category_2", "hook overspeed"});
  const std::vector<SimulateFigure> f = SimulateFigures(spec, p, tripped);
  const PlotSeries* level = Find(f[0].spec, "overspeed trip limit");
  REQUIRE(level != nullptr);
  CHECK(level->y == std::vector<double>{-2.0, -2.0});
  CHECK(level->colour == PlotColour::kBlack);
  // A stop for another cause: the overspeed threshold is not what it is about.
  tripped[0].transitions.back().cause = "emergency pushbutton";
  CHECK(Find(SimulateFigures(spec, p, tripped)[0].spec, "overspeed trip limit") == nullptr);
}

}  // namespace
}  // namespace derrick::app
