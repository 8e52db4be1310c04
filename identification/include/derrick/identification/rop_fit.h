#pragma once

// Fitting rate-of-penetration models to logged drilling data (`derrick fit-rop`): least squares in
// log space, r = ln ROP_measured − ln ROP_model, on derrick's bounded least-squares engine, a robust
// loss against outliers (a log's connections, spikes and stalls) by iterative reweighting, and
// bounds on every coefficient.
//
// Models (oilfield units inside, SI at the interface, as lib/model/rop_model.h):
// - Bourgoyne–Young (3.37): a1 … a8. A coefficient whose input the log lacks is held at 0 and
//   reported as not estimated (its factor is then 1): a3 and a4 need the pore-pressure gradient and
//   the ECD, a7 the tooth wear, a8 a jet impact force, a2 the depth; the reduction is in the result.
// - Bingham: ROP = K·(W/d)^a5·N, coefficients [ln K, a5] (ROP ft/h, W/d klb/in, N rpm).
// - Warren (soft formation): ROP = (a·d³/(N^b·W²) + c/(N·d))^−1, coefficients [ln a, b, ln c] (the rock
//   strength S² of the original form is in a; d in in, W in klb).
//
//   const RopFitResult fit = FitRopModel(RopModelKind::kBourgoyneYoung, training, options);
//   const double rop = PredictRop(fit.model, sample);   // m/s
//   const RopScore score = ScoreRop(fit.model, holdout);  // R², RMSE on data the fit has not seen

#include <string>
#include <vector>

#include "derrick/model/rop_model.h"
#include "derrick/solvers/least_squares.h"

namespace derrick::identification {

/// One logged sample, SI. NaN marks an input the log does not have.
struct RopSample {
  double depth = 0;          ///< m (measured depth, used as TVD)
  double wob = 0;            ///< N
  double rotary_speed = 0;   ///< rad/s
  double rop = 0;            ///< m/s
  double jet_force = NAN;    ///< N
  double pore_gradient = NAN, ecd = NAN;  ///< kg/m³ equivalent densities
  double tooth_wear = NAN;   ///< fraction
};

enum class RopModelKind { kBourgoyneYoung, kBingham, kWarren };
std::string ToString(RopModelKind kind);
/// "bourgoyne_young", "bingham", "warren"; InputError otherwise.
RopModelKind ParseRopModelKind(const std::string& name);

struct RopModel {
  RopModelKind kind = RopModelKind::kBourgoyneYoung;
  std::vector<double> coefficients;  ///< BY: a1 … a8; Bingham: ln K, a5; Warren: ln a, b, ln c
  std::vector<std::string> names;
  std::vector<bool> estimated;       ///< false: held (input missing, or fixed by the caller)
  double bit_diameter = 0.2159;      ///< m
  model::BourgoyneYoungNormals normals;
};

/// The coefficients' names and literature bounds of each model (Bourgoyne & Young 1974; Bahari et al.
/// 2008 for a1 … a8 with ROP in ft/h), the fit's defaults.
struct RopCoefficientBounds {
  std::vector<std::string> names;
  std::vector<double> lower, upper, initial;
};
RopCoefficientBounds DefaultBounds(RopModelKind kind);

struct RopFitOptions {
  double bit_diameter = 0.2159;     ///< m
  model::BourgoyneYoungNormals normals;
  std::string loss = "huber";       ///< "huber", "cauchy" or "none"
  double loss_scale = 0.3;          ///< in ln(ROP): residuals beyond it count less than squared
  int max_iterations = 200;         ///< least-squares iterations per reweighting
  /// The least-squares method and its convergence test ([solver] of a fit-rop job).
  solvers::LeastSquaresMethod method = solvers::LeastSquaresMethod::kBoundedLevenbergMarquardt;
  double optimality_tolerance = 1e-8;
  /// Replace the default bounds (same sizes as DefaultBounds(kind)); empty: the defaults.
  std::vector<double> lower, upper;
};

/// The outcome, a value (DESIGN.md §5). From solvers::SolverOutcome: iterations are the least-squares
/// iterations over all reweightings; final_cost is the robustified cost ½Σρ(r²) at the end; status is
/// kConverged only when the robust problem's optimality measure (the engine's projected gradient,
/// relative to the cost, per box width of each coefficient) holds at fixed weights, kIterationLimit
/// also when the weights were still moving after 100 reweightings; `optimality` is that measure.
struct RopFitResult : solvers::SolverOutcome {
  RopModel model;
  int samples = 0;
  int reweightings = 0;             ///< robust-loss weight updates (0 for loss "none")
  std::vector<std::string> at_bound;  ///< estimated coefficients that ended on a bound
  std::string reduction;            ///< which Bourgoyne–Young coefficients were held, and why
};

/// Throws InputError for fewer samples than estimated coefficients + 1, non-finite or non-positive
/// ROP/WOB/RPM, or bad options.
RopFitResult FitRopModel(RopModelKind kind, const std::vector<RopSample>& samples, const RopFitOptions& options);

/// ROP of the model at the sample's inputs, m/s.
double PredictRop(const RopModel& model, const RopSample& sample);

/// Bourgoyne–Young coefficients of a BY model, for the optimiser (InputError for other kinds).
model::BourgoyneYoungCoefficients ToBourgoyneYoung(const RopModel& model);

struct RopScore {
  int samples = 0;
  double r2 = 0;        ///< 1 − Σ(ROP − ROP̂)²/Σ(ROP − mean)², in ROP (linear)
  double r2_log = 0;    ///< the same in ln ROP
  double rmse = 0;      ///< m/s
};
RopScore ScoreRop(const RopModel& model, const std::vector<RopSample>& samples);

}  // namespace derrick::identification
