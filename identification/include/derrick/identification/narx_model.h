#pragma once

#include <string>
#include <vector>

#include "derrick/identification/mimo_record.h"

namespace derrick::identification {

/// The lags of a NARX model (MATLAB's nlarx orders [na nb nk]). With one output and one input
/// (the SISO model) the regressors at time t are
///
///   φ(t) = [y(t−1) … y(t−ny), u(t−nk) … u(t−nk−nu+1)],
///
/// ny past outputs and nu past inputs from the delay nk on (nk = 0: u(t) acts at once).
///
/// With several outputs and inputs (MATLAB's nlarx, sysidentpy's MIMO models) each output j has an
/// equation of its own whose regressors are the past values of EVERY output and the lagged values
/// of EVERY input, output by output and then input by input:
///
///   φ_j(t) = [y_1(t−1) … y_1(t−na[j][0]), y_2(t−1) …, …, u_1(t−nk[j][0]) … u_1(t−nk[j][0]−nb[j][0]+1), …],
///
/// the other outputs' past values being what couples the equations (in free run each equation
/// reads the others' simulated outputs). The lag matrices are MATLAB's na (outputs × outputs), nb
/// and nk (outputs × inputs), row j for output j; left empty, every pair has the scalar ny, nu or
/// nk. With outputs = inputs = 1 and the matrices empty this is the SISO layout above, exactly.
struct NarxOrders {
  int ny = 2, nu = 2, nk = 1;  ///< every channel pair's lags unless a matrix below is given
  int outputs = 1, inputs = 1;
  std::vector<std::vector<int>> output_lags;   ///< na: [j][c] past values of output c in output j's equation
  std::vector<std::vector<int>> input_lags;    ///< nb: [j][i] values of input i in output j's equation
  std::vector<std::vector<int>> input_delays;  ///< nk: [j][i] the delay of input i in output j's equation

  int OutputLag(int j, int c) const { return output_lags.empty() ? ny : output_lags[j][c]; }
  int InputLag(int j, int i) const { return input_lags.empty() ? nu : input_lags[j][i]; }
  int InputDelay(int j, int i) const { return input_delays.empty() ? nk : input_delays[j][i]; }
  /// The regressors of output j's equation.
  int num_regressors(int j = 0) const {
    int n = 0;
    for (int c = 0; c < outputs; ++c) n += OutputLag(j, c);
    for (int i = 0; i < inputs; ++i) n += InputLag(j, i);
    return n;
  }
  /// The longest lag of any equation: the samples before which the recursion cannot run on its own
  /// outputs and inputs.
  int max_lag() const {
    int lag = 0;
    for (int j = 0; j < outputs; ++j) {
      for (int c = 0; c < outputs; ++c) lag = lag > OutputLag(j, c) ? lag : OutputLag(j, c);
      for (int i = 0; i < inputs; ++i) {
        if (InputLag(j, i) == 0) continue;  // the input does not enter this equation
        const int last = InputDelay(j, i) + InputLag(j, i) - 1;
        lag = lag > last ? lag : last;
      }
    }
    return lag;
  }
};

/// At most this many channels of each kind, and regressors per equation.
inline constexpr int kMaxNarxChannels = 8;
inline constexpr int kMaxNarxRegressors = 32;

/// Throws InputError (prefixed by `where`) unless 0 ≤ ny ≤ 16, 1 ≤ nu ≤ 16, 0 ≤ nk ≤ 16, 1 ≤
/// outputs, inputs ≤ 8, each lag matrix given is outputs × outputs (na) or outputs × inputs (nb,
/// nk) with entries in 0..16, and every equation has 1 … 32 regressors.
void ValidateNarxOrders(const NarxOrders& orders, const std::string& where);

/// A polynomial term: the product of the regressors it lists (indices into its equation's φ,
/// sorted, repeated for a power: {0, 0, 2} is y(t−1)²·u(t−nk) with ny = 2). An empty list is the
/// constant term.
using NarxTerm = std::vector<int>;

/// The term of output j's equation as text: "y(t-1)^2*u(t-1)" for a SISO model, "y2(t-1)*u1(t-3)"
/// (channels counted from 1, as MATLAB names them) for several channels, "1" for the constant.
std::string ToString(const NarxTerm& term, const NarxOrders& orders, int output = 0);

/// Every monomial of degree lowest … highest in `variables` variables (index lists, as NarxTerm),
/// by degree and then lexicographically.
std::vector<NarxTerm> PolynomialTerms(int variables, int lowest_degree, int highest_degree);

/// Every monomial of degree 0 … `degree` in the regressors of output j's equation, the constant
/// first, then by degree and lexicographically: the candidate set of term selection (narx_fit.h).
/// C(num_regressors(j) + degree, degree) terms.
std::vector<NarxTerm> CandidateTerms(const NarxOrders& orders, int degree, int output = 0);

/// A polynomial NARX model (MATLAB's idnlarx with a polynomial regressor set, sysidentpy's
/// polynomial basis): for each output j the one-step map
///
///   y_j(t) = Σ_i θ_i · Π_{k ∈ term_i} φ_j,k(t) (+ e_j(t)),   i over output j's terms,
///
/// run in free run (simulation): past outputs in φ are the model's own, so the nonlinearity sits
/// inside the feedback loop (an overflowing tank whose outflow depends on its own level; a spring
/// whose stiffness depends on its own deflection). Block-oriented models (hammerstein_wiener.h)
/// cannot put it there. With several outputs the equations are coupled in free run through the
/// other outputs' past values in each φ_j.
///
/// The initial state is the model's output over the first max_lag() samples, output by output
/// within a sample: ŷ_j(t) = state[t·outputs + j] for t < max_lag(), the recursion from then on
/// (each lag then reads samples inside the record). From rest it is zero; from data, the measured
/// outputs (EstimateInitialState).
struct NarxModel {
  NarxOrders orders;
  /// Every equation's terms, output 0's first, then output 1's, …; each indexes its own φ_j.
  std::vector<NarxTerm> terms;
  std::vector<double> theta;  ///< one coefficient per term, in its output's unit over the term's
  double sample_time = 1.0;   ///< s
  /// How many of `terms` each output's equation has, in output order. Empty: one output, every term its own.
  std::vector<int> terms_per_output;

