#include "derrick/solvers/drilling_optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "drilling_backends.h"
#include "drilling_formulation.h"

namespace derrick::solvers {
namespace {

using drilling::ConstraintName;
using drilling::Evaluator;
using drilling::Formulation;
using drilling::kConstraintCount;
using drilling::kPower;
using drilling::kStick;
using drilling::kTorque;

void Validate(const DrillingProblem& p) {
  const std::string where = "drilling optimisation";
  if (p.intervals.empty()) throw InputError(where + ": no interval");
  const DrillingLimits& l = p.limits;
  if (!(l.max_wob > 0.0) || !(l.max_rotary_speed > 0.0) || l.min_wob < 0.0 || l.min_rotary_speed < 0.0) {
    throw InputError(where + ": the WOB and rotary-speed limits must be positive (max) and non-negative (min)");
  }
  if (l.stick_slip_wob.size() != l.stick_slip_min_speed.size() || l.stick_slip_wob.size() == 1) {
    throw InputError(where + ": the stick-slip table needs as many speeds as WOBs, at least 2 points");
  }
  for (size_t k = 1; k < l.stick_slip_wob.size(); ++k) {
    if (!(l.stick_slip_wob[k] > l.stick_slip_wob[k - 1])) throw InputError(where + ": the stick-slip WOBs must increase");
  }
  for (size_t i = 0; i < p.intervals.size(); ++i) {
    const DrillingInterval& iv = p.intervals[i];
    if (!(iv.footage > 0.0) || !(iv.conditions.bit_diameter > 0.0) || iv.rock_stiffness < 0.0) {
      throw InputError(where + ": interval " + std::to_string(i + 1) +
                       " needs a positive footage and bit diameter and a non-negative rock stiffness");
    }
  }
  if (!(p.wear.final_wear > p.initial_wear) || p.initial_wear < 0.0 || !(p.wear.max_wob_per_diameter > 4.0) ||
      !(p.wear.abrasiveness_h > 0.0)) {
    throw InputError(where + ": tooth wear needs 0 <= initial < final wear, (W/d)max > 4 klb/in and tauH > 0");
  }
}

}  // namespace

DrillingSolution OptimizeDrilling(const DrillingProblem& p, const DrillingOptions& o) {
  Validate(p);
  const auto start = std::chrono::steady_clock::now();
  const Formulation f(p);
  const Evaluator e(f);
  DrillingSolution out;
  std::vector<double> lo, hi;
  f.Bounds(lo, hi);
  for (int k = 0; k < f.num_variables(); ++k) {
    if (lo[k] > hi[k]) {
      out.status = SolverStatus::kInfeasible;
      out.termination = "the bounds cross (e.g. the minimum WOB or RPM above the maximum, or the WOB limit below the "
                    "threshold weight): no feasible point";
      return out;
    }
  }
  std::vector<double> x;
  static_cast<SolverOutcome&>(out) =
      o.method == DrillingMethod::kIpopt ? drilling::RunIpopt(f, e, o, x) : drilling::RunSlsqp(f, e, o, x);
  out.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (x.size() != static_cast<size_t>(f.num_variables())) return out;
  out.final_cost = e.Objective(x.data());
  std::vector<double> g_lo, g_hi;
  f.ConstraintBounds(g_lo, g_hi);
  double time = 0.0, footage = 0.0;
  for (int i = 0; i < f.intervals(); ++i) {
    double v[4], obj, g[kConstraintCount];
    f.Gather(i, x.data(), v, false);
    f.Local(i, v, &obj, g);
    const DrillingInterval& iv = p.intervals[static_cast<size_t>(i)];
    model::BitConditions<double> c = iv.conditions;
    c.wob = v[0], c.rotary_speed = v[1], c.tooth_wear = v[2];
    IntervalSolution s;
    s.wob = v[0];
    s.rotary_speed = v[1];
    s.rop = model::BourgoyneYoungRop(iv.coefficients, p.normals, c);
    s.torque = g[kTorque];
    s.drawworks_power = g[kPower];
    s.wear_start = v[2];
    const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); };
    if (near(v[0], lo[f.Global(i, 0)])) s.active.push_back("min_wob");
    if (near(v[0], hi[f.Global(i, 0)])) s.active.push_back("max_wob");
    if (near(v[1], lo[f.Global(i, 1)])) s.active.push_back("min_rotary_speed");
    if (near(v[1], hi[f.Global(i, 1)])) s.active.push_back("max_rotary_speed");
    if (f.enabled(kTorque) && near(g[kTorque], p.limits.max_torque)) s.active.push_back(ConstraintName(kTorque));
    if (f.enabled(kPower) && near(g[kPower], p.limits.max_drawworks_power)) s.active.push_back(ConstraintName(kPower));
    if (f.enabled(kStick) && std::abs(g[kStick]) <= 1e-6 * std::max(1.0, v[1])) s.active.push_back(ConstraintName(kStick));
    if (f.bit_run()) {
      const model::BitRun<double> run = model::BitRunAt(iv.coefficients, p.normals, p.wear, c);
      s.wear_end = p.wear.final_wear;
      s.time = run.life;
      footage = run.footage;
      time = run.life;
      out.cost_per_metre = out.final_cost;
    } else {
      s.wear_end = v[3];
      s.time = iv.footage / s.rop;
      if (near(v[3], p.wear.final_wear)) s.active.push_back("final_wear");
      time += s.time;
      footage += iv.footage;
    }
    out.intervals.push_back(s);
  }
  out.footage = footage;
  out.bit_life = time;
  out.mean_rop = time > 0.0 ? footage / time : 0.0;
  if (!f.bit_run()) {
    out.cost_per_metre = (p.costs.bit_cost + p.costs.rig_rate * (p.costs.trip_time_h + time / units::kHour)) / footage;
  }
  return out;
}

}  // namespace derrick::solvers
