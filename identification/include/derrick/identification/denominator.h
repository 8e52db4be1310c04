#pragma once

// The denominator F(q) = 1 + f1·q⁻¹ + … + f_nf·q^−nf of a discrete model (the OE model's F, and the
// linear blocks of the Hammerstein–Wiener and Wiener–Hammerstein models): its poles, the stability
// test, and the moves that make a start stable. Every fit of this library uses these, so that "stable"
// means the same thing in the OE fit (oe_fit.h), in the block-oriented fits (nonlinear_fit.h) and in
// the instrumental-variables start (arx.h).
//
//   const std::vector<double> f = {-1.5, 0.7};              // poles 0.75 ± 0.37i
//   if (!IsStableDenominator(f)) { /* ... */ }
//   const Eigen::VectorXcd p = OePoles(f);
//   const std::vector<double> start = StabilizeDenominator(arx.f, 0.995);  // reflected poles ≤ 0.995
//
// The stability test is the Schur–Cohn (step-down) recursion on the coefficients, not a root finder:
// it is exact for poles within rounding of the unit circle, where the companion matrix's eigenvalues
// may land on either side, and it allocates nothing, so the residuals call it on every evaluation.
// Orders are at most 50 (ValidateOeOrders); a larger f is a caller's bug (InternalError).

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace derrick::identification {

/// The poles of B/F: the roots of z^nf + f1·z^(nf−1) + … + f_nf (companion-matrix eigenvalues; a
/// trailing zero coefficient gives an exact pole at 0). Conjugate pairs come out exactly conjugate.
Eigen::VectorXcd OePoles(const std::vector<double>& f);

/// True when every pole of F lies strictly inside the unit circle (Schur–Cohn); NaN is unstable.
bool IsStableDenominator(const std::vector<double>& f);
/// The same on nf coefficients in place (the residuals' form, for a θ in double).
bool IsStableDenominator(const double* f, int nf);

/// f1 … f_nf of Π (z − p_k) for a set of poles closed under conjugation: a real factor per pole with
/// |Im p| ≤ 1e-12·max(1, |p|), a quadratic per pole with a larger positive imaginary part; poles with a
/// negative one are the conjugates already counted. Built in real arithmetic, so f is exactly real.
std::vector<double> DenominatorFromPoles(const Eigen::VectorXcd& poles);

/// F with `move` applied to every pole (the conjugate of an upper-half-plane pole follows it: only
/// the upper one's move counts, DenominatorFromPoles). `move` is called once per pole, in OePoles's
/// order, lower-half ones included, so that a random move draws the same numbers every time.
template <class Move>
std::vector<double> MovePoles(const std::vector<double>& f, Move move) {
  if (f.empty()) return f;
  Eigen::VectorXcd poles = OePoles(f);
  for (Eigen::Index k = 0; k < poles.size(); ++k) poles(k) = move(std::complex<double>(poles(k)));
  std::vector<double> out = DenominatorFromPoles(poles);
  out.resize(f.size(), 0.0);
  return out;
}

/// F with every pole outside the unit circle replaced by its reflection 1/p̄ (real poles stay real,
/// conjugate pairs stay pairs); poles on the circle are left where they are. The result is monic
/// like the argument, and F's frequency response changes only by a constant factor and a phase
/// (an all-pass), which is why reflection is the standard way to stabilise an OE start.
std::vector<double> ReflectUnstablePoles(const std::vector<double>& f);

/// The stable start of a fit. If F is not stable, its poles on or outside the unit circle are
/// reflected (p → 1/p̄), no farther out than reflected_radius at the same angle; then, if
/// max_radius < 1, every pole beyond max_radius is pulled in to it at the same angle. f comes back
/// as it is when it is stable with no pole beyond max_radius. The OE fit uses 1 − 1e-9 for both (its
/// residual's strict test must pass at the start, and a pole within 1e-9 of the circle is one the
/// root finder may put on either side); the block-oriented fits put reflected poles at most at 0.995
/// (a pole near the circle makes the free-run response a random walk, a useless start for their
/// nonlinear blocks) and leave stable poles where they are (max_radius 1).
std::vector<double> StabilizeDenominator(const std::vector<double>& f, double reflected_radius,
                                         double max_radius = 1.0);

}  // namespace derrick::identification
