#pragma once

// WOB/RPM optimisation (3.7) with Ipopt, exact first and second derivatives by automatic
// differentiation of the Bourgoyne–Young model (lib/model/rop_model.h), and NLopt's SLSQP as an
// independent cross-check. All quantities SI.
//
// Two formulations:
// - Bit run (objective kMinCostPerFoot with one interval): the classic problem of the textbook's 5.7,
//   the bit drills at constant (W, N) until its teeth reach final_wear; minimise
//   (Cb + Cr·(tb + tt))/ΔD over (W, N). Where the optimum is interior, W/d equals (3.38).
// - Schedule (kMaxRop, or several intervals): intervals i = 1 … n of given footage ΔDi drilled in
//   sequence by one bit; variables (Wi, Ni, hi), hi the tooth wear at the end of interval i. Interval
//   i takes ti = ΔDi / ROPi(Wi, Ni, h(i−1)) and wears the teeth by
//     hi − h(i−1) = ti · r(Wi, Ni) / (1 + H2·h(i−1))    (equality constraint i)
//   with 0 ≤ hi ≤ final_wear, so the bit survives the run. kMaxRop minimises Σ ti (the run's average
//   ROP is maximal); kMinCostPerFoot minimises (Cb + Cr·(tt + Σ ti))/Σ ΔDi, the same minimiser for a
//   fixed run, reported in $/m. The constraints of interval i involve only (Wi, Ni, h(i−1), hi): the
//   Jacobian and the Lagrangian's Hessian are banded, so Ipopt's sparse linear algebra (MUMPS) scales
//   to thousands of intervals.
// Limits (each optional but the bounds): Wmin ≤ W ≤ Wmax (the WOB limiter's 650 lb), Nmin ≤ N ≤ Nmax
// (ωmax = 220 rpm); top-drive torque π·Rb²·ε·ROP/N + c·N ≤ Tmax, the drag-bit cutting torque (3.34)
// with depth of cut d = 2π·ROP/N plus the string's viscous drag; drawworks power
// (hook load − W)·ROP ≤ Pmax; and no stick-slip, N ≥ Nmin(W) from a table (the safe region a torsional
// simulation maps). Infeasible limits come back as status kInfeasible, never as an optimum.
//
// The outcome (DrillingSolution, a solvers::SolverOutcome) in the common vocabulary:
// - Ipopt: kConverged is Ipopt's Solve_Succeeded, its overall KKT error (the scaled NLP error, in
//   `optimality`) at most DrillingOptions::tolerance; "solved to an acceptable level" (the error at
//   most Ipopt's acceptable_tol for 15 iterations, not tol) and a search direction that became too
//   small are kStalled; Ipopt's local infeasibility is kInfeasible, its iteration and CPU-time limits
//   kIterationLimit and kTimeLimit, anything else kFailed. iterations are Ipopt's.
// - SLSQP (the cross-check): no KKT error is measured. kConverged is NLopt's own stop on the x or
//   f tolerance, with the constraints checked at the answer: any relative violation above 1e-6 is
//   kInfeasible; the evaluation and time limits are kIterationLimit and kTimeLimit, round-off
//   kStalled. iterations count objective evaluations.
// - Crossed bounds are kInfeasible before any solver runs, a proof that no point exists.
// final_cost is the objective: s (kMaxRop: Σ ti) or $/m (kMinCostPerFoot).

#include <string>
#include <numbers>
#include <vector>

#include "derrick/model/rop_model.h"
#include "derrick/solvers/solver_status.h"

