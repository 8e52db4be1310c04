#pragma once

// The starts of the block-oriented fits (nonlinear_fit.h): the pieces FitHammersteinWiener and
// FitWienerHammerstein build their first start from (an ARX fit of the linear behaviour, made stable,
// and the output's gain and offset by linear least squares), and the seeded perturbations that make
// the multi-start's other starts.

#include <random>
#include <utility>
#include <vector>

#include "derrick/identification/oe_model.h"

namespace derrick::identification::internal {

/// One record per experiment (the fits' u_experiments, y_experiments).
using Experiments = std::vector<std::vector<double>>;

/// A start's poles are kept this far inside the unit circle when they have to be moved (a reflected
/// unstable pole, a perturbed one): a pole on the circle makes the free-run response a random walk,
/// and Levenberg–Marquardt would start from a useless model.
constexpr double kMaxStartPoleRadius = 0.995;

/// All experiments' samples in one vector (for the quantiles of a nonlinearity's range).
std::vector<double> Concatenate(const Experiments& x);

/// f applied to each experiment's record.
Experiments MapEach(const Experiments& x, const auto& f) {
  Experiments out;
  for (const auto& e : x) out.push_back(f(e));
  return out;
}

/// B/F·v from rest, theta = [b…, f…].
std::vector<double> SimulateLinear(const OeOrders& o, const std::vector<double>& theta, const std::vector<double>& v);

/// y ≈ a·x + c by least squares over the fitted samples (t ≥ init) of every experiment; {1, 0} when x
/// does not vary.
std::pair<double, double> FitAffine(const Experiments& x, const Experiments& y, int init);

/// θ = [b…, f…] of the ARX regression of y on v with a constant term, from sample init on (FitArx
/// with ArxOptions{init, true}, arx.h): the linear block's start. Throws InputError when there are
/// fewer than twice as many regression rows as unknowns, or the regression is rank deficient.
std::vector<double> ArxStart(const Experiments& v, const Experiments& y, const OeOrders& o, int init);

/// Makes the denominator of theta = [b…, f…] stable in place (StabilizeDenominator with
/// kMaxStartPoleRadius); B is left as it is.
void StabilizeStart(const OeOrders& o, std::vector<double>& theta);

/// Uniform on [−1, 1) from mt19937's raw output, which the standard specifies exactly (the
/// distributions are implementation-defined), so a seed means the same starts everywhere. Seeded by
/// std::seed_seq{seed, start}: each start's numbers depend on (seed, start) only.
class Uniform final {
 public:
  Uniform(unsigned seed, int start) {
    std::seed_seq seq{seed, static_cast<unsigned>(start)};
    gen_.seed(seq);
  }
  double operator()() { return 2.0 * (static_cast<double>(gen_()) / 4294967296.0) - 1.0; }

 private:
  std::mt19937 gen_;
};

/// Moves each pole of the nf coefficients f by up to `delta` in radius and angle (real poles along
/// the axis), staying inside the circle halfway between its radius (at most kMaxStartPoleRadius)
/// and 1. Draws from rng in the order of OePoles (denominator.h).
void PerturbPoles(double* f, int nf, double delta, Uniform& rng);

}  // namespace derrick::identification::internal
