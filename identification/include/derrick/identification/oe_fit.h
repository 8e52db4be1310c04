#pragma once

// The output-error fit (MATLAB's `oe`, and `tfest` on discrete data): B and F that minimise the
// simulation error
//
//   V(θ) = Σ_experiments Σ_{t ≥ init_samples} (y(t) − ŷ(t; θ))²,   ŷ = B(q)/F(q)·u(t − nk) from rest,
//
// by Levenberg–Marquardt (derrick::solvers::SolveLeastSquares) with exact Jacobians: the residual
// is SimulateOe evaluated in ceres::Jet, the same code that simulates the model (DESIGN.md §3).
//
//   std::vector<Experiment> data = {{u, y}};
//   OeFitOptions options;
//   options.starts = 4;                       // ARX, IV and two perturbed copies
//   const OeFitResult fit = FitOe({/*nb=*/2, /*nf=*/2, /*nk=*/1}, data, /*sample_time=*/1.0, options);
//   if (!fit.stable) { /* a pole left on the unit circle: see 2. below */ }
//   const double percent = FitPercent(y, SimulateModel(fit.model, u));   // validation.h
//
// How the fit proceeds:
// 1. Starts. The ARX and IV estimates (arx.h) are computed and ordered by their simulation cost,
//    best first; an OeFitOptions::initial_model, if given, goes in front of them. Beyond those,
//    perturbed copies of the best linear start are made: each pole p of F moves to
//    |p|^(1+0.3ξ₁)·e^{i·arg p·(1+0.3ξ₂)}, ξ uniform in [−1, 1] from std::mt19937(seed) — a change of
//    up to ±30 % of the equivalent continuous pole log(p)/Ts, which keeps a stable pole stable —
//    and B is refitted to the moved F by linear least squares (exact: for fixed F the simulation
//    error is linear in B). The first `starts` of this list are refined.
// 2. Stability. The simulation error of an unstable model grows without bound over a long record,
//    and the OE criterion is not convex in F, so stability is enforced rather than hoped for
//    (MATLAB's 'EnforceStability'): a start whose F is not stable gets its poles on or outside the
//    unit circle reflected, p → 1/p̄ (which keeps |F(e^{iω})| up to a constant), no closer than
//    1e-9 to the circle (StabilizeDenominator, denominator.h), and B is refitted. During the
//    iterations, a step to an unstable F is rejected as a failed evaluation (the Schur–Cohn test on
//    the value of θ; the derivatives are unaffected), so Levenberg–Marquardt shrinks its trust
//    region and stays in the stable set.
//    When the data ask for an unstable model (an unstable or integrating plant, or a drift in the
//    record), the fit therefore ends on the boundary, with a pole within rounding of |p| = 1 and
//    `stable` true: look at OePoles(fit.model.f) (denominator.h) before trusting such a model.
//    Should the result have a pole on or outside the circle after all (the root finder and the
//    Schur–Cohn test disagreeing in the last digit), it is reflected and B refitted once more, and
//    `stable` reports what came out.
// 3. The start with the lowest cost wins; `start` names it.
//
// Misuse and limits:
// - init_samples discards the transient of a record that does not start at rest: those samples
//   are simulated but not fitted. estimate_initial_state estimates each experiment's initial state
//   (the injection of oe_model.h, MATLAB's 'InitialCondition','estimate') jointly with B and F, so
//   that a record that starts in motion needs no long window; estimate_offset adds the output
//   offset of a record that was not detrended (its starts are then fitted to the records minus
//   their mean). Validate such a model on other data with an initial state from that data's first
//   samples (initial_state.h).
// - The OE criterion has local minima. One start (the better of ARX and IV) is enough on data with
//   a decent signal-to-noise ratio and a persistently exciting input; raise `starts` for low SNR,
//   high orders or poorly damped poles.
// - The f coefficients of poles clustered near z = 1 (a slow plant sampled fast) are ill
//   conditioned: the poles move by about |Δf|/|p1 − p2|, and the continuous constant terms live in
//   1 + Σf = Π(1 − p_i). Sample so that the fastest time constant spans tens of samples, not
//   thousands: the thesis's STF1-C1 (time constants 690 s and 7560 s) is identified at Ts = 10 s;
//   a log at 0.01 s would be decimated first (see tests/identification/oe_fit_test.cc).
// - Input errors (orders, records, options) throw InputError; a run that stops at the iteration
//   limit is a result (`status` says so), never an exception (DESIGN.md §5).

