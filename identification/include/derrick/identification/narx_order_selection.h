#pragma once

// The lag order of a polynomial NARX chosen on the estimation data (MATLAB's arxstruc/selstruc
// for nlarx, done on the free-run error the model is judged by): a NARX of each candidate lag
// n (ny = nu = n, the spec's nk, degree and term selection) is selected and refined as FitNarx
// does, and the lag with the smallest Bayesian information criterion of its free-run error wins,
//   BIC = N·ln(SSE/N) + k·ln N,
// N the fitted samples of all records, k the refined coefficients plus the fitted initial states
// (max_lag values per record with estimate_initial_state). The validation data play no part.
// Without the penalty the longest lag always fits the estimation record best.

#include <vector>

#include "derrick/identification/narx_fit.h"

namespace derrick::identification {

struct NarxOrderCandidate {
  int lag = 0;
  int terms = 0;           ///< the refined model's terms
  int parameters = 0;      ///< k of the BIC
  double cost = 0.0;       ///< Σ (y − ŷ)² in free run over the fitted samples; +inf when the fit failed
  double bic = 0.0;        ///< +inf when the fit failed
  std::string status;      ///< the solver's status, or why the candidate failed
};

struct NarxOrderSelection {
  NarxFit fit;             ///< the chosen lag's fit
  int chosen_lag = 0;
  std::vector<NarxOrderCandidate> candidates;  ///< in the order of `lags`
};

/// Fits `spec` at every lag of `lags` (each ≥ 1; spec.orders.ny and nu are replaced) and keeps the
/// lowest BIC. A candidate whose fit fails (diverges in free run, too few samples) is listed with
/// an infinite BIC; if every one fails, the first failure is rethrown. Throws InputError for an
/// empty or non-positive lag list.
NarxOrderSelection SelectNarxOrder(const NarxSpec& spec, const std::vector<int>& lags,
                                   const std::vector<std::vector<double>>& u_experiments,
                                   const std::vector<std::vector<double>>& y_experiments,
                                   const NonlinearFitOptions& options);

/// The same on records of several channels: every channel pair gets the candidate lag (lag matrices
/// na and nb are replaced by it; the delays are kept), N counts every output's samples, k the
/// coefficients of every equation plus InitialStateSize() per record.
NarxOrderSelection SelectNarxOrder(const NarxSpec& spec, const std::vector<int>& lags, const std::vector<MimoRecord>& records,
                                   const NonlinearFitOptions& options);

}  // namespace derrick::identification
