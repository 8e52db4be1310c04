#include "rop/optimize_job.h"

#include <algorithm>
#include <optional>
#include <map>
#include <cmath>
#include <fstream>
#include <iostream>
#include <tuple>

#include "derrick/input_error.h"
#include "derrick/solvers/drilling_optimizer.h"
#include "derrick/units/units.h"
#include "job/headline.h"
#include "job/resource_estimate.h"
#include "job/rig_spec.h"
#include "job/json_field_reader.h"
#include "rop/drilling_bounds.h"
#include "rop/stick_slip_map.h"
#include "rop/wob_rpm_map.h"
#include "support/csv_writer.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "support/warning.h"

namespace derrick::app {
namespace {

namespace sv = solvers;

constexpr double kPpg = 119.826427316897;  // kg/m³ per lb/gal

struct OptimizeSettings {
  sv::DrillingOptions options;
  nlohmann::json stick_slip_map;  ///< the simulated safe region, when the job asked for one
  std::vector<std::string> map_warnings;  ///< what the map's runs found that a reader must see
  double map_top_speed = 0;               ///< rad/s, the highest speed the map simulated
  bool cross_check = true;
  double bit_diameter = 8.5 * units::kInch;
  double rock_stiffness = 0.0;
  ResourceLimits limits;
  ResourceEstimate estimate;  ///< the stick-slip map's simulations; the NLPs are small
  std::string job_path;
};

// (3.37)'s f5 drills only above the threshold WOB (W/d)t·d: with it at or beyond max_wob no WOB in
// the limits drills, which was blamed on the intervals' coefficients. What to say, or nothing.
std::optional<std::string> ThresholdAboveLimit(double threshold_klb_in, double bit_diameter, double max_wob,
                                               const std::string& max_wob_place) {
  const double threshold_wob = threshold_klb_in * (bit_diameter / units::kInch) * units::kKiloPoundForce;
  if (threshold_wob < max_wob) return std::nullopt;
  return "puts the threshold WOB at " + FormatNumber(threshold_wob / units::kKiloPoundForce, 6) + " klb for the " +
         FormatNumber(bit_diameter / units::kInch, 4) + " in bit, at or above " + max_wob_place + " (" +
         FormatNumber(max_wob / units::kKiloPoundForce, 6) + " klb): no WOB within the limits drills (tables: 0.5 ... 1 klb/in)";
}

// Everything but the intervals: objective, limits, wear, costs, normalisations.
sv::DrillingProblem ReadProblem(const JobTable& root, OptimizeSettings& s) {
  sv::DrillingProblem p;
  if (const auto t = root.OptionalTable("optimize")) {
    p.objective = t->Choice("objective", {"max_rop", "min_cost_per_foot"}, "max_rop") == "max_rop"
                      ? sv::DrillingObjective::kMaxRop
                      : sv::DrillingObjective::kMinCostPerFoot;
    s.options.method = t->Choice("method", {"ipopt", "slsqp"}, "ipopt") == "ipopt" ? sv::DrillingMethod::kIpopt
                                                                                   : sv::DrillingMethod::kSlsqp;
    s.cross_check = t->Bool("cross_check", true);
    p.initial_wear = t->Number("initial_wear", 0.0);
  }
  const JobTable l = root.Table("limits");
  // Crossed or negative limits are bad input (exit 2, nothing written), not an infeasible problem.
  p.limits.min_wob = l.PositiveQuantity("min_wob", "N", 0.0, true);
  p.limits.max_wob = l.PositiveQuantity("max_wob", "N");
  // Beyond any rig (the heaviest bits run below 100 klb; simulate's wob_max stops at 1e7 N) and any
  // motor (turbodrills turn below 2000 rpm): 1e30 N and 1e9 rpm were optimised without a word.
  if (p.limits.max_wob > 1e7) l.Fail("max_wob", "is " + FormatNumber(p.limits.max_wob, 6) + " N; expected at most 1e7 N (2250 klb)");
  l.RequireOrdered("min_wob", p.limits.min_wob, "max_wob", p.limits.max_wob, "N");
  p.limits.min_rotary_speed = l.PositiveQuantity("min_rotary_speed", "rad/s", 0.0, true);
  p.limits.max_rotary_speed = l.PositiveQuantity("max_rotary_speed", "rad/s");
  if (p.limits.max_rotary_speed > 3000.0 * units::kRpm) {
    l.Fail("max_rotary_speed", "is " + FormatNumber(p.limits.max_rotary_speed / units::kRpm, 6) + " rpm; expected at most 3000 rpm");
  }
  l.RequireOrdered("min_rotary_speed", p.limits.min_rotary_speed, "max_rotary_speed", p.limits.max_rotary_speed, "rad/s");
  p.limits.max_torque = l.PositiveQuantity("max_torque", "N.m", 0.0, true);
  p.limits.string_damping = l.PositiveQuantity("string_damping", "N.m.s/rad", 0.0, true);
  p.limits.max_drawworks_power = l.PositiveQuantity("max_drawworks_power", "W", 0.0, true);
  p.limits.hook_load = l.PositiveQuantity("hook_load", "N", 0.0, true);
  // The power is the drawworks' as it lowers the string, (hook_load - W)·ROP: without the string's
  // weight it is negative and a limit binds nothing (1000 W was "met" by -692 W), and a WOB above
  // the weight is more than the string can put on the bit.
  if (p.limits.max_drawworks_power > 0.0 && !(p.limits.hook_load > 0.0)) {
    l.Fail("max_drawworks_power", "bounds the drawworks power (hook_load - WOB)·ROP, which needs [limits] hook_load (the "
                                  "string's weight on the hook, N); with none the power is negative and the limit binds nothing");
  }
  if (p.limits.hook_load > 0.0 && !(p.limits.hook_load > p.limits.max_wob)) {
    l.Fail("hook_load", "is " + FormatNumber(p.limits.hook_load / units::kKiloPoundForce, 6) + " klb, not above max_wob (" +
                            FormatNumber(p.limits.max_wob / units::kKiloPoundForce, 6) +
                            " klb): the WOB is the part of the string's weight taken off the hook");
  }
  if (const auto ss = l.OptionalTable("stick_slip")) {
    if (const auto sim = ss->OptionalTable("simulate")) {
      // The safe region from torsional simulations (rop/stick_slip_map.h) instead of a table.
      StickSlipMapSpec m;
      m.rig_preset = sim->Choice("rig_preset", {"field", "prototype"}, m.rig_preset);
      m.pipes = ReadPipeCount(*sim, "pipes", sim->Positive("pipes", m.pipes), model::RigPreset(m.rig_preset));
      m.convention = sim->Choice("convention", {"thesis", "physical"}, m.convention);
      m.rock_stiffness = sim->Quantity("rock_stiffness", "Pa", m.rock_stiffness);
      m.hook_speeds = sim->Quantities("hook_speeds", "m/s");
      m.min_speed = sim->PositiveQuantity("min_rotary_speed", "rad/s", m.min_speed);
      m.max_speed = sim->PositiveQuantity("max_rotary_speed", "rad/s", m.max_speed);
      sim->RequireOrdered("min_rotary_speed", m.min_speed, "max_rotary_speed", m.max_speed, "rad/s");
      m.duration = sim->PositiveQuantity("duration", "s", m.duration);
      m.dt = sim->PositiveQuantity("dt", "s", m.dt);
      if (m.dt >= m.duration) sim->Fail("dt", "must be below duration (" + sim->Where("duration") + ")");
      m.kp = sim->Positive("kp", m.kp);
      m.ki = sim->Positive("ki", m.ki, true);
      const int64_t bisections = sim->Integer("bisections", m.bisections);
      if (bisections < 1 || bisections > 50) sim->Fail("bisections", "expected an integer in 1 .. 50");
      m.bisections = static_cast<int>(bisections);
      // Checked before the map is simulated: (2 + bisections) runs per hook speed.
      s.estimate.steps += static_cast<double>(m.hook_speeds.size()) * (2.0 + m.bisections) * (m.duration / m.dt);
      s.estimate.steps_where = sim->Where(sim->Has("dt") ? "dt" : sim->Has("duration") ? "duration" : "hook_speeds");
      // Before the map is simulated: the estimate is whole here (only the map adds steps), so a
      // sweep's look ahead stops here rather than simulate the map twice; the rest of the file is
      // checked when the case runs.
      CheckResources(s.estimate, s.limits, s.job_path);
      if (m.hook_speeds.empty()) sim->Fail("hook_speeds", "give at least one hook speed (drilling down, > 0)");
      for (size_t k = 0; k < m.hook_speeds.size(); ++k) {
        if (!(m.hook_speeds[k] > 0.0)) {
          sim->Fail("hook_speeds", "entry " + std::to_string(k + 1) + " is " + FormatNumber(m.hook_speeds[k], 6) +
                                       " m/s; expected hook speeds > 0 (drilling down)");
        }
      }
      if (m.rock_stiffness < 0.0) sim->Fail("rock_stiffness", "must be >= 0 Pa");
      // The map runs simulate jobs that derrick writes (stick_slip_map.toml); what they refuse is
      // this table's value, named here: the inner job's file and keys mean nothing to the user.
      StickSlipMap map;
      try {
        map = ComputeStickSlipMap(m);
      } catch (const InputError& e) {
        // Which of this table's keys wrote the inner job's key (stick_slip_map.cc, Simulate): the
        // log interval is 100 dt and the analysis window starts at half the duration. An error
        // about no one key (or a key this table does not set) is blamed on the table itself.
        static const std::map<std::string, std::string> kOuterKey = {
            {"simulation.dt", "dt"}, {"simulation.sample_time", "dt"}, {"simulation.log_interval", "dt"},
            {"simulation.duration", "duration"}, {"analysis.from", "duration"}, {"rig.preset", "rig_preset"},
            {"rig.pipes", "pipes"}, {"rig.convention", "convention"}, {"controller.top_drive.kp", "kp"},
            {"controller.top_drive.ki", "ki"}, {"scenario.rock_stiffness", "rock_stiffness"},
            {"scenario.hook_speed", "hook_speeds"}, {"scenario.rotary_speed_reference", "max_rotary_speed"}};
        const auto outer = kOuterKey.find(e.key());
        std::string inner = e.what();
        const std::string file = "stick_slip_map.toml:";
        if (inner.rfind(file, 0) == 0) {
          const size_t end = inner.find("] ");
          if (end != std::string::npos) inner = inner.substr(end + 2);
        }
        const std::string how = e.key() == "analysis.from" || e.key() == "simulation.log_interval"
                                    ? " (each map run is logged every 100 dt and its second half analysed)"
                                    : "";
        sim->Fail(outer == kOuterKey.end() ? std::string_view() : std::string_view(outer->second),
                  "the map's torsional simulation cannot run with it" + how + ": " + inner);
      }
      if (map.wob.size() < 2) sim->Fail("hook_speeds", "the map needs at least two distinct WOB points");
      // A WOB whose string sticks even at the map's highest speed has no safe speed the map knows
      // of. Above max_rotary_speed nothing was simulated, so none is assumed: the boundary goes
      // past the optimiser's own limit, which makes that WOB infeasible (at the bracket's top it
      // let an optimum at 79.9 rpm pass as safe, where no map run had been).
      // summary.json says "none" there (null), not the artefact speed.
      nlohmann::json safe_speeds = nlohmann::json::array();
      for (double& boundary : map.min_speed) {
        safe_speeds.push_back(boundary > m.max_speed ? nlohmann::json() : nlohmann::json(boundary));
        if (boundary > m.max_speed) boundary = std::max(boundary, 1.001 * p.limits.max_rotary_speed);
      }
      s.map_top_speed = m.max_speed;
      for (const std::string& note : map.notes) s.map_warnings.push_back("stick-slip map: " + note);
      p.limits.stick_slip_wob = map.wob;
      p.limits.stick_slip_min_speed = map.min_speed;
      s.stick_slip_map = {{"wob_n", map.wob}, {"min_rotary_speed_rad_per_s", safe_speeds},
                          {"hook_speed_m_per_s", map.hook_speed}, {"simulations", map.simulations},
                          {"notes", map.notes}};
    } else {
      p.limits.stick_slip_wob = ss->Quantities("wob", "N");
      p.limits.stick_slip_min_speed = ss->Quantities("min_rotary_speed", "rad/s");
      if (p.limits.stick_slip_wob.size() != p.limits.stick_slip_min_speed.size()) {
        ss->Fail("min_rotary_speed", "gives " + std::to_string(p.limits.stick_slip_min_speed.size()) + " speeds for " +
                                         std::to_string(p.limits.stick_slip_wob.size()) + " WOB points (" + ss->Where("wob") +
                                         "); one each");
      }
      if (p.limits.stick_slip_wob.size() < 2) ss->Fail("wob", "give at least 2 points of the safe region");
      // A WOB and a rotary speed are >= 0 (a negative WOB point was read as part of the region).
      for (size_t k = 0; k < p.limits.stick_slip_wob.size(); ++k) {
        if (!(p.limits.stick_slip_wob[k] >= 0.0)) ss->Fail("wob", "point " + std::to_string(k + 1) + " is negative: expected WOBs >= 0");
        if (!(p.limits.stick_slip_min_speed[k] >= 0.0)) {
          ss->Fail("min_rotary_speed", "point " + std::to_string(k + 1) + " is negative: expected rotary speeds >= 0");
        }
      }
      for (size_t k = 1; k < p.limits.stick_slip_wob.size(); ++k) {
        if (!(p.limits.stick_slip_wob[k] > p.limits.stick_slip_wob[k - 1])) {
          ss->Fail("wob", "the WOBs must increase (point " + std::to_string(k + 1) + " is not above point " +
                              std::to_string(k) + ")");
        }
      }
      // A table wholly outside [min_wob, max_wob] is extrapolated flat from its nearest point
      // over the whole box: the region it describes is not where the bit can drill.
      const double first = p.limits.stick_slip_wob.front(), last = p.limits.stick_slip_wob.back();
      if (first > p.limits.max_wob || last < p.limits.min_wob) {
        ss->Fail("wob", "the table covers " + FormatNumber(first / units::kKiloPoundForce, 6) + " ... " +
                            FormatNumber(last / units::kKiloPoundForce, 6) + " klb, outside the WOB limits (" +
                            FormatNumber(p.limits.min_wob / units::kKiloPoundForce, 6) + " ... " +
                            FormatNumber(p.limits.max_wob / units::kKiloPoundForce, 6) +
                            " klb): it would be extrapolated flat over all of them; give points within the limits");
      }
    }
    // N >= Nmin(W) with every Nmin above the rotary-speed limit leaves no speed to drill at, at any
    // WOB: the inputs contradict each other, which no solve needs to find out. For a table, its
    // speeds are blamed; for a simulated map (a speed that sticks even at its bracket's top), the limit.
    const std::vector<double>& nmin = p.limits.stick_slip_min_speed;
    const double lowest = *std::min_element(nmin.begin(), nmin.end());
    if (lowest > p.limits.max_rotary_speed) {
      const auto sim = ss->OptionalTable("simulate");
      const std::string needs = "needs at least " + FormatNumber(lowest / units::kRpm, 6) + " rpm at every WOB, above max_rotary_speed (" +
                                FormatNumber(p.limits.max_rotary_speed / units::kRpm, 6) +
                                " rpm): no rotary speed is both safe and within the limit";
      if (!sim) ss->Fail("min_rotary_speed", "every point of the safe region " + needs);
      // Every map point stuck even at the top of its simulated speeds: the map found no safe speed
      // at all, which its max_rotary_speed, not the rig's, decides.
      if (std::all_of(nmin.begin(), nmin.end(), [&](double n) { return n > p.limits.max_rotary_speed; }) &&
          s.map_top_speed < p.limits.max_rotary_speed) {
        sim->Fail("max_rotary_speed", "is the top of the map's simulated speeds, and the string sticks even there at every "
                                      "hook speed: the map found no safe rotary speed (raise it towards the limit's " +
                                          FormatNumber(p.limits.max_rotary_speed / units::kRpm, 6) + " rpm)");
      }
      l.Fail("max_rotary_speed", "the simulated safe region " + needs);
    }
  }
  if (const auto w = root.OptionalTable("wear")) {
    p.wear.abrasiveness_h = w->PositiveQuantity("abrasiveness", "s", p.wear.abrasiveness_h * units::kHour) / units::kHour;
    // The formation abrasiveness tau_H is the hours a bit's teeth last at the reference conditions
    // (tens of hours in Bourgoyne-Young's tables); 1e300 h ended Ipopt in "error in step computation".
    if (p.wear.abrasiveness_h > 1e6) {
      w->Fail("abrasiveness", "is " + FormatNumber(p.wear.abrasiveness_h, 6) + " h; expected at most 1e6 h (tables: 10 ... 100 h)");
    }
    // The tooth-wear law's rotary-speed exponent and wear-flat factor: Bourgoyne-Young's tables give
    // H1 1.5 ... 2.5 and H2 2 ... 7; (N/60)^H1 overflows long before H1 = 1e6 (a run of inf).
    p.wear.h1 = w->Positive("h1", p.wear.h1);
    if (p.wear.h1 > 5.0) w->Fail("h1", "is the tooth-wear law's rotary-speed exponent: expected 0 < h1 <= 5 (tables: 1.5 ... 2.5), got " + FormatNumber(p.wear.h1, 6));
    p.wear.h2 = w->Positive("h2", p.wear.h2, true);
    if (p.wear.h2 > 50.0) w->Fail("h2", "is the tooth-wear law's wear-flat factor: expected 0 <= h2 <= 50 (tables: 2 ... 7), got " + FormatNumber(p.wear.h2, 6));
    p.wear.max_wob_per_diameter = w->Positive("max_wob_per_diameter_klb_per_in", p.wear.max_wob_per_diameter);
    // Bourgoyne–Young's tooth-wear rate divides by (W/d)max − 4 klb/in.
    if (!(p.wear.max_wob_per_diameter > 4.0)) {
      w->Fail("max_wob_per_diameter_klb_per_in", "must exceed 4 klb/in (the threshold of the tooth-wear law), got " +
                                                     FormatNumber(p.wear.max_wob_per_diameter, 6));
    }
    p.wear.final_wear = w->Positive("final_wear", p.wear.final_wear);
    if (p.wear.final_wear > 1.0) w->Fail("final_wear", "is a fraction of the tooth height: expected a number in (0, 1]");
  }
  if (p.initial_wear < 0.0 || p.initial_wear >= p.wear.final_wear) {
    // [optimize] initial_wear was read above; the final wear may come from [wear] or its default.
    root.Table("optimize").Fail("initial_wear", "must lie in [0, final_wear = " + FormatNumber(p.wear.final_wear, 4) +
                                                    "): a bit worn beyond its final wear cannot drill");
  }
  if (const auto c = root.OptionalTable("costs")) {
    p.costs.bit_cost = c->Positive("bit_cost", p.costs.bit_cost, true);
    p.costs.rig_rate = c->Positive("rig_rate_per_h", p.costs.rig_rate, true);
    p.costs.trip_time_h = c->PositiveQuantity("trip_time", "s", p.costs.trip_time_h * units::kHour, true) / units::kHour;
    // A bit costs thousands to a few hundred thousand, a rig tens of thousands an hour, a trip hours:
    // 1e300 ran the optimiser to its iteration limit on a cost of no meaning.
    if (p.costs.bit_cost > 1e9) c->Fail("bit_cost", "is " + FormatNumber(p.costs.bit_cost, 6) + "; expected at most 1e9 (the bit's price)");
    if (p.costs.rig_rate > 1e8) c->Fail("rig_rate_per_h", "is " + FormatNumber(p.costs.rig_rate, 6) + " per hour; expected at most 1e8");
    if (p.costs.trip_time_h > 1e4) c->Fail("trip_time", "is " + FormatNumber(p.costs.trip_time_h, 6) + " h; expected at most 1e4 h");
  }
  if (p.objective == sv::DrillingObjective::kMinCostPerFoot && !(p.costs.rig_rate > 0.0)) {
    // With the rig free, the cost per foot is the bit's cost alone and the slowest run wears it
    // least: the optimum drills at the lowest speed for centuries (7e11 s was reported).
    root.Table("costs").Fail("rig_rate_per_h", "must be > 0 with objective = \"min_cost_per_foot\": a rig that costs "
                                               "nothing makes the slowest bit run the cheapest");
  }
  if (const auto n = root.OptionalTable("normals")) {
    p.normals.threshold_klb_in = n->Positive("threshold_klb_per_in", p.normals.threshold_klb_in, true);
    p.normals.normal_depth_ft = n->Positive("normal_depth_ft", p.normals.normal_depth_ft);
  }
  if (const auto b = root.OptionalTable("bit")) {
    s.bit_diameter = b->PositiveQuantity("diameter", "m", s.bit_diameter);
    if (const auto bad = BitDiameterProblem(s.bit_diameter)) b->Fail("diameter", *bad);
    s.rock_stiffness = b->PositiveQuantity("rock_stiffness", "Pa", 0.0, true);
  }
  if (const auto message = ThresholdAboveLimit(p.normals.threshold_klb_in, s.bit_diameter, p.limits.max_wob, l.Where("max_wob"))) {
    const auto n = root.OptionalTable("normals");
    if (n && n->Has("threshold_klb_per_in")) n->Fail("threshold_klb_per_in", *message);
    l.Fail("max_wob", *message);
  }
  return p;
}

// The Bourgoyne–Young coefficients of one interval, from the job or a fit-rop file: finite and of a
// size a log can give. |a| ≤ 100 is far outside any fitted set (a1 = ln of a ROP in ft/h is a few
// units, a2 … a8 are exponents and per-foot factors below 10); a1 = 400 made the ROP e^400 ft/h,
// and the optimiser wrote inf and NaN.
std::string BadCoefficients(const std::vector<double>& a) {
  for (size_t j = 0; j < a.size(); ++j) {
    if (!std::isfinite(a[j]) || std::abs(a[j]) > 100.0) {
      return "a" + std::to_string(j + 1) + " = " + FormatNumber(a[j], 6) +
             " is not a Bourgoyne-Young coefficient (expected finite, |a| <= 100)";
    }
  }
  // The WOB (a5) and rotary-speed (a6) exponents of (3.37): below 0 the ROP grows without bound as
  // the WOB falls to the threshold or the speed to 0, and a5 = -0.37 was "converged" at 3.4e6 ft/h.
  for (const auto& [j, what, towards] : {std::tuple{4, "WOB", "the WOB falls to the threshold"},
                                         std::tuple{5, "rotary-speed", "the speed falls to 0"}}) {
    if (a.size() > static_cast<size_t>(j) && a[j] < 0.0) {
      return "a" + std::to_string(j + 1) + " = " + FormatNumber(a[j], 6) + " is the " + what +
             " exponent: expected >= 0 (a negative one makes the ROP grow without bound as " + towards +
             "; tables: a5 0.5 ... 2, a6 0.4 ... 1)";
    }
  }
  // The tooth-wear term exp(-a7 h): below 0 worn teeth drill faster, and the optimiser ran the bit
  // to full wear (the cost per foot halved with a7 = -0.5).
  if (a.size() > 6 && a[6] < 0.0) {
    return "a7 = " + FormatNumber(a[6], 6) + " is the tooth-wear exponent: expected >= 0 (a negative one makes worn teeth drill "
           "faster than sharp ones; tables: a7 0.3 ... 1.5)";
  }
  return {};
}

// A true vertical depth the model can be asked about: the deepest well drilled is 12.3 km, and the
// compaction term a2·(10000 − TVD) of a depth of 1e9 ft underflowed the ROP to 0.
constexpr double kMostDepth = 20000.0;  // m
constexpr double kMostGradient = 30.0 * kPpg;

std::string BadDepth(double depth) {
  if (depth <= kMostDepth) return {};
  return "is " + FormatNumber(depth, 6) + " m (" + FormatNumber(depth / units::kFoot, 6) +
         " ft); expected at most 20 km (the deepest well drilled is 12.3 km)";
}

// The Bourgoyne–Young ROP over the limits' box (a 5 x 5 grid of WOB and rotary speed, unworn
// teeth): finite everywhere, and at least 1e-3 ft/h somewhere (1 ft in 40 days), or the
// coefficients and the interval's conditions are outside what the model describes and the
// optimiser has nothing to move (a1 = -50 gave 2e-22 ft/h, and Ipopt failed on it). "" when it is
// usable.
std::string RopOutOfRange(const sv::DrillingInterval& iv, const sv::DrillingProblem& p) {
  constexpr int kGrid = 5;
  constexpr double kLeastUsefulRop = 1e-3 * units::kFeetPerHour;
  double best = 0.0, best_w = 0.0, best_n = 0.0;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      model::BitConditions<double> x = iv.conditions;
      x.wob = p.limits.min_wob + (p.limits.max_wob - p.limits.min_wob) * i / (kGrid - 1);
      x.rotary_speed = p.limits.min_rotary_speed + (p.limits.max_rotary_speed - p.limits.min_rotary_speed) * j / (kGrid - 1);
      x.tooth_wear = 0.0;
      const double rop = model::BourgoyneYoungRop(iv.coefficients, p.normals, x);
      if (!std::isfinite(rop)) {
        return "the Bourgoyne-Young ROP is not finite at " + FormatNumber(x.wob / units::kKiloPoundForce, 4) + " klb, " +
               FormatNumber(x.rotary_speed / units::kRpm, 4) + " rpm (an exponent overflows)";
      }
      if (rop > best) best = rop, best_w = x.wob, best_n = x.rotary_speed;
    }
  }
  // The other side: a ROP above 1e6 ft/h (300 m/s) is no rock (a1 = 100 gave 1.7e100 ft/h, and
  // the optimiser wrote a cost of 6e-97 $/ft); an optimum above 1000 ft/h is a warning after the run.
  constexpr double kMostRop = 1e6 * units::kFeetPerHour;
  if (best > kMostRop) {
    return "the Bourgoyne-Young ROP reaches " + FormatNumber(best / units::kFeetPerHour, 4) + " ft/h within the limits (at " +
           FormatNumber(best_w / units::kKiloPoundForce, 4) + " klb, " + FormatNumber(best_n / units::kRpm, 4) +
           " rpm), above 1e6 ft/h: check the coefficients (a1 is ln of a ROP in ft/h, a few units) and the interval's depth (" +
           FormatNumber(iv.conditions.depth / units::kFoot, 6) + " ft)";
  }
  if (best >= kLeastUsefulRop) return {};
  return "the Bourgoyne-Young ROP is at most " + FormatNumber(best / units::kFeetPerHour, 4) +
         " ft/h within the limits" +
         (best > 0.0 ? " (at " + FormatNumber(best_w / units::kKiloPoundForce, 4) + " klb, " +
                           FormatNumber(best_n / units::kRpm, 4) + " rpm)"
                     : "") +
         ", below 1e-3 ft/h (1 ft in 40 days): check the coefficients and the interval's depth (" +
         FormatNumber(iv.conditions.depth / units::kFoot, 6) + " ft), pore gradient and ECD (" +
         FormatNumber(iv.conditions.pore_gradient / kPpg, 4) + " and " + FormatNumber(iv.conditions.ecd / kPpg, 4) +
         " ppg)";
}

