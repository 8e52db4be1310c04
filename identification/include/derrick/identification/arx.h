#pragma once

// Linear-regression estimates of a discrete transfer-function model (MATLAB's `arx` and the first
// stage of `iv4`): no iteration, no start, one QR factorisation. They are the starting points of
// the output-error fit (oe_fit.h) and, on clean data, good models in their own right.
//
// Both fit the OE structure's B and F, y(t) = B(q)/F(q)·u(t − nk), through the equation-error
// (ARX) form with A = F, that is na = nf:
//
//   y(t) = −f1·y(t−1) − … − f_nf·y(t−nf) + b1·u(t−nk) + … + b_nb·u(t−nk−nb+1) + ε(t),
//
// with the regression started at t = max(nf, nk + nb − 1) so that every regressor is a sample of the
// record (MATLAB's convention; no zero padding).
//
//   std::vector<Experiment> data = {{u1, y1}, {u2, y2}};            // one record per run
//   const OeOrders orders{/*nb=*/2, /*nf=*/2, /*nk=*/1};
//   OeModel arx = FitArx(orders, data, /*sample_time=*/0.01);
//   OeModel iv = FitInstrumentalVariables(orders, data, 0.01);     // consistent under output noise
//
// Which one, and why neither is the end of the story:
// - FitArx is the least-squares solution of the regression above. It is unbiased only when the
//   noise enters as ε(t)/F(q), which is not how sensors add noise: with white noise on the measured
//   output y, past outputs in the regressor correlate with ε and the estimate of F is biased toward
//   faster, less resonant poles (the bias grows as the signal-to-noise ratio falls; at 20 dB it is
//   several percent). This is the reason output-error models exist.
// - FitInstrumentalVariables replaces the noisy past outputs in the instrument by the noise-free
//   simulated output x̂(t) of the ARX model, x̂ = B_arx/F_arx·u, which is correlated with the
//   regressors but not with the measurement noise, and solves Σ ζ(t)φ(t)ᵀ·θ = Σ ζ(t)y(t). The
//   estimate is consistent for any output noise independent of u, but less efficient than the
//   output-error minimum: use it to start FitOe, which refines it on simulation error.
// An unstable ARX model is stabilised (poles reflected into the unit circle) before it generates
// the instruments, since its free-run output would otherwise grow without bound.
//
// Both throw InputError for invalid orders, a non-positive sample time, records of unequal length
// or shorter than max(nf, nk + nb − 1) + 1 samples, non-finite samples, fewer regression rows than
// parameters, or an input that does not excite the model (a rank-deficient regression, e.g. a
// constant input with nb ≥ 2). The regressor columns are scaled to unit norm before the QR, so the
// small outputs of the thesis's prototype models (hook speeds of 1e-5 m/s per N·m) cost nothing in
// accuracy.

#include <vector>

#include "derrick/identification/experiment.h"
#include "derrick/identification/oe_model.h"

namespace derrick::identification {

/// What the ARX regression fits besides B and F, and from which sample.
struct ArxOptions {
  /// The regression's rows start at max(first_sample, nf, nk + nb − 1): the samples before it are
  /// only regressors (an initialisation window, as OeFitOptions::init_samples).
  int first_sample = 0;
  /// A constant term c on the right-hand side, y(t) + Σ f_i·y(t−i) = Σ b_j·u(t−nk−j+1) + c, so that
  /// offsets in u and y (an operating point, a nonlinearity's output level) do not bias B and F. c is
  /// a nuisance parameter of the regression and is not returned: the model's offset, an output level
  /// c/F(1), does not exist for an integrating F, and it stays 0.
  bool constant = false;
};

/// Least squares on the ARX regression (na = nf), all experiments' rows stacked.
OeModel FitArx(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time);
/// The same with a window and a constant term (ArxOptions); the start of the block-oriented fits.
OeModel FitArx(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time,
               const ArxOptions& options);
OeModel FitArx(const OeOrders& orders, const std::vector<double>& u, const std::vector<double>& y, double sample_time);

/// Instrumental variables with instruments from the simulated output of the ARX model (the first
/// IV stage of MATLAB's iv4, without its noise-model prefilter).
OeModel FitInstrumentalVariables(const OeOrders& orders, const std::vector<Experiment>& experiments,
                                 double sample_time);
OeModel FitInstrumentalVariables(const OeOrders& orders, const std::vector<double>& u, const std::vector<double>& y,
                                 double sample_time);

}  // namespace derrick::identification