namespace derrick::solvers {

struct DrillingInterval {
  double footage = 30.48;  ///< m (schedule only)
  model::BourgoyneYoungCoefficients coefficients;
  model::BitConditions<double> conditions{0.0, 0.0};  ///< depth, bit, pressures, jet force; W and N unused
  double rock_stiffness = 0.0;  ///< Pa, ε of (3.34); 0 with no torque limit
};

struct DrillingLimits {
  double min_wob = 0.0, max_wob = 650.0 * 4.4482216152605;  ///< N
  double min_rotary_speed = 0.0, max_rotary_speed = 220.0 * 0.10471975511965977;  ///< rad/s
  double max_torque = 0.0;          ///< N·m, 0: no limit
  double string_damping = 0.0;      ///< N·m·s/rad, the viscous part of the top-drive torque
  double max_drawworks_power = 0.0;  ///< W, 0: no limit
  double hook_load = 0.0;           ///< N, the string's buoyed weight
  /// The stick-slip safe region: N ≥ Nmin(W), linear between the points, held beyond them.
  std::vector<double> stick_slip_wob, stick_slip_min_speed;  ///< N, rad/s
};

/// The limit functions of an interval at (W, N) with rate of penetration `rop`, as the optimiser
/// constrains them and a map of the problem draws them (any scalar, for the derivatives).
/// Nmin(W) of the stick-slip safe region: linear between its points, held beyond them.
template <typename T>
T StickSlipMinSpeed(const DrillingLimits& l, const T& w) {
  const auto& x = l.stick_slip_wob;
  const auto& y = l.stick_slip_min_speed;
  if (w <= T(x.front())) return T(y.front());
  for (size_t k = 1; k < x.size(); ++k) {
    if (w <= T(x[k])) return T(y[k - 1]) + (w - x[k - 1]) * ((y[k] - y[k - 1]) / (x[k] - x[k - 1]));
  }
  return T(y.back());
}
/// The top-drive torque: the bit's cutting torque (3.34) plus the string's viscous torque, N·m.
template <typename T>
T TopDriveTorque(const DrillingInterval& iv, const DrillingLimits& l, const T& rop, const T& n) {
  const double rb = 0.5 * iv.conditions.bit_diameter;
  return std::numbers::pi * rb * rb * iv.rock_stiffness * rop / n + l.string_damping * n;
}
/// The drawworks power that lowers the string at the rate of penetration, W.
template <typename T>
T DrawworksPower(const DrillingLimits& l, const T& w, const T& rop) {
  return (l.hook_load - w) * rop;
}

enum class DrillingObjective { kMaxRop, kMinCostPerFoot };

struct DrillingProblem {
  DrillingObjective objective = DrillingObjective::kMaxRop;
  std::vector<DrillingInterval> intervals;
  model::BourgoyneYoungNormals normals;
  model::ToothWearModel wear;
  model::DrillingCosts costs;
  DrillingLimits limits;
  double initial_wear = 0.0;
};

enum class DrillingMethod { kIpopt, kSlsqp };

struct DrillingOptions {
  DrillingMethod method = DrillingMethod::kIpopt;
  double tolerance = 1e-10;  ///< Ipopt's tol / SLSQP's relative x tolerance
  int max_iterations = 3000;
};

struct IntervalSolution {
  double wob = 0, rotary_speed = 0, rop = 0, torque = 0, drawworks_power = 0;
  double wear_start = 0, wear_end = 0, time = 0;  ///< fraction, fraction, s
  std::vector<std::string> active;  ///< the limits this interval sits on ("max_wob", "max_torque", …)
};

/// The optimum and its outcome (the top of this header); `termination` is the solver's own words.
struct DrillingSolution : SolverOutcome {
  double cost_per_metre = 0, mean_rop = 0, footage = 0, bit_life = 0;  ///< $/m, m/s, m, s
  std::vector<IntervalSolution> intervals;
  double solve_s = 0;
};

/// Throws InputError for an empty or inconsistent problem (bounds crossed, W beyond the wear
/// model's (W/d)max or below the threshold, a stick-slip table that is not increasing).
DrillingSolution OptimizeDrilling(const DrillingProblem& problem, const DrillingOptions& options = {});

}  // namespace derrick::solvers
