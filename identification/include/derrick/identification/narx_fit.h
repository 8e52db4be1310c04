#pragma once

#include <string>
#include <vector>

#include "derrick/identification/narx_model.h"
#include "derrick/identification/nonlinear_fit.h"

namespace derrick::identification {

/// How term selection decides how many terms to keep.
enum class TermCriterion {
  kAic,  ///< N·ln(σ²_k) + 2k: Akaike
  kBic,  ///< N·ln(σ²_k) + k·ln N: Schwarz, the stricter (the default)
  kErr,  ///< stop once the unexplained part 1 − Σ ERR falls below err_tolerance
};

/// How terms are chosen.
enum class TermSelectionMethod {
  /// FROLS: by the error-reduction ratio of the one-step-ahead regression (fast; the classic).
  kFrols,
  /// By the free-run (simulation) error, with pruning (Piroddi and Spinelli 2003, "SEMP"): slower,
  /// and the remedy where one-step selection keeps terms that fit the next sample but make the
  /// model drift or diverge in simulation.
  kSimulationError,
};

/// What to fit: the lags (and channels), the polynomial degree of the candidate terms, and the
/// selection rule. With several outputs every output's equation is selected on its own with these
/// settings (max_terms is per output).
struct NarxSpec {
  NarxOrders orders;
  int degree = 2;          ///< candidates: every monomial of degree 0 … degree (CandidateTerms)
  int max_terms = 20;      ///< selection stops at this many terms whatever the criterion says
  TermCriterion criterion = TermCriterion::kBic;
  double err_tolerance = 1e-4;  ///< for kErr
  TermSelectionMethod selection = TermSelectionMethod::kFrols;
  double sample_time = 1.0;     ///< s, copied into the model
};

/// Throws InputError unless the orders are valid, 1 ≤ degree ≤ 5, 1 ≤ max_terms ≤ the number of
/// candidates (of every output's equation), the candidates number at most 5000, 0 < err_tolerance < 1,
/// and simulation-error selection is asked of a single-output model only.
void ValidateNarxSpec(const NarxSpec& spec, const std::string& where);

/// One step of forward-regression orthogonal least squares.
struct SelectedTerm {
  NarxTerm term;
  double err = 0.0;        ///< error-reduction ratio: the share of Σy² this term explains (after the earlier ones)
  double criterion = 0.0;  ///< the information criterion with the terms so far (NaN for kErr)
  /// kSimulationError: Σ (y − ŷ)² in free run with the terms so far (their one-step coefficients),
  /// and the terms pruned after this one was added. NaN / empty for FROLS.
  double free_run_cost = 0.0;
  std::vector<NarxTerm> pruned;
};

/// The outcome of term selection for one output's equation.
struct OutputTermSelection {
  std::vector<SelectedTerm> steps;  ///< every term tried, in the order chosen (up to max_terms)
  /// The chosen step: FROLS's model is its first `kept` terms; simulation-error selection's is the
  /// set after step `kept`'s pruning (model.terms says which, and how many).
  int kept = 0;
  int candidates = 0;
  int rows = 0;                     ///< regression rows: Σ_e (n_e − max(max_lag, init))
};

/// The outcome of term selection: the first output's selection (a SISO model's only one) in the
/// fields it inherits, the other outputs' in other_outputs, and the model of every output's kept
/// terms.
struct TermSelection : OutputTermSelection {
  std::vector<OutputTermSelection> other_outputs;  ///< outputs 1, 2, … (empty for one output)
  NarxModel model;                  ///< the kept terms, their coefficients by least squares (one step ahead)

