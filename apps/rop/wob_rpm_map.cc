#include "rop/wob_rpm_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "derrick/model/rop_model.h"
#include "derrick/units/units.h"
#include "support/contour.h"
#include "support/number_format.h"

namespace derrick::app {
namespace {

// Fixed styles, the same in every map: contour levels take the colours no limit or mark uses, so
// that a dashed limit is never read as a level, nor the optimum as a limit.
constexpr std::array<PlotColour, 7> kLevelColours = {PlotColour::kBlue,   PlotColour::kGreen, PlotColour::kOrange,
                                                     PlotColour::kPurple, PlotColour::kPink,  PlotColour::kCyan,
                                                     PlotColour::kOlive};
constexpr PlotColour kBoxColour = PlotColour::kBlack, kTorqueColour = PlotColour::kRed,
                     kPowerColour = PlotColour::kGrey, kStickSlipColour = PlotColour::kBrown;

// A point of the map drawn large, in black, so it stands out from every line: the optimum a filled
// diamond, the logged operating point an open circle.
PlotSeries Mark(const std::string& label, double x, double y, PlotMarker marker) {
  PlotSeries s{label, {x}, {y}, "points"};
  s.colour = PlotColour::kBlack;
  s.marker = marker;
  s.marker_size = 2.5;
  return s;
}

}  // namespace

PlotSpec WobRpmMap(const std::string& title, const solvers::DrillingProblem& p, double wear,
                   std::pair<double, double> optimum, std::optional<std::pair<double, double>> logged) {
  const solvers::DrillingInterval& iv = p.intervals.front();
  const solvers::DrillingLimits& l = p.limits;
  const double d_in = iv.conditions.bit_diameter / units::kInch;
  // The map's box: the limits, with W above the bit's threshold (where f5 of (3.37) is defined) by
  // a thousandth of the way to max_wob (the job checked that max_wob is above it): a fixed 1e-3
  // klb/in put it above a max_wob of 20 N and left the map an empty box.
  const double threshold_wob = p.normals.threshold_klb_in * d_in * units::kKiloPoundForce;
  const double threshold = threshold_wob + 1e-3 * std::max(0.0, l.max_wob - threshold_wob);
  const double w_lo = std::max(l.min_wob, threshold);
  const double w_hi = l.max_wob, n_lo = std::max(l.min_rotary_speed, 0.02 * l.max_rotary_speed), n_hi = l.max_rotary_speed;
  constexpr int kCells = 80;
  // The tooth-wear rate's pole (W/d)max·d: a bit run is defined below it only.
  const double wear_pole = p.wear.max_wob_per_diameter * d_in * units::kKiloPoundForce;
  // The view reaches 4 % beyond the box, so that an optimum on its edge shows (W stays above the
  // threshold, N above zero); a limit fixed to one value (a motor's one rotary speed) 10 % of it
  // either side, where a box of no height made an empty view; and the logged operating point is in
  // view wherever the limits put it.
  const auto margin = [](double lo, double hi) { return hi > lo ? 0.04 * (hi - lo) : 0.1 * std::abs(hi); };
  double v_w_lo = std::max(threshold, w_lo - margin(w_lo, w_hi)), v_w_hi = w_hi + margin(w_lo, w_hi);
  double v_n_lo = std::max(0.01 * n_hi, n_lo - margin(n_lo, n_hi)), v_n_hi = n_hi + margin(n_lo, n_hi);
  if (logged) {
    v_w_lo = std::max(threshold, std::min(v_w_lo, logged->first - margin(w_lo, w_hi)));
    v_w_hi = std::max(v_w_hi, logged->first + margin(w_lo, w_hi));
    v_n_lo = std::max(0.01 * n_hi, std::min(v_n_lo, logged->second - margin(n_lo, n_hi)));
    v_n_hi = std::max(v_n_hi, logged->second + margin(n_lo, n_hi));
  }
  // WOB in klb as drillers quote it, unless the whole box is under 1 klb (a limiter's 650 lb, the
  // 100 N of a stick-slip study), where klb would print 0.025 ... 0.03.
  const bool klb = v_w_hi >= units::kKiloPoundForce;
  const double w_unit = klb ? units::kKiloPoundForce : units::kPoundForce;
  const std::string w_label = klb ? "klb" : "lbf";
  std::vector<double> w(kCells + 1), n(kCells + 1), w_shown(kCells + 1), n_rpm(kCells + 1);
  for (int i = 0; i <= kCells; ++i) {
    w[i] = v_w_lo + (v_w_hi - v_w_lo) * i / kCells, n[i] = v_n_lo + (v_n_hi - v_n_lo) * i / kCells;
    w_shown[i] = w[i] / w_unit, n_rpm[i] = n[i] / units::kRpm;
  }
  std::vector<std::vector<double>> rop(kCells + 1, std::vector<double>(kCells + 1)), torque = rop, power = rop, cost = rop;
  // A bit run at minimum cost per foot is read off cost contours (its optimum trades ROP for wear).
  const bool bit_run = p.objective == solvers::DrillingObjective::kMinCostPerFoot && p.intervals.size() == 1;
  for (int i = 0; i <= kCells; ++i) {
    for (int j = 0; j <= kCells; ++j) {
      model::BitConditions<double> x = iv.conditions;
      x.wob = w[i], x.rotary_speed = n[j], x.tooth_wear = wear;
      const double r = model::BourgoyneYoungRop(iv.coefficients, p.normals, x);
      rop[i][j] = r / units::kFeetPerHour;
      // The optimiser's own limit functions.
      torque[i][j] = solvers::TopDriveTorque(iv, l, r, n[j]);
      power[i][j] = solvers::DrawworksPower(l, w[i], r);
      if (bit_run && w[i] < 0.999 * wear_pole) {  // just short of the pole, where the rate is finite
        const double per_metre = model::CostPerMetre(p.costs, model::BitRunAt(iv.coefficients, p.normals, p.wear, x));
        cost[i][j] = std::isfinite(per_metre) && per_metre > 0 ? per_metre * units::kFoot : NAN;
      } else {
        cost[i][j] = NAN;
      }
    }
  }
  PlotSpec ps;
  ps.title = title;
  // The view is the grid's: padded autoscale ran the rpm axis to -50 and past the contours' end.
  ps.y_range = std::pair{v_n_lo / units::kRpm, v_n_hi / units::kRpm};
  ps.x_range = std::pair{v_w_lo / w_unit, v_w_hi / w_unit};  // the box's right edge was the frame
  ps.x_label = "WOB [" + w_label + "]";
  auto add_level = [&](PlotSeries c) {
    if (c.x.empty()) return;
    c.colour = kLevelColours[ps.series.size() % kLevelColours.size()];
    ps.series.push_back(std::move(c));
  };
  ps.y_label = "rotary speed [rpm]";
  if (bit_run) {
    // Cost per foot climbs steeply towards the wear limit: levels from 10 % below to three times the optimum's.
    double best = INFINITY;  // inside the box
    for (int i = 0; i <= kCells; ++i) {
      for (int j = 0; j <= kCells; ++j) {
        if (w[i] >= w_lo && w[i] <= w_hi && n[j] >= n_lo && n[j] <= n_hi && std::isfinite(cost[i][j])) {
          best = std::min(best, cost[i][j]);
        }
      }
    }
    // Levels a fixed fraction from the marked optimum's cost, from 2 % above to three times: how flat the
    // optimum is is what the map is read for (round levels between the grid's extremes left the
    // optimum, 153.5 $/ft, below the lowest drawn, 200). Where the box holds cheaper points than
    // the optimum (another limit, a stick-slip region, keeps it off them), levels below it too.
    model::BitConditions<double> at = iv.conditions;
    at.wob = optimum.first, at.rotary_speed = optimum.second, at.tooth_wear = wear;
    const double per_metre = model::CostPerMetre(p.costs, model::BitRunAt(iv.coefficients, p.normals, p.wear, at));
    const double base = std::isfinite(per_metre) && per_metre > 0 ? per_metre * units::kFoot : best;
    if (std::isfinite(base)) {
      // At most as many levels as level colours, so that no two share one.
      size_t drawn = 0;
      for (double change : {-0.1, -0.05, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0}) {
        const double level = base * (1.0 + change);
        if ((change < 0.0 && !(best < level)) || drawn == kLevelColours.size()) continue;
        ++drawn;
        add_level(ContourLine(w_shown, n_rpm, cost, level,
                              "cost " + FormatNumber(level, 4) + " $/ft (optimum " + (change > 0 ? "+" : "") +
                                  FormatNumber(100.0 * change, 3) + " %)"));
      }
    }
  } else {
    for (double level : RoundLevels(rop, 7)) {
      add_level(ContourLine(w_shown, n_rpm, rop, level, "ROP " + FormatNumber(level, 4) + " ft/h"));
    }
  }
  auto limit = [&](PlotSeries s, PlotColour colour) {
    if (s.x.empty()) return;
    s.dashed = true;
    s.colour = colour;
    ps.series.push_back(std::move(s));
  };
  {
    // The box of WOB and rotary-speed limits.
    const double a = w_lo / w_unit, b = w_hi / w_unit;
    const double c = n_lo / units::kRpm, d = n_hi / units::kRpm;
    limit({"WOB and rotary-speed limits", {a, b, b, a, a}, {c, c, d, d, c}}, kBoxColour);
  }
  if (bit_run) {
    // The tooth-wear law's pole (W/d)max·d: the bit run, and the cost contours, end there.
    if (wear_pole > v_w_lo && wear_pole < v_w_hi) {
      const double c = v_n_lo / units::kRpm, d = v_n_hi / units::kRpm;
      limit({"tooth-wear limit (W/d)max = " + FormatNumber(p.wear.max_wob_per_diameter, 3) + " klb/in: no bit run beyond",
             {wear_pole / w_unit, wear_pole / w_unit}, {c, d}},
            kPowerColour);
    }
  }
  if (l.max_torque > 0.0 && iv.rock_stiffness > 0.0) {
    limit(ContourLine(w_shown, n_rpm, torque, l.max_torque,
                      "top-drive torque limit " + FormatNumber(l.max_torque, 4) + " N.m (feasible below-left)"),
          kTorqueColour);
  }
  if (l.max_drawworks_power > 0.0) {
    limit(ContourLine(w_shown, n_rpm, power, l.max_drawworks_power,
                      "drawworks power limit " + FormatNumber(l.max_drawworks_power, 4) + " W"),
          kPowerColour);
  }
  if (!l.stick_slip_wob.empty()) {
    // N = Nmin(W), as the optimiser reads it.
    PlotSeries s{"stick-slip boundary", {}, {}};
    for (int i = 0; i <= kCells; ++i) {
      s.x.push_back(w_shown[i]);
      s.y.push_back(solvers::StickSlipMinSpeed(l, w[i]) / units::kRpm);
    }
    // The region below it shaded: where the string stick-slips.
    PlotSeries region{"stick-slip region", s.x, s.y, "filledcurves"};
    region.colour = kStickSlipColour;
    ps.series.insert(ps.series.begin(), std::move(region));
    limit(std::move(s), kStickSlipColour);
  }
  const double w_opt = optimum.first / w_unit, n_opt = optimum.second / units::kRpm;
  ps.series.push_back(Mark("optimum " + FormatNumber(w_opt, 3) + " " + w_label + ", " + FormatNumber(n_opt, 3) + " rpm",
                           w_opt, n_opt, PlotMarker::kFilledDiamond));
  if (logged) {
    ps.series.push_back(Mark("logged (median)", logged->first / w_unit, logged->second / units::kRpm, PlotMarker::kCircle));
  }
  return ps;
}

}  // namespace derrick::app
