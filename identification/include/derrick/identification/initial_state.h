#pragma once

// Initial states from an initialisation window, as the system-identification benchmarks prescribe
// (the cascaded tanks: "the first 5 samples may be used to estimate the initial state") and as
// MATLAB's compare/findstates do: with the model fixed, the state d (the injection of oe_model.h's
// InitialStateSize) that makes the model's free run match the first `window` measured samples
// best, in least squares,
//
//   d = argmin Σ_{t < window} (y(t) − ŷ(t; d))²,
//
// after which the model runs free from that state over the whole record. Fit % and RMS are then
// taken after the window only (the window's samples have been used to set the state).
//
//   const std::vector<double> d = EstimateInitialState(model, validation.u, validation.y, 5);
//   const std::vector<double> yhat = Simulate(model, validation.u, d);
//   const double rms = RmsError(validation.y, yhat, 5);
//
// For an OE model ŷ is affine in d and the answer is exact; through an output nonlinearity
// (Hammerstein–Wiener) or a middle one (Wiener–Hammerstein) it is a small nonlinear least-squares
// problem, solved by Levenberg–Marquardt from rest with exact Jacobians (Jets). A window of
// exactly InitialStateSize samples reproduces them exactly (noise included); longer windows
// average the noise. Where the model cannot see part of the state in the window (a saturated
// output, a zero of B at the start), LM's damping keeps that part near zero.

#include <vector>

#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/narx_model.h"
#include "derrick/identification/oe_model.h"
#include "derrick/identification/wiener_hammerstein.h"

namespace derrick::identification {

/// The initial state from the first `window` samples of (u, y). Throws InputError when
/// window < InitialStateSize(model) (the state would be underdetermined), when the record is
/// shorter than the window, or for non-finite data. An empty result for a model without state.
std::vector<double> EstimateInitialState(const OeModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window);
std::vector<double> EstimateInitialState(const HammersteinWienerModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window);
std::vector<double> EstimateInitialState(const WienerHammersteinModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window);
/// A NARX model's state is its output over the first max_lag() samples (narx_model.h); LM starts
/// from the measured outputs there, which a window of exactly max_lag() samples returns as they are.
std::vector<double> EstimateInitialState(const NarxModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window);
/// The same for a NARX model of several channels from a record of its inputs and outputs (the
/// state: every output over the first max_lag() samples, InitialStateSize() values).
std::vector<double> EstimateInitialState(const NarxModel& model, const MimoRecord& record, int window);

}  // namespace derrick::identification
