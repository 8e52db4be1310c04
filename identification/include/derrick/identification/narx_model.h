#pragma once

#include <string>
#include <vector>

namespace derrick::identification {

/// The lags of a NARX model (MATLAB's nlarx orders [na nb nk]): the regressors at time t are
///
///   φ(t) = [y(t−1) … y(t−ny), u(t−nk) … u(t−nk−nu+1)],
///
/// ny past outputs and nu past inputs from the delay nk on (nk = 0: u(t) acts at once).
struct NarxOrders {
  int ny = 2, nu = 2, nk = 1;
  int num_regressors() const { return ny + nu; }
  /// The longest lag: the samples before which the recursion cannot run on its own outputs and inputs.
  int max_lag() const { return ny > nk + nu - 1 ? ny : nk + nu - 1; }
};

/// Throws InputError (prefixed by `where`) unless 0 ≤ ny ≤ 16, 1 ≤ nu ≤ 16, 0 ≤ nk ≤ 16 and at least
/// one regressor feeds the output (ny + nu ≥ 1).
void ValidateNarxOrders(const NarxOrders& orders, const std::string& where);

/// A polynomial term: the product of the regressors it lists (indices into φ, sorted, repeated for a
/// power: {0, 0, 2} is y(t−1)²·u(t−nk) with ny = 2). An empty list is the constant term.
using NarxTerm = std::vector<int>;

/// The term as text, "y(t-1)^2*u(t-1)" or "1".
std::string ToString(const NarxTerm& term, const NarxOrders& orders);

/// Every monomial of degree lowest … highest in `variables` variables (index lists, as NarxTerm),
/// by degree and then lexicographically.
std::vector<NarxTerm> PolynomialTerms(int variables, int lowest_degree, int highest_degree);

/// Every monomial of degree 0 … `degree` in the orders' regressors, the constant first, then by
/// degree and lexicographically: the candidate set of term selection (narx_fit.h).
/// C(ny + nu + degree, degree) terms.
std::vector<NarxTerm> CandidateTerms(const NarxOrders& orders, int degree);

/// A polynomial NARX model (MATLAB's idnlarx with a polynomial regressor set, sysidentpy's
/// polynomial basis): the one-step map
///
///   y(t) = Σ_i θ_i · Π_{k ∈ term_i} φ_k(t) (+ e(t)),
///
/// run in free run (simulation): past outputs in φ are the model's own, so the nonlinearity sits
/// inside the feedback loop (an overflowing tank whose outflow depends on its own level; a spring
/// whose stiffness depends on its own deflection). Block-oriented models (hammerstein_wiener.h)
/// cannot put it there.
///
/// The initial state is the model's output over the first max_lag() samples: ŷ(t) = state[t] for
/// t < max_lag(), the recursion from then on (each lag then reads samples inside the record).
/// From rest it is zero; from data, the measured outputs (EstimateInitialState).
struct NarxModel {
  NarxOrders orders;
  std::vector<NarxTerm> terms;
  std::vector<double> theta;  ///< one coefficient per term, in the output's unit over the term's
  double sample_time = 1.0;   ///< s
};

/// Throws InputError (prefixed by `where`) unless the orders are valid, there is at least one term,
/// every term lists valid regressor indices (sorted, at most degree 8), theta has one finite value per
/// term and sample_time > 0.
void ValidateNarxModel(const NarxModel& model, const std::string& where);

int NumParameters(const NarxModel& model);
std::vector<double> PackParameters(const NarxModel& model);
/// theta.size() == NumParameters(model), else InternalError (check.h).
void UnpackParameters(const std::vector<double>& theta, NarxModel& model);
inline int InitialStateSize(const NarxModel& model) { return model.orders.max_lag(); }

/// The regressor vector φ(t) from an output history `y_of` (a callable giving y at a time < t) and
/// the input record u. t ≥ max_lag().
template <typename T, typename OutputAt>
inline void FillRegressors(const NarxOrders& o, const OutputAt& y_of, const double* u, int t, T* phi) {
  for (int i = 0; i < o.ny; ++i) phi[i] = y_of(t - 1 - i);
  for (int j = 0; j < o.nu; ++j) phi[o.ny + j] = T(u[t - o.nk - j]);
}

/// Σ θ_i Π φ over the terms.
template <typename T>
inline T EvaluateTerms(const std::vector<NarxTerm>& terms, const T* theta, const T* phi) {
  T sum(0.0);
  for (size_t i = 0; i < terms.size(); ++i) {
    T product = theta[i];
    for (int k : terms[i]) product *= phi[k];
    sum += product;
  }
  return sum;
}

/// Free-run simulation for t = 0 … n−1, writing ŷ(skip) … ŷ(n−1) to y[0 … n−skip−1]. The structure
/// (orders, terms) comes from `structure`, the coefficients from theta (T = double or a Jet);
/// initial_state: max_lag() values (nullptr: rest). Needs n − skip output slots and keeps the last
/// ny outputs in a ring, so it is allocation-free, const and reentrant. A model that is unstable in
/// free run grows without bound (the caller checks finiteness; an overflow gives ±inf, not a trap).
template <typename T>
void SimulateNarx(const NarxModel& structure, const T* theta, const double* u, int n, T* y, int skip = 0,
                  const T* initial_state = nullptr) {
  const NarxOrders& o = structure.orders;
  constexpr int kRing = 32;  // ≥ ny (≤ 16): the past outputs the regressors read
  T ring[kRing];
  T phi[32];
  const int lag = o.max_lag();
  for (int t = 0; t < n; ++t) {
    T out;
    if (t < lag) {
      out = initial_state ? initial_state[t] : T(0.0);
    } else {
      FillRegressors(o, [&](int s) { return ring[s & (kRing - 1)]; }, u, t, phi);
      out = EvaluateTerms(structure.terms, theta, phi);
    }
    ring[t & (kRing - 1)] = out;
    if (t >= skip) y[t - skip] = out;
  }
}

/// ŷ for the model's own coefficients, from rest or from an initial state of max_lag() values.
std::vector<double> Simulate(const NarxModel& model, const std::vector<double>& u,
                             const std::vector<double>& initial_state = {});

/// The one-step-ahead prediction ŷ(t | y(t−1), …) from the measured outputs (NaN before max_lag()):
/// what term selection fits; free run is what the model is judged on.
std::vector<double> PredictOneStep(const NarxModel& model, const std::vector<double>& u, const std::vector<double>& y);

}  // namespace derrick::identification