sv::DrillingInterval ReadInterval(const JobTable& t, const OptimizeSettings& s) {
  sv::DrillingInterval iv;
  iv.footage = t.PositiveQuantity("footage", "m", iv.footage);
  iv.conditions.depth = t.PositiveQuantity("depth", "m");
  if (const std::string bad = BadDepth(iv.conditions.depth); !bad.empty()) t.Fail("depth", bad);
  iv.conditions.bit_diameter = s.bit_diameter;
  // Bourgoyne–Young's terms take the pore and mud gradients and the jet force as ratios and a logarithm,
  // so each must be > 0 (jet_force = 0 made the ROP NaN, pore_gradient = 0 the problem infeasible).
  iv.conditions.pore_gradient = t.PositiveQuantity("pore_gradient", "kg/m3", 9.0 * kPpg);
  iv.conditions.ecd = t.PositiveQuantity("ecd", "kg/m3", iv.conditions.pore_gradient);
  for (const auto& [key, value] : {std::pair{"pore_gradient", iv.conditions.pore_gradient}, std::pair{"ecd", iv.conditions.ecd}}) {
    if (value > kMostGradient) {
      t.Fail(key, "is " + FormatNumber(value / kPpg, 6) + " ppg; a mud or pore gradient is at most 30 ppg (" +
                      FormatNumber(kMostGradient, 6) + " kg/m3; drilling muds reach about 20)");
    }
  }
  iv.conditions.jet_force = t.PositiveQuantity("jet_force", "N", 1000.0 * units::kPoundForce);
  iv.rock_stiffness = t.PositiveQuantity("rock_stiffness", "Pa", s.rock_stiffness, true);
  if (t.Has("a")) {
    const std::vector<double> a = t.Numbers("a");
    if (a.size() != 8) t.Fail("a", "give the eight Bourgoyne-Young coefficients a1 ... a8");
    if (const std::string bad = BadCoefficients(a); !bad.empty()) t.Fail("a", bad);
    std::copy(a.begin(), a.end(), iv.coefficients.a.begin());
  }
  return iv;
}

