#include "derrick/identification/oe_uncertainty.h"

#include "delta_method_response.h"

#include <cmath>
#include <complex>
#include <memory>
#include <string>

#include "derrick/input_error.h"
#include "derrick/solvers/residual_model.h"
#include "uncertainty_at_optimum.h"

namespace derrick::identification {
namespace {

// r = y − (B/F·u + offset) over t ≥ fit_from; the vector is [b…, f… (, offset) | this record's state].
struct OeResidual {
  OeOrders orders;
  const Experiment* data;  ///< its input already shifted by the model's input offset
  int fit_from, state_index;  ///< state_index < 0: from rest
  bool offset;

  template <typename T>
  bool operator()(const T* z, T* r) const {
    const int n = static_cast<int>(data->u.size());
    std::vector<T> y(n);
    SimulateOe<T, double>(orders, z, data->u.data(), n, y.data(), state_index >= 0 ? z + state_index : nullptr);
    const T c = offset ? z[orders.num_parameters()] : T(0.0);
    for (int t = fit_from; t < n; ++t) r[t - fit_from] = T(data->y[t]) - (y[t] + c);
    return true;
  }
};

}  // namespace

ParameterUncertainty OeParameterUncertainty(const OeModel& model, const std::vector<Experiment>& experiments,
                                            const std::vector<std::vector<double>>& initial_states, int fit_from,
                                            bool estimate_offset) {
  const OeOrders& o = model.orders;
  std::vector<std::string> names;
  std::vector<double> z = model.Parameters();
  for (int j = 0; j < o.nb; ++j) names.push_back("b" + std::to_string(j + 1));
  for (int i = 0; i < o.nf; ++i) names.push_back("f" + std::to_string(i + 1));
  if (estimate_offset) names.push_back("offset"), z.push_back(model.offset);
  std::vector<int> state_index(experiments.size(), -1);
  for (size_t e = 0; e < experiments.size(); ++e) {
    if (e >= initial_states.size() || initial_states[e].empty()) continue;
    state_index[e] = static_cast<int>(z.size());
    for (size_t i = 0; i < initial_states[e].size(); ++i) {
      names.push_back("state " + std::to_string(e) + "." + std::to_string(i));
      z.push_back(initial_states[e][i]);
    }
  }
  using Residual = solvers::ResidualModelOf<OeResidual>;
  // The input offset (a known-pole model's operating point) is held at its estimate.
  std::vector<Experiment> shifted = experiments;
  for (Experiment& e : shifted) {
    for (double& v : e.u) v -= model.input_offset;
  }
  std::vector<std::unique_ptr<Residual>> blocks;
  std::vector<const solvers::ResidualModel*> views;
  for (size_t e = 0; e < experiments.size(); ++e) {
    const int m = static_cast<int>(experiments[e].u.size()) - fit_from;
    if (m <= 0) throw InputError("OE uncertainty: experiment " + std::to_string(e) + " has no fitted sample");
    blocks.push_back(std::make_unique<Residual>(OeResidual{o, &shifted[e], fit_from, state_index[e], estimate_offset},
                                                static_cast<int>(z.size()), m));
    views.push_back(blocks.back().get());
  }
  return internal::UncertaintyAtOptimum(names, z, views, 1);
}

FrequencyResponseBounds OeFrequencyResponse(const OeModel& model, const ParameterUncertainty& u, int points) {
  const OeOrders& o = model.orders;
  const int p = o.nb + o.nf;
  if (static_cast<int>(u.covariance.size()) < p) throw InputError("OE frequency response: no covariance for b and f");
  // θ = [b…, f…], the covariance's leading rows and columns.
  std::vector<std::vector<double>> sigma(p, std::vector<double>(p));
  for (int i = 0; i < p; ++i) std::copy(u.covariance[i].begin(), u.covariance[i].begin() + p, sigma[i].begin());
  return internal::DeltaMethodResponse(
      model.sample_time, points, sigma,
      [&](double w, std::complex<double>& g, std::vector<std::complex<double>>& dg) {
        const std::complex<double> q = std::exp(std::complex<double>(0.0, -w));  // q^-1 on the unit circle
        // B(q) = Σ b_j q^{−(j)} (b1 at q^0), F(q) = 1 + Σ f_i q^{−i}; G = q^{−nk}·B/F.
        std::complex<double> b(0.0), fq(1.0), qj(1.0);
        std::vector<std::complex<double>> db(o.nb), df(o.nf);
        for (int j = 0; j < o.nb; ++j, qj *= q) b += model.b[j] * qj, db[j] = qj;
        qj = q;
        for (int i = 0; i < o.nf; ++i, qj *= q) fq += model.f[i] * qj, df[i] = qj;
        const std::complex<double> delay = std::pow(q, o.nk);
        g = delay * b / fq;
        // ∂G/∂b_j = delay·q^{−j}/F, ∂G/∂f_i = −G·q^{−i}/F.
        for (int j = 0; j < o.nb; ++j) dg[j] = delay * db[j] / fq;
        for (int i = 0; i < o.nf; ++i) dg[o.nb + i] = -g * df[i] / fq;
      });
}

}  // namespace derrick::identification
