#pragma once

#include <optional>
#include <string>
#include <vector>

#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/nonlinearity.h"
#include "derrick/identification/oe_model.h"
#include "derrick/identification/parameter_uncertainty.h"
#include "derrick/identification/wiener_hammerstein.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/solver_status.h"

namespace derrick::identification {

/// Fitting block-oriented models (MATLAB's nlhw, and Wiener–Hammerstein) on simulation error:
///
///   min over θ (and d_e)   Σ_e Σ_{t ≥ init_samples} (y_e(t) − ŷ_e(t; θ, d_e))²,
///
/// ŷ_e the free-run simulation of experiment e from rest, or from its initial state d_e when
/// estimate_initial_state is set. Each experiment is one residual block of
/// derrick::solvers' Levenberg–Marquardt (Ceres), with exact Jacobians from ceres::Jet through the
/// same templated simulation (SimulateHammersteinWiener / SimulateWienerHammerstein). `threads`
/// run the multi-start's starts side by side (each start is independent, so the result does not
/// depend on the thread count); threads left over split each Jacobian's ⌈p/4⌉ Jet passes.
///
///   HammersteinWienerSpec spec;
///   spec.input = ParseNonlinearity("saturation");
///   spec.output = ParseNonlinearity("poly(2)");
///   spec.orders = {2, 2, 1};
///   const HammersteinWienerFit fit = FitHammersteinWiener(spec, {u}, {y}, NonlinearFitOptions{});
///   std::vector<double> y_hat = Simulate(fit.model, u_validation);
///
/// How it works, and what to watch for:
/// - The start. Nonlinearities start as the identity (InitialParameters) on the signal that enters
///   them; the linear block is spec.initial_linear or a least-squares ARX(nf, nb, nk) fit with an
///   offset (FitArx with a constant term, arx.h), its poles reflected into the unit circle if needed;
///   the output's gain and offset are then fitted by linear least squares and given to a block that
///   can take them. A Wiener–
///   Hammerstein start puts the ARX fit in the first block (with both delays) and a pure delay in the
///   second. An ARX start carries little information when the best linear approximation of the
///   plant is near zero (an even nonlinearity, such as g(x) = 1 + 0.5·x², driven by a zero-mean
///   input); multi-start usually recovers from it (the tests' example does), otherwise give
///   initial_linear. An ARX start with zero static gain where the gauge needs unit gain throws.
/// - The gauge (HammersteinWienerGauge, WienerHammersteinGauge): parameters that trade off without
///   changing ŷ are eliminated, so the returned model is in that gauge. Compare it with a reference
///   after ApplyGauge on the reference.
/// - Stability. The residual returns false (the step is rejected) whenever a denominator F has a
///   root on or outside the unit circle (the Schur–Cohn test of denominator.h, the OE fit's), so LM
///   never accepts an unstable model; starts are built stable (StabilizeDenominator, reflected poles
///   no farther out than 0.995), and a start that still ends unstable is rejected.
/// - Saturation and dead-zone limits are bounded to their block's range (the 0.5 % … 99.5 %
///   quantiles of the signal entering it at the start, InitialParameters): a limit that no sample
///   reaches has a zero derivative and, once LM has pushed it there, never comes back. The price: a
///   block that clips nothing in the data is fitted with limits at those quantiles.
/// - Multi-start: start 0 is the start above; starts 1 … starts−1 perturb it (poles in radius and
///   angle, the other parameters by 15 % of their scale) with a std::mt19937 seeded by
///   std::seed_seq{seed, start}. The best final cost among the stable ends wins. The result is a function of (data, spec, options):
///   deterministic for a given seed.
/// - Cost per iteration: one double and ⌈p/4⌉ Jet simulations of every sample, plus the dense
///   linear solve (samples × p). Non-smooth blocks (saturation, dead zone, pwlinear kinks) have
///   one-sided derivatives at their corners; LM copes because few samples sit exactly on a corner.
struct NonlinearFitOptions {
  int init_samples = 0;  ///< initialisation window: simulated, not fitted (each experiment)
  int max_iterations = 100;  ///< LM iterations per start
  int starts = 3;            ///< multi-start with seeded perturbations; keep the best
  unsigned seed = 1;
  int threads = 1;  ///< starts in parallel, then Jet passes within a start
  /// The least-squares method and its convergence test ([solver] of an identify job).
  solvers::LeastSquaresMethod method = solvers::LeastSquaresMethod::kBoundedLevenbergMarquardt;
  double optimality_tolerance = 1e-8;
  bool freeze_linear = false;  ///< use the given linear block(s) as is (spec.initial_* or the model's)
  /// Estimate each experiment's initial state (the linear blocks' injections, oe_model.h) jointly
  /// with the model, instead of starting every record from rest.
  bool estimate_initial_state = false;
};

/// Throws InputError unless init_samples ≥ 0, max_iterations ≥ 1, starts ≥ 1 and threads ≥ 1.
void ValidateNonlinearFitOptions(const NonlinearFitOptions& options);

/// What to fit: the block kinds and orders, optionally with a linear start.
struct HammersteinWienerSpec {
  NonlinearitySpec input, output;
  OeOrders orders;
  double sample_time = 1.0;  ///< s, copied into the model
  /// The linear block to start from (or, with freeze_linear, to keep); orders must equal `orders`.
  /// Without it the start is a least-squares ARX fit (required with freeze_linear).
  std::optional<OeModel> initial_linear;
};

struct WienerHammersteinSpec {
  OeOrders first_orders;
  NonlinearitySpec nonlinearity;
  OeOrders second_orders;
  double sample_time = 1.0;
  /// Both or neither (with freeze_linear, both are required).
  std::optional<OeModel> initial_first, initial_second;
};

/// The least-squares engine's outcome vocabulary (converged only on the optimality measure).
using solvers::SolverStatus;
using solvers::ToString;

/// One start of a multi-start fit. From solvers::SolverOutcome: the start's LM outcome, final_cost
/// Σ (y − ŷ)² over fitted samples, its optimality measure.
struct NonlinearFitStart : solvers::SolverOutcome {
  double initial_cost = 0.0;       ///< Σ (y − ŷ)² over fitted samples at the (perturbed) start
  bool stable = true;              ///< false: ended with a root of F on or outside the unit circle; rejected
  double wall_s = 0.0;             ///< this start's solve
  double evaluation_s = 0.0;       ///< of which residuals and Jacobians (the simulations)
  double linear_solver_s = 0.0;    ///< of which LM's linear solves
};

/// The outcome, a value (DESIGN.md §5): only malformed input throws. From solvers::SolverOutcome: the
/// best start's status, termination, LM iterations and optimality, and final_cost
/// Σ_e Σ_{t ≥ init} (y − ŷ)² of the returned model. kFailed when every start failed or ended
/// unstable (the model is then the start); kConverged with 0 iterations when nothing was free.
template <class Model>
struct NonlinearFit : solvers::SolverOutcome {
  Model model;                  ///< the best start's, in the gauge of its structure
  std::vector<double> fit_percent;  ///< per experiment, 100·(1 − ‖y − ŷ‖/‖y − ȳ‖) over fitted samples (first output)
  std::vector<std::vector<double>> output_fit_percent;  ///< per experiment, per output (one for a single-output model)
  /// Per experiment, the estimated initial state (empty without estimate_initial_state).
  std::vector<std::vector<double>> initial_states;
  int best_start = 0;
  std::vector<NonlinearFitStart> starts;
  double wall_s = 0.0;          ///< all starts
  /// The linearised covariance s²(JᵀJ)⁻¹ of the free parameters (the gauge's derived ones left out)
  /// and the estimated initial states at the optimum (parameter_uncertainty.h), named "p0", "p1", …
  /// in the order of the free vector (a NARX fit names them by their terms) and "state e.i". Empty
  /// when the fit failed or left no degree of freedom.
  ParameterUncertainty uncertainty;
};
using HammersteinWienerFit = NonlinearFit<HammersteinWienerModel>;
using WienerHammersteinFit = NonlinearFit<WienerHammersteinModel>;

/// Fits a Hammerstein–Wiener model of the given structure from its own start (above).
/// u_experiments[e] and y_experiments[e] are one experiment's input and output, same length,
/// longer than init_samples, finite. Throws InputError for bad data, spec or options.
HammersteinWienerFit FitHammersteinWiener(const HammersteinWienerSpec& spec,
                                          const std::vector<std::vector<double>>& u_experiments,
                                          const std::vector<std::vector<double>>& y_experiments,
                                          const NonlinearFitOptions& options);

/// Refines a given model (its structure and parameters are the start; ApplyGauge is applied first,
/// which leaves ŷ unchanged). The model's F must be stable.
HammersteinWienerFit FitHammersteinWiener(const HammersteinWienerModel& initial,
                                          const std::vector<std::vector<double>>& u_experiments,
                                          const std::vector<std::vector<double>>& y_experiments,
                                          const NonlinearFitOptions& options);

WienerHammersteinFit FitWienerHammerstein(const WienerHammersteinSpec& spec,
                                          const std::vector<std::vector<double>>& u_experiments,
                                          const std::vector<std::vector<double>>& y_experiments,
                                          const NonlinearFitOptions& options);

WienerHammersteinFit FitWienerHammerstein(const WienerHammersteinModel& initial,
                                          const std::vector<std::vector<double>>& u_experiments,
                                          const std::vector<std::vector<double>>& y_experiments,
                                          const NonlinearFitOptions& options);

}  // namespace derrick::identification