// One problem, possibly with the logged operating point it is compared with.
struct Case {
  std::string label;
  sv::DrillingProblem problem;
  /// The depths a fit-rop window spans [m], over which its optimum holds; NaN for [[interval]]
  /// tables, each of which spans its depth + footage.
  double from_depth = NAN, to_depth = NAN;
  bool logged = false;
  double logged_wob = 0, logged_speed = 0, logged_rop = 0;
};

nlohmann::json SolutionJson(const sv::DrillingSolution& s) {
  nlohmann::json iv = nlohmann::json::array();
  for (const sv::IntervalSolution& x : s.intervals) {
    iv.push_back({{"wob_n", x.wob},
                  {"wob_klb", x.wob / units::kKiloPoundForce},
                  {"rotary_speed_rad_per_s", x.rotary_speed},
                  {"rotary_speed_rpm", x.rotary_speed / units::kRpm},
                  {"rop_m_per_s", x.rop},
                  {"rop_ft_per_h", x.rop / units::kFeetPerHour},
                  {"top_drive_torque_n_m", x.torque},
                  {"drawworks_power_w", x.drawworks_power},
                  {"wear_start", x.wear_start},
                  {"wear_end", x.wear_end},
                  {"time_s", x.time},
                  {"active_limits", x.active}});
  }
  return {{"status", sv::ToString(s.status)},
          {"message", s.termination},
          {"objective", s.final_cost},
          {"cost_per_metre_usd", s.cost_per_metre},
          {"cost_per_foot_usd", s.cost_per_metre * units::kFoot},
          {"mean_rop_ft_per_h", s.mean_rop / units::kFeetPerHour},
          {"footage_m", s.footage},
          {"time_s", s.bit_life},
          {"iterations", s.iterations},
          {"solve_s", s.solve_s},
          {"intervals", iv}};
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& x : v) out += (out.empty() ? "" : ", ") + x;
  return out.empty() ? "-" : out;
}

}  // namespace

int RunOptimizeJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  const JobTable root = job.root();
  const std::string name = ReadFileSafeName(root, "name");
  const std::string description = root.String("description", "");
  OptimizeSettings settings;
  settings.limits = ReadResourceLimits(root, options);
  settings.job_path = job.path().string();
  const sv::DrillingProblem base = ReadProblem(root, settings);
  std::vector<Case> cases;
  if (const auto from = root.OptionalTable("intervals")) {
    // One problem per window of a `derrick fit-rop` result. Its coefficients were fitted with the
    // fit's normalisations and bit: a job's own were dropped without a word.
    if (root.Has("normals")) {
      root.Fail("normals", "is taken from the fit with [intervals] from_fit (its coefficients were fitted with the fit's "
                           "threshold and normal depth); remove [normals]");
    }
    if (const auto b = root.OptionalTable("bit"); b && b->Has("diameter")) {
      b->Fail("diameter", "is taken from the fit with [intervals] from_fit (the log's bit, which its coefficients were "
                          "fitted for); remove it");
    }
    const std::filesystem::path file = from->InputFile("from_fit");
    const double footage = from->Quantity("footage", "m", 100.0 * units::kFoot);
    std::ifstream in(file);
    if (!in) {
      from->Fail("from_fit", "cannot open " + file.string() +
                                 " (run `derrick fit-rop` first; if it wrote elsewhere, e.g. with --out or from another "
                                 "folder, name its file: --set intervals.from_fit=DIR/rop_models.json)");
    }
    nlohmann::json fits;
    try {
      fits = ParseJsonFile(in, file.string());
    } catch (const InputError& e) {
      from->Fail("from_fit", e.what());
    }
    if (!fits.is_object() || !fits.contains("derrick_rop_models")) {
      from->Fail("from_fit", file.string() + " is not a rop_models.json of fit-rop");
    }
    // A hand-edited or damaged file: every field checked, and a wrong or missing one named with
    // the file and the part of it that holds it.
    try {
    const JsonFieldReader r(file.string());
    const nlohmann::json& normals = r.Field(fits, "normals", "the file");
    const double threshold_klb_in = r.Get<double>(normals, "threshold_klb_in", "normals");
    const double normal_depth_ft = r.Get<double>(normals, "normal_depth_ft", "normals");
    // As a job's [normals]: a threshold >= 0 and a normal depth > 0 (0 made the ROP 3e-8 m/s).
    if (!(threshold_klb_in >= 0.0) || !std::isfinite(threshold_klb_in) || !(normal_depth_ft > 0.0) ||
        normal_depth_ft > kMostDepth / units::kFoot) {
      r.Fail("normals: expected threshold_klb_in >= 0 and 0 < normal_depth_ft <= " + FormatNumber(kMostDepth / units::kFoot, 6) +
             ", got " + FormatNumber(threshold_klb_in, 6) + " and " + FormatNumber(normal_depth_ft, 6));
    }
    const double bit_diameter = r.Get<double>(fits, "bit_diameter_m", "the file");
    if (const auto bad = BitDiameterProblem(bit_diameter)) r.Fail("bit_diameter_m " + *bad);
    if (const auto message = ThresholdAboveLimit(threshold_klb_in, bit_diameter, base.limits.max_wob,
                                                 root.Table("limits").Where("max_wob"))) {
      r.Fail("its normals' threshold_klb_in " + *message);
    }
    const nlohmann::json& windows = r.Field(fits, "derrick_rop_models", "the file");
    if (!windows.is_array()) r.Fail("derrick_rop_models must be an array of windows");
    for (const nlohmann::json& w : windows) {
      const std::string at = "window " + std::to_string(cases.size() + 1);
      const std::string window = file.string() + ": " + at + ": ";
      Case c;
      c.problem = base;
      c.problem.normals.threshold_klb_in = threshold_klb_in;
      c.problem.normals.normal_depth_ft = normal_depth_ft;
      sv::DrillingInterval iv;
      iv.footage = footage;
      const std::vector<double> a = r.Get<std::vector<double>>(w, "coefficients", at);
      if (a.size() != iv.coefficients.a.size()) {
        r.Fail(at + " has " + std::to_string(a.size()) + " coefficients, expected the eight Bourgoyne-Young a1 ... a8");
      }
      if (const std::string bad = BadCoefficients(a); !bad.empty()) r.Fail(at + ": " + bad);
      std::copy(a.begin(), a.end(), iv.coefficients.a.begin());
      iv.conditions.depth = r.Get<double>(w, "depth_m", at);
      iv.conditions.bit_diameter = bit_diameter;
      const nlohmann::json& logged = r.Field(w, "logged_median", at);
      // The jet force is logged where the mud pumps' pressure is; else Appendix A's 1000 lbf.
      const bool jet_logged = logged.is_object() && logged.contains("jet_force_n") && !logged["jet_force_n"].is_null();
      iv.conditions.jet_force = jet_logged ? r.Get<double>(logged, "jet_force_n", at + ".logged_median")
                                           : 1000.0 * units::kPoundForce;
      if (!(iv.conditions.jet_force > 0.0) || !std::isfinite(iv.conditions.jet_force)) {
        r.Fail(at + ": logged_median.jet_force_n = " + FormatNumber(iv.conditions.jet_force, 6) + ": expected a finite force > 0");
      }
      if (!(iv.conditions.depth >= 0.0)) r.Fail(at + ": expected depth_m >= 0, got " + FormatNumber(iv.conditions.depth, 6));
      if (const std::string bad = BadDepth(iv.conditions.depth); !bad.empty()) from->Fail("from_fit", window + "depth_m " + bad);
      iv.rock_stiffness = settings.rock_stiffness;
      if (const std::string bad = RopOutOfRange(iv, c.problem); !bad.empty()) from->Fail("from_fit", window + bad);
      c.problem.intervals = {iv};
      c.from_depth = r.Get<double>(w, "from_m", at), c.to_depth = r.Get<double>(w, "to_m", at);
      if (!(c.from_depth >= 0.0) || !(c.to_depth > c.from_depth) || !std::isfinite(c.to_depth)) {
        from->Fail("from_fit", window + "expected 0 <= from_m < to_m, finite, got " + FormatNumber(c.from_depth, 6) + " and " +
                                   FormatNumber(c.to_depth, 6) + " m");
      }
      c.label = FormatNumber(c.from_depth / units::kFoot, 5) + "-" + FormatNumber(c.to_depth / units::kFoot, 5) + " ft";
      c.logged = true;
      c.logged_wob = r.Get<double>(logged, "wob_n", at + ".logged_median");
      c.logged_speed = r.Get<double>(logged, "rotary_speed_rad_per_s", at + ".logged_median");
      c.logged_rop = r.Get<double>(logged, "rop_m_per_s", at + ".logged_median");
      // The logged medians are what the optimum is compared with (ROP gain, cost saving): a
      // fit-rop window drilled, so each is > 0 (wob_n = -1 put inf in the report).
      for (const auto& [key, value] : {std::pair{"wob_n", c.logged_wob}, std::pair{"rotary_speed_rad_per_s", c.logged_speed},
                                       std::pair{"rop_m_per_s", c.logged_rop}}) {
        if (!(value > 0.0) || !std::isfinite(value)) {
          from->Fail("from_fit", window + "logged_median." + key + " = " + FormatNumber(value, 6) +
                                     ": expected a finite value > 0 (the window's median while drilling)");
        }
      }
      cases.push_back(c);
    }
    } catch (const InputError& e) {
      // The reader's "<file>: window 2.depth_m has the wrong type", at the from_fit key.
      from->Fail("from_fit", e.what());
    }
    if (cases.empty()) from->Fail("from_fit", file.string() + " has no window");
  } else {
    Case c;
    c.problem = base;
    c.label = "run";
    const std::vector<JobTable> tables =
        root.NonEmptyTableArray("interval", "give [[interval]] tables, or [intervals] from_fit = \"rop_models.json\"");
    for (size_t i = 0; i < tables.size(); ++i) {
      const JobTable& t = tables[i];
      c.problem.intervals.push_back(ReadInterval(t, settings));
      const sv::DrillingInterval& iv = c.problem.intervals.back();
      if (const std::string bad = RopOutOfRange(iv, c.problem); !bad.empty()) {
        t.Fail(t.Has("a") ? "a" : "depth", bad);
      }
      // One bit run drills the intervals in turn, each from its depth over its footage: one that
      // ends past 20 km, or starts above where the one before it ended, is no such run (an
      // interval inside the one before, or above it, was optimised without a word).
      if (const std::string bad = BadDepth(iv.conditions.depth + iv.footage); !bad.empty()) {
        t.Fail(t.Has("footage") ? "footage" : "depth", "ends the interval at a depth that " + bad);
      }
      if (i > 0) {
        const sv::DrillingInterval& before = c.problem.intervals[i - 1];
        const double ends = before.conditions.depth + before.footage;
        if (iv.conditions.depth < ends * (1.0 - 1e-12)) {
          t.Fail("depth", "is " + FormatNumber(iv.conditions.depth / units::kFoot, 6) + " ft, above the end of interval " +
                              std::to_string(i) + " (" + tables[i - 1].Where("depth") + ": " +
                              FormatNumber(ends / units::kFoot, 6) +
                              " ft, its depth plus its footage): the intervals of a bit run follow one another downwards");
        }
      }
    }
    cases.push_back(c);
  }
  job.CheckAllKeysUsed();
  CheckResources(settings.estimate, settings.limits, settings.job_path);  // a job without a stick-slip map: its only check
  // The torque limit bounds the drag-bit cutting torque (3.34), π·Rb²·ε·ROP/N, plus the string's
  // viscous drag: with neither a rock stiffness nor a string damping there is no torque to bound,
  // and a limit of 1 N.m was met by a torque of 0.
  if (base.limits.max_torque > 0.0 && !(base.limits.string_damping > 0.0)) {
    bool any_rock = false;
    for (const Case& c : cases) {
      for (const sv::DrillingInterval& iv : c.problem.intervals) any_rock = any_rock || iv.rock_stiffness > 0.0;
    }
    if (!any_rock) {
      root.Table("limits").Fail("max_torque", "bounds the top-drive torque, which needs [bit] rock_stiffness (or an "
                                              "interval's) for the cutting torque or [limits] string_damping for the "
                                              "string's drag; with neither the torque is 0 and the limit binds nothing");
    }
  }

  // Solve everything before writing anything.
  std::vector<sv::DrillingSolution> solutions, checks;
  ProgressPrinter progress("optimize " + name, ProgressOptions{options.quiet});
  for (const Case& c : cases) {
    progress.Fraction(static_cast<long>(solutions.size()), static_cast<long>(cases.size()), "problem " + c.label);
    solutions.push_back(sv::OptimizeDrilling(c.problem, settings.options));
    if (settings.cross_check) {
      sv::DrillingOptions other = settings.options;
      other.method = other.method == sv::DrillingMethod::kIpopt ? sv::DrillingMethod::kSlsqp : sv::DrillingMethod::kIpopt;
      checks.push_back(sv::OptimizeDrilling(c.problem, other));
    }
  }
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  nlohmann::json results = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  std::vector<double> c_from, c_to;  // the depths each row's optimum holds over
  std::vector<double> c_depth, c_footage, c_wob, c_speed, c_rop, c_torque, c_wear0, c_wear1, c_time, c_logged_wob,
      c_logged_speed;
  bool all_optimal = true;
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const sv::DrillingSolution& s = solutions[k];
    all_optimal = all_optimal && s.status == sv::SolverStatus::kConverged;
    // A cross-check that does not converge where the optimum did leaves the optimum unconfirmed:
    // not a result to act on with exit 0 (abrasiveness = 1e-9 h: Ipopt "converged", SLSQP failed).
    const bool unconfirmed = settings.cross_check && s.status == sv::SolverStatus::kConverged &&
                             checks[k].status != sv::SolverStatus::kConverged;
    all_optimal = all_optimal && !unconfirmed;
    nlohmann::json r = {{"label", c.label}, {"solution", SolutionJson(s)}};
    double difference = NAN;
    if (settings.cross_check) {
      r["cross_check"] = SolutionJson(checks[k]);
      if (s.status == sv::SolverStatus::kConverged && checks[k].status == sv::SolverStatus::kConverged) {
        difference = std::abs(checks[k].final_cost - s.final_cost) / std::max(std::abs(s.final_cost), 1e-300);
        r["cross_check_relative_objective_difference"] = difference;
      } else {
        r["cross_check_agrees_on_status"] = checks[k].status == s.status;
      }
    }
    if (c.logged && s.status == sv::SolverStatus::kConverged) {
      // The model's ROP at the logged median WOB and RPM, against its optimum.
      sv::DrillingInterval iv = c.problem.intervals[0];
      model::BitConditions<double> x = iv.conditions;
      x.wob = c.logged_wob, x.rotary_speed = c.logged_speed, x.tooth_wear = 0.0;
      const double model_rop = model::BourgoyneYoungRop(iv.coefficients, c.problem.normals, x);
      r["logged"] = {{"wob_klb", c.logged_wob / units::kKiloPoundForce},
                     {"rotary_speed_rpm", c.logged_speed / units::kRpm},
                     {"rop_ft_per_h", c.logged_rop / units::kFeetPerHour},
                     {"model_rop_at_logged_ft_per_h", model_rop / units::kFeetPerHour},
                     {"predicted_rop_gain", s.intervals[0].rop / model_rop - 1.0}};
      if (c.problem.objective == sv::DrillingObjective::kMinCostPerFoot) {
        // The same bit run at the logged WOB/RPM: what the optimum saves.
        const double logged_cost = model::CostPerMetre(
            c.problem.costs, model::BitRunAt(iv.coefficients, c.problem.normals, c.problem.wear, x));
        r["logged"]["model_cost_per_foot_usd"] = logged_cost * units::kFoot;
        r["logged"]["predicted_cost_saving"] = 1.0 - s.cost_per_metre / logged_cost;
      }
    }
    results.push_back(r);
    for (size_t i = 0; i < s.intervals.size(); ++i) {
      const sv::IntervalSolution& x = s.intervals[i];
      const sv::DrillingInterval& iv = c.problem.intervals[i];
      std::vector<std::string> row = {c.label + (s.intervals.size() > 1 ? " #" + std::to_string(i + 1) : ""),
                                      sv::ToString(s.status),
                                      FormatNumber(iv.conditions.depth / units::kFoot, 5),
                                      FormatNumber(x.wob / units::kKiloPoundForce, 4),
                                      FormatNumber(x.rotary_speed / units::kRpm, 4),
                                      FormatNumber(x.rop / units::kFeetPerHour, 4),
                                      FormatNumber(x.torque, 4),
                                      FormatNumber(x.wear_end, 3),
                                      Join(x.active)};
      if (c.logged) {
        row.push_back(FormatNumber(c.logged_wob / units::kKiloPoundForce, 4) + " / " +
                      FormatNumber(c.logged_speed / units::kRpm, 4));
        row.push_back(FormatNumber(100.0 * r["logged"]["predicted_rop_gain"].get<double>(), 4));
        row.push_back(r["logged"].contains("predicted_cost_saving")
                          ? FormatNumber(100.0 * r["logged"]["predicted_cost_saving"].get<double>(), 4)
                          : "-");
      }
      row.push_back(std::isfinite(difference) ? FormatNumber(difference, 2) : "-");
      rows.push_back(row);
      c_depth.push_back(iv.conditions.depth), c_footage.push_back(iv.footage), c_wob.push_back(x.wob);
      c_from.push_back(std::isfinite(c.from_depth) ? c.from_depth : iv.conditions.depth);
      c_to.push_back(std::isfinite(c.to_depth) ? c.to_depth : iv.conditions.depth + iv.footage);
      c_speed.push_back(x.rotary_speed), c_rop.push_back(x.rop), c_torque.push_back(x.torque);
      c_wear0.push_back(x.wear_start), c_wear1.push_back(x.wear_end), c_time.push_back(x.time);
      c_logged_wob.push_back(c.logged ? c.logged_wob : NAN), c_logged_speed.push_back(c.logged ? c.logged_speed : NAN);
    }
    if (s.intervals.empty()) {
      rows.push_back({c.label, sv::ToString(s.status), "-", "-", "-", "-", "-", "-", s.termination});
      if (c.logged) rows.back().insert(rows.back().end(), {"-", "-", "-"});
      rows.back().push_back("-");
    }
  }
  std::vector<Column> schedule = {{"depth", "m", c_depth},
                                  {"footage", "m", c_footage},
                                  {"wob", "N", c_wob},
                                  {"rotary_speed", "rad/s", c_speed},
                                  {"rop", "m/s", c_rop},
                                  {"top_drive_torque", "N.m", c_torque},
                                  {"wear_start", "1", c_wear0},
                                  {"wear_end", "1", c_wear1},
                                  {"time", "s", c_time}};
  // The logged medians exist for the windows of a fit-rop file only: [[interval]] jobs wrote two
  // columns of nan.
  if (cases.front().logged) {
    schedule.push_back({"logged_wob", "N", c_logged_wob});
    schedule.push_back({"logged_rotary_speed", "rad/s", c_logged_speed});
  }
  WriteCsv(dir.PathFor("schedule.csv"), schedule);
  PlotFiles schedule_plot, schedule_speed_plot;
  // Against depth where there are two windows or intervals (one alone is the report's row).
  if (c_depth.size() > 1) {
    // WOB and rotary speed in two frames (they shared two axes with no cue, and an optimum on a
    // bound sat on the frame), each with its limits drawn and the logged medians beside it.
    // Each window's (each interval's) value held over the depths it spans, a break where windows
    // do not meet: a schedule of set-points, which lines joining the windows' points drew as
    // ramps no driller would follow.
    const auto held = [&](const std::string& label, const std::vector<double>& v, double unit) {
      PlotSeries line{label, {}, {}};
      for (size_t i = 0; i < v.size(); ++i) {
        if (i > 0 && c_from[i] > c_to[i - 1] * (1.0 + 1e-9) + 1e-6) line.x.push_back(NAN), line.y.push_back(NAN);
        line.x.push_back(c_from[i] / units::kFoot), line.y.push_back(v[i] / unit);
        line.x.push_back(c_to[i] / units::kFoot), line.y.push_back(v[i] / unit);
      }
      return line;
    };
    const double shallowest = *std::min_element(c_from.begin(), c_from.end()) / units::kFoot;
    const double deepest = *std::max_element(c_to.begin(), c_to.end()) / units::kFoot;
    const sv::DrillingLimits& lim = cases.front().problem.limits;
    auto frame = [&](const std::string& what, const std::string& unit_label, const std::vector<double>& optimum,
                     const std::vector<double>& logged, double lo, double hi, double unit, const std::string& file) {
      PlotSpec ps{"Optimum " + what + " against depth, held over each window, within the limits", "depth [ft]",
                  what + " [" + unit_label + "]", "", {}};
      ps.series.push_back(held("optimum " + what, optimum, unit));
      if (cases.front().logged) {
        PlotSeries lg = held("logged " + what + " (median)", logged, unit);
        lg.dashed = true;
        ps.series.push_back(lg);
      }
      for (const auto& [label, v] : {std::pair{"lower limit", lo}, std::pair{"upper limit", hi}}) {
        if (!(v > 0.0) || !std::isfinite(v)) continue;
        PlotSeries bound{std::string(label), {shallowest, deepest}, {v / unit, v / unit}};
        bound.dashed = true;
        ps.series.push_back(bound);
      }
      return dir.Plot(ps, file);
    };
    schedule_plot = frame("WOB", "klb", c_wob, c_logged_wob, lim.min_wob, lim.max_wob, units::kKiloPoundForce, "schedule_wob");
    schedule_speed_plot = frame("rotary speed", "rpm", c_speed, c_logged_speed, lim.min_rotary_speed, lim.max_rotary_speed,
                                units::kRpm, "schedule_rotary_speed");
  }
  nlohmann::json summary = NewJobSummary(name, "optimize", job);
  summary["resources"] = ResourceJson(settings.estimate, settings.limits);
  // An optimum no bit has drilled: the model's coefficients, not the rig, set it (issue 13, item 14).
  constexpr double kMaxPlausibleRop = 1000.0 * units::kFoot / units::kHour;  // 1000 ft/h, beyond field records
  std::vector<std::string> implausible;
  for (size_t k = 0; k < cases.size(); ++k) {
    if (solutions[k].mean_rop > kMaxPlausibleRop) {
      implausible.push_back(cases[k].label + ": the optimal rate of penetration " +
                            FormatNumber(solutions[k].mean_rop / (units::kFoot / units::kHour), 4) +
                            " ft/h is beyond any drilled in practice (1000 ft/h); check the ROP model's coefficients");
      PrintWarning("optimize", implausible.back());
    }
  }
  for (const std::string& w : settings.map_warnings) PrintWarning("optimize", w);
  summary["envelope_warnings"] = implausible;
  if (!settings.map_warnings.empty()) summary["stick_slip_map_warnings"] = settings.map_warnings;
  summary["description"] = description;
  summary["objective"] = base.objective == sv::DrillingObjective::kMaxRop ? "max_rop" : "min_cost_per_foot";
  summary["method"] = settings.options.method == sv::DrillingMethod::kIpopt ? "ipopt" : "slsqp";
  summary["problems"] = results;
  if (!settings.stick_slip_map.is_null()) summary["stick_slip_map"] = settings.stick_slip_map;
  summary["plots"] = dir.plot_files();
  ReportBuilder report;
  report.Heading(1, "optimize: " + name);
  if (!description.empty()) report.Paragraph(description);
  for (const auto& [heading, warnings] : {std::pair{"Warning: an optimum beyond reason", &implausible},
                                          std::pair{"Warning: the stick-slip map", &settings.map_warnings}}) {
    if (warnings->empty()) continue;
    std::string text;
    for (const std::string& w : *warnings) text += (text.empty() ? "- " : "\n- ") + w;
    report.Heading(2, heading).Paragraph(text);
  }
  std::vector<std::string> headers = {"problem", "status", "depth [ft]", "WOB [klb]", "rotary speed [rpm]", "ROP [ft/h]",
                                      "top-drive torque [N.m]", "wear at end", "active limits"};
  if (cases.front().logged) {
    headers.insert(headers.end(), {"logged WOB [klb] / RPM", "ROP change [%]", "cost-per-foot saving [%]"});
  }
  headers.push_back("|Ipopt - SLSQP| / objective");
  report.Heading(2, "Optimum").Table(headers, rows);
  {
    // The run as a whole: what a drilling engineer quotes (the cost per foot of a bit run).
    std::vector<std::vector<std::string>> run_rows;
    for (size_t k = 0; k < cases.size(); ++k) {
      const sv::DrillingSolution& sol = solutions[k];
      run_rows.push_back({cases[k].label, sv::ToString(sol.status),
                          std::isfinite(sol.cost_per_metre) && sol.cost_per_metre > 0 ? FormatNumber(sol.cost_per_metre * units::kFoot, 5) : "-",
                          FormatNumber(sol.footage / units::kFoot, 5), FormatNumber(sol.mean_rop / units::kFeetPerHour, 4),
                          FormatNumber(sol.bit_life / 3600.0, 4)});
    }
    report.Heading(2, "The run as a whole")
        .Table({"problem", "status", "cost per foot [$/ft]", "footage [ft]", "mean ROP [ft/h]", "time [h]"}, run_rows);
  }
  for (size_t k = 0; k < cases.size(); ++k) {
    if (solutions[k].status != sv::SolverStatus::kConverged) report.Paragraph(cases[k].label + ": " + solutions[k].termination);
  }
  report.Image(schedule_plot.image(), schedule_plot);
  report.Image(schedule_speed_plot.image(), schedule_speed_plot);
  // The WOB-RPM map of each problem, the optimum among its limits: up to kMaxMaps, and said when
  // there are more (the first four of a log's eight windows were drawn without a word, the one that
  // changed most among those left out).
  constexpr size_t kMaxMaps = 12;
  if (cases.size() > kMaxMaps) {
    report.Paragraph("WOB-RPM maps of the first " + std::to_string(kMaxMaps) + " of the " + std::to_string(cases.size()) +
                     " problems (each problem's optimum is in the table and schedule.csv).");
  }
  for (size_t k = 0; k < cases.size() && k < kMaxMaps; ++k) {
    const sv::DrillingSolution& sol = solutions[k];
    if (sol.intervals.empty()) continue;
    std::optional<std::pair<double, double>> logged;
    if (cases[k].logged) logged = std::pair{cases[k].logged_wob, cases[k].logged_speed};
    const PlotSpec map = WobRpmMap("WOB-RPM map of " + cases[k].label + ": " +
                                       (cases[k].problem.objective == sv::DrillingObjective::kMinCostPerFoot &&
                                                cases[k].problem.intervals.size() == 1
                                            ? "cost-per-foot"
                                            : "ROP") +
                                       " contours, limits dashed, the optimum marked",
                                   cases[k].problem, sol.intervals[0].wear_start,
                                   {sol.intervals[0].wob, sol.intervals[0].rotary_speed}, logged);
    report.Image(map.title, dir.Plot(map, "map_" + std::to_string(k)));
  }
  summary["plots"] = dir.plot_files();
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick optimize: " << name << " -> " << dir.final_dir().string() << "\n" << OptimizeHeadline(summary);
  }
  if (summary_out) *summary_out = summary;
  if (!all_optimal) {
    std::string labels;
    for (size_t k = 0; k < cases.size(); ++k) {
      if (solutions[k].status != sv::SolverStatus::kConverged) {
        labels += (labels.empty() ? "" : ", ") + cases[k].label + " (" + sv::ToString(solutions[k].status) + ")";
      } else if (settings.cross_check && checks[k].status != sv::SolverStatus::kConverged) {
        labels += (labels.empty() ? "" : ", ") + cases[k].label + " (converged, but its cross-check " +
                  sv::ToString(checks[k].status) + ")";
      }
    }
    if (!options.sweep_case) std::cerr << "derrick optimize: " << name << ": not optimal: " << labels << "; see "
              << (dir.final_dir() / "report.md").string() << "\n";
  }
  return all_optimal ? kExitOk : kExitJobFailed;
}