  const OutputTermSelection& output(int j) const { return j == 0 ? *this : other_outputs[j - 1]; }
};

/// FROLS (Billings, Korenberg and Chen 1989; sysidentpy's FROLS): the candidate terms evaluated on the
/// measured data (one step ahead), chosen one at a time by the largest error-reduction ratio
///
///   ERR_j = (w_jᵀy)² / ((w_jᵀw_j)(yᵀy)),   w_j the candidate orthogonalised against the chosen ones,
///
/// (modified Gram–Schmidt, kept up to date after each choice), and the number of terms chosen by the
/// criterion's minimum over 1 … max_terms (or its ERR threshold). The kept terms' coefficients are
/// then the least-squares solution on the original (not orthogonalised) regressors. A candidate
/// whose orthogonal part is below 1e-10 of its norm is collinear with the chosen ones and skipped.
/// Rows start at max(max_lag, init_samples) in each experiment. Throws InputError for bad data or
/// spec, or when there are fewer rows than 2 × max_terms.
///
/// Several outputs (MATLAB's nlarx, sysidentpy's MIMO models): one MISO regression per output j, its
/// candidates every monomial of φ_j (the past values of every output, the lagged values of every
/// input), its target y_j(t), selected by FROLS on its own. The one-step regressions are independent
/// (they read measured outputs); the equations meet again in the free-run refinement (FitNarx).
///
/// With kSimulationError each candidate is scored instead by the free-run error Σ (y − ŷ)² of the
/// chosen terms plus it, all with their one-step least-squares coefficients (from the Gram matrix
/// of the candidates, so a score costs one small solve and one simulation), from each record's first
/// max_lag() measured outputs (or rest, with from_rest); after each addition a term whose removal
/// lowers that error is pruned. The criterion is then on the free-run error (kErr: stop when the
/// free-run cost falls by less than err_tolerance of itself).
TermSelection SelectNarxTerms(const NarxSpec& spec, const std::vector<std::vector<double>>& u_experiments,
                              const std::vector<std::vector<double>>& y_experiments, int init_samples,
                              bool from_rest = false);
/// The same on records of spec.orders.inputs inputs and spec.orders.outputs outputs (the SISO form
/// above is this with one of each).
TermSelection SelectNarxTerms(const NarxSpec& spec, const std::vector<MimoRecord>& records, int init_samples,
                              bool from_rest = false);

/// The NARX fit: the selection's result refined on the simulation error (free run) by the
/// least-squares engine with exact Jacobians (Jets through SimulateNarx), as the block-oriented
/// fits are (nonlinear_fit.h: multi-start, threads, initial states). Each record starts from rest
/// (ŷ = 0 over the first max_lag() samples) unless options.estimate_initial_state fits its initial
/// state with the model, starting from its first max_lag() measured outputs. `final_cost` and
/// `fit_percent` are the simulation error's: what is reported.
struct NarxFit : NonlinearFit<NarxModel> {
  TermSelection selection;
  TermSelectionMethod selection_method = TermSelectionMethod::kFrols;
  /// Σ (y − ŷ)² in free run of the selection's model (the one-step fit), before refinement; +inf
  /// when it diverges in free run.
  double selection_free_run_cost = 0.0;
};

/// Refines a given model (its terms are kept, its coefficients are the start) on the simulation error;
/// the selection is left empty. Throws InputError for a malformed model or one that diverges in free
/// run on the data.
NarxFit FitNarx(const NarxModel& initial, const std::vector<std::vector<double>>& u_experiments,
                const std::vector<std::vector<double>>& y_experiments, const NonlinearFitOptions& options);

NarxFit FitNarx(const NarxSpec& spec, const std::vector<std::vector<double>>& u_experiments,
                const std::vector<std::vector<double>>& y_experiments, const NonlinearFitOptions& options);

/// The same on records of several inputs and outputs (the SISO forms above are these with one of each).
NarxFit FitNarx(const NarxModel& initial, const std::vector<MimoRecord>& records, const NonlinearFitOptions& options);
NarxFit FitNarx(const NarxSpec& spec, const std::vector<MimoRecord>& records, const NonlinearFitOptions& options);

}  // namespace derrick::identification