  int TermCount(int output) const {
    return terms_per_output.empty() ? static_cast<int>(terms.size()) : terms_per_output[output];
  }
  /// The index in terms (and theta) of output j's first term.
  int FirstTerm(int output) const {
    int first = 0;
    for (int j = 0; j < output; ++j) first += TermCount(j);
    return first;
  }
};

/// Throws InputError (prefixed by `where`) unless the orders are valid, every output has at least
/// one term (terms_per_output empty for one output, else one count per output adding up to the
/// terms), every term lists valid regressor indices of its equation (sorted, at most degree 8),
/// theta has one finite value per term and sample_time > 0.
void ValidateNarxModel(const NarxModel& model, const std::string& where);

int NumParameters(const NarxModel& model);
std::vector<double> PackParameters(const NarxModel& model);
/// theta.size() == NumParameters(model), else InternalError (check.h).
void UnpackParameters(const std::vector<double>& theta, NarxModel& model);
inline int InitialStateSize(const NarxModel& model) { return model.orders.max_lag() * model.orders.outputs; }

/// The regressor vector φ_j(t) of output j's equation from the output histories `y_of(c, s)` and
/// the input records `u_of(i, s)` (callables giving output c or input i at time s < t for an
/// output, s ≤ t for an input). t ≥ max_lag().
template <typename T, typename OutputAt, typename InputAt>
inline void FillRegressors(const NarxOrders& o, int j, const OutputAt& y_of, const InputAt& u_of, int t, T* phi) {
  int k = 0;
  for (int c = 0; c < o.outputs; ++c) {
    for (int l = 1; l <= o.OutputLag(j, c); ++l) phi[k++] = y_of(c, t - l);
  }
  for (int i = 0; i < o.inputs; ++i) {
    const int delay = o.InputDelay(j, i);
    for (int l = 0; l < o.InputLag(j, i); ++l) phi[k++] = T(u_of(i, t - delay - l));
  }
}

/// The SISO form: φ(t) from an output history `y_of(s)` and the input record u.
template <typename T, typename OutputAt>
inline void FillRegressors(const NarxOrders& o, const OutputAt& y_of, const double* u, int t, T* phi) {
  FillRegressors(o, 0, [&](int, int s) { return y_of(s); }, [&](int, int s) { return u[s]; }, t, phi);
}

/// Σ θ_i Π φ over `count` terms.
template <typename T>
inline T EvaluateTerms(const NarxTerm* terms, int count, const T* theta, const T* phi) {
  T sum(0.0);
  for (int i = 0; i < count; ++i) {
    T product = theta[i];
    for (int k : terms[i]) product *= phi[k];
    sum += product;
  }
  return sum;
}

template <typename T>
inline T EvaluateTerms(const std::vector<NarxTerm>& terms, const T* theta, const T* phi) {
  return EvaluateTerms(terms.data(), static_cast<int>(terms.size()), theta, phi);
}

/// Free-run simulation for t = 0 … n−1 of every output, writing ŷ_j(t) to y[(t − skip)·outputs + j]
/// for t ≥ skip. The structure (orders, terms) comes from `structure`, the coefficients from theta
/// (T = double or a Jet); u[i] is input i's record (n samples); initial_state: InitialStateSize()
/// values (nullptr: rest). Needs (n − skip)·outputs output slots and keeps the last 32 outputs of
/// each channel in a ring, so it is allocation-free, const and reentrant. A model that is unstable
/// in free run grows without bound (the caller checks finiteness; an overflow gives ±inf, not a trap).
template <typename T>
void SimulateNarx(const NarxModel& structure, const T* theta, const double* const* u, int n, T* y, int skip = 0,
                  const T* initial_state = nullptr) {
  const NarxOrders& o = structure.orders;
  constexpr int kRing = 32;  // > every lag (≤ 16): the past outputs the regressors read
  T ring[kMaxNarxChannels][kRing];
  T phi[kMaxNarxRegressors];
  const int lag = o.max_lag(), outputs = o.outputs;
  const auto y_of = [&](int c, int s) { return ring[c][s & (kRing - 1)]; };
  const auto u_of = [&](int i, int s) { return u[i][s]; };
  for (int t = 0; t < n; ++t) {
    // Every equation reads outputs before t only, so each may be stored as soon as it is computed.
    for (int j = 0, first = 0; j < outputs; first += structure.TermCount(j), ++j) {
      T out;
      if (t < lag) {
        out = initial_state ? initial_state[t * outputs + j] : T(0.0);
      } else {
        FillRegressors(o, j, y_of, u_of, t, phi);
        out = EvaluateTerms(structure.terms.data() + first, structure.TermCount(j), theta + first, phi);
      }
      ring[j][t & (kRing - 1)] = out;
      if (t >= skip) y[(t - skip) * outputs + j] = out;
    }
  }
}

/// The SISO form: one input record u, ŷ(skip) … ŷ(n−1) to y[0 … n−skip−1].
template <typename T>
void SimulateNarx(const NarxModel& structure, const T* theta, const double* u, int n, T* y, int skip = 0,
                  const T* initial_state = nullptr) {
  const double* channels[1] = {u};
  SimulateNarx(structure, theta, channels, n, y, skip, initial_state);
}

/// ŷ for the model's own coefficients, from rest or from an initial state of max_lag() values
/// (a single-input model; the first output's, which is the only one of a SISO model).
std::vector<double> Simulate(const NarxModel& model, const std::vector<double>& u,
                             const std::vector<double>& initial_state = {});

/// Every output, y[j][t], for the record's inputs (its outputs are not read), from rest or from an
/// initial state of InitialStateSize() values. InternalError when the record's inputs or the state
/// do not fit the model.
std::vector<std::vector<double>> Simulate(const NarxModel& model, const MimoRecord& record,
                                          const std::vector<double>& initial_state = {});

/// The one-step-ahead prediction ŷ(t | y(t−1), …) from the measured outputs (NaN before max_lag()):
/// what term selection fits; free run is what the model is judged on. The SISO form, and every
/// output's (y[j][t]) from a record.
std::vector<double> PredictOneStep(const NarxModel& model, const std::vector<double>& u, const std::vector<double>& y);
std::vector<std::vector<double>> PredictOneStep(const NarxModel& model, const MimoRecord& record);

}  // namespace derrick::identification
