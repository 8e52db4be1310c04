#pragma once

#include <string>
#include <vector>

#include "derrick/identification/mimo_record.h"
#include "derrick/identification/narx_model.h"
#include "derrick/scalar.h"

namespace derrick::identification {

/// A polynomial nonlinear state-space model (the PNLSS family of Paduart et al. 2010; MATLAB's
/// idnlgrey/nlssest with polynomial maps), in discrete time:
///
///   x(k+1) = A x(k) + B ū(k) + a + E ζ(x(k), ū(k)),
///   ȳ(k)   = C x(k) + D ū(k) + c + F η(x(k), ū(k)),
///
/// ζ and η every monomial of degree 2 … state_degree (output_degree) in z = [x; ū] (none for a
/// degree below 2: the linear model), in normalised signals ū = (u − u_mean)/u_scale and
/// y = y_mean + y_scale·ȳ, so that the polynomial terms of signals far from zero (the tanks sit
/// at 5 V) are neither huge nor collinear with the linear ones.
///
/// a and c are constant terms: normalisation removes the signals' means, but what a nonlinear
/// system does at its mean input is not what it does at zero (and the states absorb only part of
/// an offset), so without them a model in the class could not reproduce its own data exactly.
/// θ is packed as [A (row-major) | B | C | D | a | c | E | F]; D is zero and not in θ unless
/// `feedthrough`. The initial state x(0) is zero (rest) or given.
struct NonlinearStateSpaceModel {
  int states = 2, inputs = 1, outputs = 1;
  int state_degree = 3, output_degree = 3;  ///< ≤ 1: no ζ (η)
  bool feedthrough = false;
  std::vector<NarxTerm> state_terms, output_terms;  ///< the monomials of ζ and η, indices into z
  std::vector<double> theta;
  std::vector<double> u_mean, u_scale, y_mean, y_scale;  ///< per channel, in its unit
  double sample_time = 1.0;  ///< s