std::string OptimizeHelp() {
  return "Job file keys of `derrick optimize JOB.toml` (quantities take units: \"650 lbf\", \"220 rpm\"):\n"
         "[optimize] objective = \"max_rop\" | \"min_cost_per_foot\", method = \"ipopt\" | \"slsqp\", cross_check = true,\n"
         "  initial_wear = 0\n"
         "[limits] max_wob (N, required), max_rotary_speed (rad/s, required), min_wob = 0 (N), min_rotary_speed = 0\n"
         "  (rad/s), max_torque = 0 (N.m, 0: no torque limit), string_damping = 0 (N.m.s/rad, the viscous torque of the\n"
         "  string, with max_torque), max_drawworks_power = 0 (W, 0: none), hook_load = 0 (N, with the power limit);\n"
         "  each takes a unit (\"45 klb\", \"180 rpm\"); [limits.stick_slip] wob = {values = [...], unit = \"klb\"},\n"
         "  min_rotary_speed = {values = [...], unit = \"rpm\"} (the safe region: N >= Nmin(W)), or\n"
         "  [limits.stick_slip.simulate] hook_speeds = {values = [...], unit = \"ft/min\"}, rock_stiffness, rig_preset,\n"
         "  pipes, convention, min_rotary_speed, max_rotary_speed, duration, dt, kp, ki, bisections (the region\n"
         "  computed by torsional simulation, 9.1.2)\n"
         "[wear] abrasiveness = \"20 h\", h1 = 1.84, h2 = 6.5, max_wob_per_diameter_klb_per_in = 7, final_wear = 1\n"
         "[costs] bit_cost = 5000 ($), rig_rate_per_h = 1500 ($/h), trip_time = \"10 h\"\n"
         "[normals] threshold_klb_per_in = 0, normal_depth_ft = 10000\n"
         "[bit] diameter = \"8.5 in\", rock_stiffness (Pa, for the torque limit)\n"
         "[[interval]] depth (m, or \"10000 ft\"), footage = \"100 ft\", a = [a1 ... a8] (the Bourgoyne-Young coefficients of\n"
         "  (3.37), oilfield units as the thesis: a1 formation strength, a2 compaction, a3 pore pressure, a4 differential\n"
         "  pressure, a5 WOB exponent, a6 rotary-speed exponent, a7 tooth wear, a8 jet impact; default Appendix A's),\n"
         "  pore_gradient = \"9 ppg\", ecd (default the pore gradient), jet_force = \"1000 lbf\",\n"
         "  rock_stiffness; or [intervals] from_fit = \"out/<fit-rop job>/rop_models.json\", footage = \"100 ft\"\n"
         "  (one problem per window, with the fit's normals and bit: no [normals] or [bit] diameter beside it)\n";
}

}  // namespace derrick::app