#include <optional>
#include <string>
#include <vector>

#include "derrick/identification/experiment.h"
#include "derrick/identification/oe_model.h"
#include "derrick/solvers/least_squares.h"

namespace derrick::identification {

struct OeFitOptions {
  /// The first samples of each experiment are simulated but not fitted: the initialisation window
  /// (the transient from rest of a record that did not start at rest). 0 ≤ init_samples < length.
  int init_samples = 0;
  /// Levenberg–Marquardt iterations per start, ≥ 1.
  int max_iterations = 100;
  /// Starts refined (multi-start): the initial model if given, then ARX and IV in order of their
  /// cost, then perturbed copies of the best of those. ≥ 1.
  int starts = 1;
  /// Seed of the perturbed starts (std::mt19937), so a fit is reproducible.
  unsigned seed = 1;
  /// Experiments (residual blocks) evaluated in parallel, and Jet passes within one. ≥ 1.
  int threads = 1;
  /// The least-squares method and its convergence test ([solver] of an identify job).
  solvers::LeastSquaresMethod method = solvers::LeastSquaresMethod::kBoundedLevenbergMarquardt;
  double optimality_tolerance = 1e-8;
  /// An extra start tried first, e.g. the previous model of the same rig. Its orders and sample time
  /// must match the fit's; it is stabilised like every start.
  std::optional<OeModel> initial_model;
  /// Estimate each experiment's initial state (InitialStateSize values) with B and F.
  bool estimate_initial_state = false;
  /// Estimate the output offset (OeModel::offset), one for all experiments; else it stays 0 (or the
  /// initial model's).
  bool estimate_offset = false;
  /// Real poles the plant is known to have, held fixed (an integrator: {1.0}), counted in nf:
  /// F = F0·F̃ with F0 = Π (1 − p·q⁻¹). The fit estimates B and F̃ (nf − known poles) on the
  /// input filtered by 1/F0 (exact from rest: linear filters commute), so a plant that integrates,
  /// which no stable OE block holds, is fitted. F̃ is kept stable; `stable` reports F̃'s. With
  /// estimate_initial_state each record's state is then estimated for the whole model on its
  /// first init_samples samples, the model fixed (initial_state.h), since the filtered records do
  /// not carry the integrator's initial value. With a pole at 1 the input offset u0 is estimated
  /// too (OeModel::input_offset; a golden-section search on the cost), since an integrator turns
  /// any offset of the input into a drift. At most nf poles, each finite.
  std::vector<double> known_poles;
};

/// The outcome, a value (DESIGN.md §5). From solvers::SolverOutcome: the winning start's
/// Levenberg–Marquardt status, iterations, optimality and termination (with any stabilisation
/// applied to the result and the starts that could not be refined appended), and final_cost V(θ)
/// above, the sum of squared simulation errors over the fitted samples of all experiments. kFailed
/// when no start could be refined; the model is then the best start.
/// One start of an OE fit and where its refinement ended (a start that could not be refined has
/// status kFailed and its initial cost as final_cost).
struct OeFitStart : solvers::SolverOutcome {
  std::string name;  ///< "initial", "arx", "iv" or "perturbed k"
  double initial_cost = 0.0;  ///< V at the start
};

struct OeFitResult : solvers::SolverOutcome {
  OeModel model;
  /// All poles of F strictly inside the unit circle.
  bool stable = false;
  /// The winning start: "initial", "arx", "iv" or "perturbed k" (k from 1).
  std::string start;
  /// Per experiment, the estimated initial state (empty entries without estimate_initial_state).
  std::vector<std::vector<double>> initial_states;
  /// Every start, in the order tried: the spread of their final costs shows a cost with several minima.
  std::vector<OeFitStart> starts;
};

/// Fits B and F on simulation error; see the top of this header. Throws InputError for invalid
/// orders, sample time, experiments (each needs more than init_samples and at least
/// max(nf, nk + nb − 1) + 1 samples) or options.
OeFitResult FitOe(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time,
                  const OeFitOptions& options = {});

}  // namespace derrick::identification