  /// Builds the monomials from the degrees and sizes theta (zeros), normalisation identity.
  void SetStructure(int states, int inputs, int outputs, int state_degree, int output_degree, bool feedthrough);
  int num_parameters() const;
  /// Offsets of the blocks in theta.
  int offset_b() const { return states * states; }
  int offset_c() const { return offset_b() + states * inputs; }
  int offset_d() const { return offset_c() + outputs * states; }
  int offset_state_bias() const { return offset_d() + (feedthrough ? outputs * inputs : 0); }
  int offset_output_bias() const { return offset_state_bias() + states; }
  int offset_e() const { return offset_output_bias() + outputs; }
  int offset_f() const { return offset_e() + states * static_cast<int>(state_terms.size()); }
};

/// Throws InputError (prefixed by `where`) unless 1 ≤ states ≤ 12, 1 ≤ inputs, outputs ≤ 8,
/// degrees ≤ 4, theta has num_parameters() finite values, the normalisations are finite with
/// positive scales, and sample_time > 0.
void ValidateNonlinearStateSpaceModel(const NonlinearStateSpaceModel& model, const std::string& where);

/// The spectral radius of A (the linear part's stability: < 1 is stable).
double SpectralRadiusOfA(const NonlinearStateSpaceModel& model, const double* theta);

/// Free-run simulation of one record with coefficients theta (T = double or a Jet) from x(0) =
/// initial_state (states values in the normalised coordinates; nullptr: rest). Writes the outputs
/// in their units, y_out[t·outputs + j] for t ≥ skip (index t − skip). Returns false when a state
/// leaves 1e6 (the model diverges): no output is then meaningful. Allocation-free.
/// One sample of the model with coefficients theta: from z = [x(t) | u(t) normalised] (states +
/// inputs values), the outputs ŷ(t) in their units into y_out (nullptr: not wanted) and x(t+1) into
/// next. The one step SimulateNonlinearStateSpace repeats, and a model run sample by sample in a
/// closed loop (model_stepper.h) takes.
template <typename T>
void StepNonlinearStateSpace(const NonlinearStateSpaceModel& m, const T* theta, const T* z, T* y_out, T* next) {
  const int nx = m.states, nu = m.inputs, ny = m.outputs;
  const T* a = theta;
  const T* b = theta + m.offset_b();
  const T* c = theta + m.offset_c();
  const T* d = m.feedthrough ? theta + m.offset_d() : nullptr;
  const T* state_bias = theta + m.offset_state_bias();
  const T* output_bias = theta + m.offset_output_bias();
  const T* e = theta + m.offset_e();
  const T* f = theta + m.offset_f();
  const T* x = z;
  if (y_out) {
    for (int j = 0; j < ny; ++j) {
      T v = output_bias[j];
      for (int i = 0; i < nx; ++i) v += c[j * nx + i] * x[i];
      if (d) {
        for (int i = 0; i < nu; ++i) v += d[j * nu + i] * z[nx + i];
      }
      for (size_t k = 0; k < m.output_terms.size(); ++k) {
        T p = f[j * static_cast<int>(m.output_terms.size()) + static_cast<int>(k)];
        for (int q : m.output_terms[k]) p *= z[q];
        v += p;
      }
      y_out[j] = T(m.y_mean[j]) + T(m.y_scale[j]) * v;
    }
  }
  for (int i = 0; i < nx; ++i) {
    T v = state_bias[i];
    for (int k = 0; k < nx; ++k) v += a[i * nx + k] * x[k];
    for (int k = 0; k < nu; ++k) v += b[i * nu + k] * z[nx + k];
    for (size_t k = 0; k < m.state_terms.size(); ++k) {
      T p = e[i * static_cast<int>(m.state_terms.size()) + static_cast<int>(k)];
      for (int q : m.state_terms[k]) p *= z[q];
      v += p;
    }
    next[i] = v;
  }
}

/// The largest |state| of a model that still counts as running: beyond it the model diverges.
inline constexpr double kNonlinearStateSpaceStateBound = 1e6;

/// Free-run simulation of one record with coefficients theta (T = double or a Jet) from x(0) =
/// initial_state (states values in the normalised coordinates; nullptr: rest). Writes the outputs
/// in their units, y_out[t·outputs + j] for t ≥ skip (index t − skip). Returns false when a state
/// leaves 1e6 (the model diverges): no output is then meaningful. Allocation-free.
template <typename T>
bool SimulateNonlinearStateSpace(const NonlinearStateSpaceModel& m, const T* theta, const MimoRecord& record,
                                 const T* initial_state, T* y_out, int skip = 0) {
  constexpr int kMax = 32;  // states + inputs ≤ 20
  const int nx = m.states, nu = m.inputs, ny = m.outputs;
  T next[kMax], z[kMax];
  for (int i = 0; i < nx; ++i) z[i] = initial_state ? initial_state[i] : T(0.0);
  const int n = record.samples();
  for (int t = 0; t < n; ++t) {
    for (int i = 0; i < nu; ++i) z[nx + i] = T((record.u[i][t] - m.u_mean[i]) / m.u_scale[i]);
    StepNonlinearStateSpace(m, theta, z, t >= skip ? y_out + (t - skip) * ny : nullptr, next);
    for (int i = 0; i < nx; ++i) {
      z[i] = next[i];
      const double value = ValueOf(z[i]);
      if (!(value < kNonlinearStateSpaceStateBound && value > -kNonlinearStateSpaceStateBound)) return false;
    }
  }
  return true;
}

/// The outputs of one record for the model's own θ (y[j][t]); NaN from where it diverges on.
std::vector<std::vector<double>> Simulate(const NonlinearStateSpaceModel& model, const MimoRecord& record,
                                          const std::vector<double>& initial_state = {});

}  // namespace derrick::identification
