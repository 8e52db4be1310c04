#pragma once

// Model validation as MATLAB's `compare` and `resid` do it: how much of the measured output the
// model's free-run simulation explains, and whether what is left over still carries information
// (is correlated with itself, or with the input).
//
//   const std::vector<double> yhat = SimulateModel(fit.model, validation.u);   // free run from rest
//   const double fit_percent = FitPercent(validation.y, yhat);                 // compare's number
//   std::vector<double> e(validation.y.size());
//   for (size_t t = 0; t < e.size(); ++t) e[t] = validation.y[t] - yhat[t];
//   const CorrelationTest white = ResidualAutocorrelation(e);                   // resid, top plot
//   const CorrelationTest independent = InputResidualCrossCorrelation(validation.u, e);  // bottom
//   if (white.outside > 0 || independent.outside > 0) { /* dynamics left in e: raise the orders */ }
//
// Reading the correlation tests:
// - Under the hypothesis that e is white and independent of u, each normalised correlation at a
//   nonzero lag is asymptotically normal with variance 1/N, so the 99 % band is ±2.576/√N and about
//   1 % of the lags fall outside it by chance. One or two lags outside over 25 is not a verdict;
//   many, or a structured pattern (a slow decay, a periodic one), is.
// - For an output-error model only the cross-correlation test is meaningful evidence about the
//   transfer function: an OE model does not model the noise, so coloured output noise makes its
//   residual fail the autocorrelation test while the model itself is right. Cross-correlation at
//   positive lags (e(t) with past inputs u(t − τ)) means dynamics are missing; at negative lags it
//   means the input depends on past outputs (feedback, as in closed-loop rig data, where the test
//   does not apply as stated).
// - The cross-correlation band ±2.576/√N assumes e white (or u white); for a coloured residual
//   against a coloured input the true band is wider (MATLAB widens it by Σ ρ_e(k)ρ_u(k)).
// No mean is removed (as resid): a constant offset in e, a wrong DC gain or an undetrended record,
// shows up as correlation at every lag, which is the right verdict.
//
// Every function throws InputError for empty, mismatched or non-finite records and for
// normalisations that are undefined (a constant measured output in FitPercent, an all-zero
// residual or input in the correlation tests).

#include <vector>

#include "derrick/identification/oe_model.h"

namespace derrick::identification {

/// compare's NRMSE fit over samples skip … N−1: 100·(1 − ‖y − ŷ‖/‖y − ȳ‖), ȳ the mean of those y.
/// 100 is a perfect fit, 0 is as good as the constant ȳ, and it is negative for worse than that.
double FitPercent(const std::vector<double>& y, const std::vector<double>& yhat, int skip = 0);

/// √(mean((y − ŷ)²)) over samples skip … N−1, in y's units.
double RmsError(const std::vector<double>& y, const std::vector<double>& yhat, int skip = 0);

/// The model's free-run output B/F·u + offset (SimulateOe), what compare plots against y: from
/// rest, or from an initial state (InitialStateSize values, initial_state.h).
std::vector<double> SimulateModel(const OeModel& model, const std::vector<double>& u,
                                  const std::vector<double>& initial_state = {});

struct CorrelationTest {
  std::vector<double> lags;    ///< in samples: 0 … max_lag, or −max_lag … max_lag
  std::vector<double> values;  ///< normalised correlations, one per lag
  double bound = 0.0;          ///< the 99 % band half-width, 2.576/√N
  int outside = 0;             ///< lags with |value| > bound (lag 0 of an autocorrelation excluded)
};

/// r_e(τ)/r_e(0) for τ = 0 … max_lag, r_e(τ) = (1/N) Σ_t e(t)·e(t − τ). values[0] = 1.
/// Needs 1 ≤ max_lag < N.
CorrelationTest ResidualAutocorrelation(const std::vector<double>& e, int max_lag = 25);

/// r_eu(τ)/√(r_e(0)·r_u(0)) for τ = −max_lag … max_lag, r_eu(τ) = (1/N) Σ_t e(t)·u(t − τ), so
/// positive lags pair the residual with past inputs. Needs 0 ≤ max_lag < N.
CorrelationTest InputResidualCrossCorrelation(const std::vector<double>& u, const std::vector<double>& e,
                                              int max_lag = 25);

}  // namespace derrick::identification
