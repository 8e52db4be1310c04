#pragma once

#include <functional>
#include <string>
#include <vector>

#include "derrick/solvers/residual_model.h"
#include "derrick/solvers/solver_status.h"
#include "derrick/solvers/step_info.h"
#include "derrick/solvers/bounded_parameter.h"

namespace derrick::solvers {

/// Controller tuning against step-response requirements, the way the thesis used Simulink Design
/// Optimization (5.2, 10.4.3): "rise time < 0.3 s, settling time < 1 s, overshoot < 1 %" becomes a
/// constrained optimisation over the gains.
///
/// The response model is a closed-loop step simulation seen as a ResidualModel, but its
/// "residuals" are the sampled response itself, y_k at t_k = k·sample_time (k = 0 … m−1), not
/// errors: do not scale them by √dt as for least-squares tuning. The step goes from 0 to
/// `target` at `step_time` (see ComputeStepInfo for how the record is read).
///
/// Usage:
///
///   ResidualModelOf<ClosedLoopStep> response(ClosedLoopStep{...}, 3, 1001);  // y_0 … y_1000
///   RequirementProblem problem;
///   problem.parameters = {{"kp", 1.0, 0.0, 50.0, 1.0}, {"ki", 2.0, 0.0, 100.0, 1.0}, ...};
///   problem.response = &response;
///   problem.sample_time = 0.002;
///   problem.target = 1.0;
///   problem.requirements = {.rise_time = 0.3, .settling_time = 1.0, .overshoot = 0.01};
///   RequirementResult r = SolveRequirements(problem, {.method = RequirementMethod::kCobyla});
///   if (!r.met) { /* r.checks says which requirement failed and by how much; r.status kInfeasible */ }
///
/// Formulation. With z = p/scale (BoundedParameter) inside the scaled bounds:
///
///   min  J(p)/J(p₀),  J = Σ_k sample_time·(r_k − y_k)²   (the ISE; r_k = target from step_time on, 0 before)
///   s.t. g_i(p) = (value_i(p) − bound_i)/bound_i ≤ 0   for every finite requirement i,
///
/// with value_i from ComputeStepInfo. Where a characteristic is infinite (the response never
/// reaches 90 %, or has not settled at the end of the record), g_i uses a finite stand-in that
/// grows with the shortfall, so that the optimisers see a direction back to feasibility rather
/// than inf: rise time ≈ D·(1 + (0.9 − max v)/0.9), settling time ≈ D·(1 + excess/band), with D the
/// record's duration after the step and excess the final distance outside the band (fraction of
/// |target|).
///
/// The requirement functions are not smooth: overshoot is a maximum over samples, and settling time
/// jumps when an oscillation peak leaves the band. This is why the NLopt methods are derivative
/// free. The Ipopt method instead replaces the characteristics by the smooth envelope
/// formulation (see RequirementMethod::kIpoptEnvelope).
///
/// A response evaluation that fails (Evaluate returns false: the loop diverged) counts as an
/// objective of 1e4 and every g_i = 100, a wall the derivative-free methods step back from.
/// Ipopt is told the evaluation failed instead, so that its line search backtracks.
enum class RequirementMethod {
  /// NLopt LN_COBYLA, local, with the requirements as inequality constraints. The default.
  kCobyla,
  /// NLopt LN_BOBYQA on J/J₀ + μ·Σ max(0, g_i)², μ = 100 (BOBYQA handles bounds only). The
  /// penalty's minimiser lies slightly outside an active requirement, so the result is the best
  /// evaluated point that meets every requirement (see RequirementResult::parameters).
  kBobyqa,
  /// NLopt GN_ISRES, global (stochastic ranking evolution), with the inequality constraints. Needs
  /// finite bounds on every parameter. Seeded from RequirementOptions::seed for repeatable runs.
  kIsres,
  /// NLopt GN_CRS2_LM (controlled random search) on the penalised objective with half of the
  /// evaluation budget, then COBYLA with the real constraints, from the best point the search
  /// found (by the requirements, see SolveRequirements). Finite bounds, seeded.
  kCrs2Local,
  /// Ipopt on Simulink Design Optimization's envelope formulation, with exact gradients from the
  /// TuningJet evaluation of the response and a limited-memory quasi-Newton Hessian. Per sample k
  /// after the step (τ_k = t_k − step_time, v_k = y_k/target, so a negative target is mirrored):
  ///   upper edge U_k = 1 + overshoot, and 1 + band from the settling time on;
  ///   lower edge L_k = 0.9 from the rise time on, and 1 − band from the settling time on;
  ///   both tightened to 1 ± steady_state_error over the last 5 % of the record.
  /// "From T on" starts at the last sample at or before step_time + T, so that meeting the edge
  /// there bounds the interpolated crossing time of ComputeStepInfo by T. The lower edge at 0.9
  /// from the rise time on bounds t₉₀ − step_time, which is at least the 10→90 % rise time: the
  /// envelope is conservative for rise time, as in Simulink Design Optimization.
  /// Each edge is one smooth (C¹) constraint, the sum of squared violations
  ///   c = Σ_k max(0, v_k − (U_k − δ))²  ≤ ε   (and likewise for L_k + δ),   ε = 1e-8, δ = 2√ε,
  /// in units of target², passed to Ipopt as c/ε ≤ 1. A sum rather than a Kreisselmeier–Steinhauser
  /// maximum, because the KS function's conservatism (up to ln(m)/ρ) would either eat the 1 %
  /// overshoot allowance or, with a large ρ, make the constraint too curved for a quasi-Newton
  /// Hessian. c ≤ ε still allows a violation of √ε at one sample, so the edges are drawn δ = 2√ε
  /// inside the requirement: a point Ipopt accepts, at its own feasibility tolerance on c, meets the
  /// envelope itself. Ipopt checks the budget and the time limit once per iteration, so it may
  /// overrun max_evaluations by one iteration's line search.
  kIpoptEnvelope,
};

std::string ToString(RequirementMethod method);
/// "cobyla", "bobyqa", "isres", "crs2", "ipopt" (ToString's spellings); InputError otherwise.
RequirementMethod ParseRequirementMethod(const std::string& name);

struct RequirementProblem {
  std::vector<BoundedParameter> parameters;
  /// Not owned. num_parameters() == parameters.size(); num_residuals() = m ≥ 3 samples of y.
  const ResidualModel* response = nullptr;
  double sample_time = 0.0;  ///< s, > 0: t_k = k·sample_time
  double step_time = 0.0;    ///< s, at least 2 samples at or after it
  double target = 0.0;       ///< the step's size, ≠ 0 (y is a deviation from the pre-step value)
  StepRequirements requirements;  ///< at least one finite bound
};

struct RequirementOptions {
  RequirementMethod method = RequirementMethod::kCobyla;
  /// Response simulations the optimiser may spend (a TuningJet pass counts as one). ISRES and CRS2
  /// sample a population of 20·(n+1) and 10·(n+1) points first: give them a few hundred at least.
  int max_evaluations = 400;
  /// The seed of NLopt's random generator for kIsres and kCrs2Local. NLopt's generator is global,
  /// so do not run two seeded solves on different threads at once.
  unsigned seed = 1;
  double max_seconds = 60.0;  ///< wall-clock limit of the optimisation
  /// Jet passes run on up to this many threads at once (kIpoptEnvelope, ⌈n/4⌉ passes per gradient).
  int threads = 1;
  /// Called after every response simulation in double (progress printing); may be empty.
  /// `objective` is J/J₀ (the optimiser's objective, without penalty), `worst_violation` is
  /// max(0, max_i g_i) (0 when every requirement is met).
  std::function<void(int evaluation, double objective, double worst_violation)> on_evaluation;
};

/// The outcome of a run, a value (DESIGN.md §5). Only a malformed problem throws (InputError).
///
/// The job succeeded when `met`. `status` (solvers::SolverOutcome) says how the run ended:
/// - kFailed: the response could not be simulated (at the start, or again at the returned
///   parameters) or the optimiser failed as software; `met` is false;
/// - kInfeasible: the optimiser ran, but no point it evaluated meets every requirement (not a proof
///   that none exists: a global method or another start may find one);
/// - otherwise, with every requirement met, the optimiser's own end: kConverged when its stopping
///   test held (Ipopt: Solve_Succeeded, the KKT error of the envelope problem at most 1e-6, in
///   `optimality`; the NLopt methods have no first-order measure: their x or f tolerance, COBYLA's
///   and BOBYQA's trust region shrunk to 1e-4 scale units), kIterationLimit when the evaluation
///   budget ran out first, kTimeLimit when max_seconds did, kStalled for every other end (round-off,
///   Ipopt's acceptable level or a restoration failure).
/// iterations are Ipopt's iterations, or the NLopt method's evaluations; final_cost is the ISE J
/// (units of y² times s) at `parameters`, from the separate simulation (NaN where it could not be
/// simulated); `termination` is the optimiser's own words.
struct RequirementResult : SolverOutcome {
  bool met = false;                ///< every check met, at `parameters`
  std::vector<double> parameters;  ///< p units, within the bounds
  /// Step characteristics at the initial and at the returned parameters. `final` and `checks` come
  /// from a separate double simulation at `parameters`, whichever method ran.
  StepInfo initial, final;
  std::vector<RequirementCheck> checks;
  /// The ISE J at the start (NaN where it could not be simulated); the optimiser minimised
  /// final_cost/initial_cost.
  double initial_cost = 0.0;
  int evaluations = 0;  ///< response simulations, double and TuningJet passes
  double wall_s = 0.0;
};

/// Tunes the parameters so that the step response meets the requirements, by `options.method`.
///
/// The returned parameters are the best point the optimiser evaluated, judged by the requirements
/// themselves (ComputeStepInfo), not by the method's surrogate (penalty, envelope): among the points
/// that meet every requirement the one with the smallest ISE, else the one with the smallest worst
/// violation. Ipopt's final iterate is one of the candidates; it is usually the answer, but a trial
/// point outside the (conservative) envelope that meets the requirements with a smaller ISE wins.
/// A start at which the response cannot be simulated is a kFailed result, not an exception.
///
/// Throws InputError for a malformed problem: invalid parameters (ValidateBoundedParameters), no or
/// a mismatched response model, fewer than 3 samples, a non-positive sample time, a zero target, a
/// step time with fewer than 2 samples after it, invalid requirements or none finite, a global
/// method with an infinite bound (|bound| ≥ 1e300), or max_evaluations < 1, max_seconds ≤ 0,
/// threads < 1.
RequirementResult SolveRequirements(const RequirementProblem& problem, const RequirementOptions& options);

}  // namespace derrick::solvers
