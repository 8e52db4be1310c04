#pragma once

// Discrete OE models ↔ continuous transfer functions (MATLAB's `d2c` and `c2d` for identified
// models), so that a model fitted on sampled rig data can be compared with the thesis's continuous
// models (10.5)–(10.6) and used by the continuous controller designs.
//
//   const OeFitResult fit = FitOe({2, 2, 1}, data, /*sample_time=*/1.0);
//   const lti::TransferFunction g = ToContinuous(fit.model, Method::kZoh);    // strictly proper, in s
//   const double delay = ContinuousDeadTime(fit.model, Method::kZoh);         // (nk − 1)·Ts = 0 here
//   const OeModel back = ToDiscrete(g, 1.0, Method::kZoh, /*nk=*/1);          // fit.model again
//
// The two methods:
// - kZoh (use it for plants identified from sampled data, which is what a sampled plant is): the
//   continuous system whose zero-order-hold discretisation is the model. The model is realised in
//   state space (A_d, B_d, C, D) and the augmented matrix's logarithm gives
//   [A B; 0 0] = log([A_d B_d; 0 1])/Ts, the inverse of c2d's exponential. A pole p maps to
//   log(p)/Ts and the DC gain is preserved. A negative real pole −a has no real logarithm of the
//   same order; one such pole (simple) gets an unobservable twin state, and the pair maps to the
//   complex pair (ln a ± iπ)/Ts, whose ZOH discretisation is −a twice with the twin cancelled: the
//   exact answer, one order higher (MATLAB's d2c does the same). A pole at z = 0 (a pure delay, or
//   nb > nf + 1), a repeated negative pole or several negative poles throw InputError naming the
//   pole and pointing to kTustin.
// - kTustin: the inverse bilinear map z = (1 + sTs/2)/(1 − sTs/2) on the polynomials (no
//   prewarping). A pole p maps to (2/Ts)(p − 1)/(p + 1); the DC gain is preserved; frequencies are
//   warped, ω_c = (2/Ts)·tan(ω_d·Ts/2), so the continuous model matches the discrete one exactly
//   only well below Nyquist. A pole at z = −1 (s = ∞) throws InputError.
//
// The delay nk is reported separately as a dead time, ContinuousDeadTime, and is not a factor of
// the returned rational function (a pure delay is not rational; multiply by e^{−s·dead_time}):
// - kZoh absorbs one sample when nk ≥ 1 and nb ≤ nf, as MATLAB does: the one-sample delay of
//   q⁻¹B/F is what the hold and the sampler of a strictly proper plant produce, so an OE(2,2,1)
//   model becomes a strictly proper second-order s-function with no dead time, and the dead time
//   is (nk − 1)·Ts. Otherwise (nk = 0, or nb = nf + 1 so that the absorbed form would need a
//   pole at z = 0) nothing is absorbed: B/F maps to a biproper function and the dead time is nk·Ts.
// - kTustin never absorbs: B/F maps to a (generally biproper) function and the dead time is nk·Ts.
//   Tustin of a strictly proper continuous model puts zeros at z = −1 and needs nb = nf + 1,
//   nk = 0 to be represented; ToDiscrete does exactly that.
// ToDiscrete is the inverse of ToContinuous under the same method and nk, so the round trip is
// exact up to rounding.
//
// The continuous result has a monic denominator, like the thesis's (10.5)–(10.6). Leading numerator
// coefficients that are rounding residue (below 1e-12 of the terms they are summed from) are
// dropped, so a strictly proper model comes back strictly proper instead of with a spurious zero
// near infinity. Both conversions are meant for the low orders of identified rig models (up to
// about 6): realisations and polynomial substitutions lose accuracy as the order grows.

#include "derrick/identification/oe_model.h"
#include "derrick/lti/transfer_function.h"

namespace derrick::identification {

enum class Method { kTustin, kZoh };

/// The model as a discrete transfer function in positive powers of z, delay included:
/// z^−nk·B(z⁻¹)/F(z⁻¹), numerator and denominator multiplied by the smallest power of z that makes
/// both polynomials (so poles at z = 0 appear when nb − 1 + nk > nf). Sample time is the model's.
lti::TransferFunction DiscreteTransferFunction(const OeModel& model);

/// The continuous transfer function of the model without its dead time (see the top of this
/// header). Throws InputError for invalid orders or coefficient counts, a non-positive sample time,
/// and models without a continuous equivalent under the method.
lti::TransferFunction ToContinuous(const OeModel& model, Method method);

/// The dead time, in seconds, that ToContinuous leaves out: (nk − 1)·Ts when kZoh absorbs a sample,
/// nk·Ts otherwise.
double ContinuousDeadTime(const OeModel& model, Method method);

/// The OE model of a proper continuous transfer function sampled at `sample_time` with `nk` samples
/// of delay in the result (the dead time in the sense of ContinuousDeadTime is nk − 1 samples for a
/// strictly proper function under kZoh, nk samples otherwise):
/// - kZoh, strictly proper, order N: nb = N, nf = N, needs nk ≥ 1 (the hold's sample);
/// - kZoh, biproper: nb = N + 1, nf = N, nk ≥ 0;
/// - kTustin: nb = N + 1, nf = N, nk ≥ 0.
/// Throws InputError for a discrete or improper `continuous`, a non-positive sample time, nk out
/// of 0..50 or below the minimum above, and a pole at s = 2/Ts under kTustin.
OeModel ToDiscrete(const lti::TransferFunction& continuous, double sample_time, Method method, int nk);

}  // namespace derrick::identification
