#include "derrick/identification/hammerstein_wiener.h"

#include <cmath>

#include "derrick/check.h"

namespace derrick::identification {

double OeStaticGain(const OeOrders& orders, const double* theta) {
  double b = 0.0, f = 1.0;
  for (int j = 0; j < orders.nb; ++j) b += theta[j];
  for (int i = 0; i < orders.nf; ++i) f += theta[orders.nb + i];
  return b / f;
}

void ValidateHammersteinWienerModel(const HammersteinWienerModel& m, const std::string& where) {
  ValidateOeOrders(m.orders, where + ": linear block");
  m.input.ValidateParameters(m.input_params, where + ": input nonlinearity");
  m.output.ValidateParameters(m.output_params, where + ": output nonlinearity");
  if (static_cast<int>(m.oe_params.size()) != m.orders.num_parameters()) {
    throw InputError(where + ": the linear block takes nb + nf = " + std::to_string(m.orders.num_parameters()) +
                     " parameters, got " + std::to_string(m.oe_params.size()));
  }
  for (size_t i = 0; i < m.oe_params.size(); ++i) {
    if (!std::isfinite(m.oe_params[i])) throw InputError(where + ": linear parameter " + std::to_string(i) + " is not finite");
  }
  if (!(m.sample_time > 0.0) || !std::isfinite(m.sample_time)) throw InputError(where + ": sample_time must be > 0");
}

int NumParameters(const HammersteinWienerModel& m) {
  return m.input.num_parameters() + m.orders.num_parameters() + m.output.num_parameters();
}

std::vector<double> PackParameters(const HammersteinWienerModel& m) {
  std::vector<double> theta(m.input_params);
  theta.insert(theta.end(), m.oe_params.begin(), m.oe_params.end());
  theta.insert(theta.end(), m.output_params.begin(), m.output_params.end());
  return theta;
}

void UnpackParameters(const std::vector<double>& theta, HammersteinWienerModel& m) {
  DERRICK_CHECK(static_cast<int>(theta.size()) == NumParameters(m),
                "Hammerstein-Wiener model: " + std::to_string(NumParameters(m)) + " parameters expected, got " +
                    std::to_string(theta.size()));
  const auto a = theta.begin() + m.input.num_parameters();
  const auto b = a + m.orders.num_parameters();
  m.input_params.assign(theta.begin(), a);
  m.oe_params.assign(a, b);
  m.output_params.assign(b, theta.end());
}

std::vector<double> Simulate(const HammersteinWienerModel& m, const std::vector<double>& u,
                             const std::vector<double>& initial_state) {
  ValidateHammersteinWienerModel(m, "Hammerstein-Wiener model");
  const double* x0 = InitialStateOrRest(initial_state, InitialStateSize(m), "Hammerstein-Wiener model");
  const std::vector<double> theta = PackParameters(m);
  std::vector<double> y(u.size());
  SimulateHammersteinWiener(m, theta.data(), u.data(), static_cast<int>(u.size()), y.data(), 0, x0);
  return y;
}

HammersteinWienerGauge GaugeFor(NonlinearityKind input, NonlinearityKind output, bool linear_fixed) {
  const bool f = AbsorbsAffine(input), g = AbsorbsAffine(output);
  return {.unit_linear_gain = !linear_fixed && (f || g), .unit_input_slope = f && g};
}

HammersteinWienerGauge GaugeFor(const HammersteinWienerModel& m, bool linear_fixed) {
  return GaugeFor(m.input.kind(), m.output.kind(), linear_fixed);
}

void ApplyGauge(const HammersteinWienerGauge& gauge, HammersteinWienerModel& m) {
  ValidateHammersteinWienerModel(m, "Hammerstein-Wiener model");
  const OeOrders& o = m.orders;
  if (gauge.unit_linear_gain) {
    const double k = OeStaticGain(o, m.oe_params.data());
    if (!std::isfinite(k) || k == 0.0) {
      throw InputError("Hammerstein-Wiener gauge: the linear block's static gain B(1)/F(1) is " + std::to_string(k) +
                       ", so it cannot be normalised to 1");
    }
    // x = B/F·v becomes x/k; g(x) = g(k·(x/k)), or f takes the factor when g cannot.
    if (!MapInputAffine(k, 0.0, m.output, m.output_params) && !MapOutputAffine(m.input, k, 0.0, m.input_params)) {
      throw InputError("Hammerstein-Wiener gauge: neither nonlinearity can absorb the linear block's gain");
    }
    for (int j = 0; j < o.nb; ++j) m.oe_params[j] /= k;
  }
  if (gauge.unit_input_slope) {
    const double lo = m.input.range_lo(), hi = m.input.range_hi();
    const double f_lo = m.input.Evaluate(m.input_params.data(), lo), f_hi = m.input.Evaluate(m.input_params.data(), hi);
    const double a = (f_hi - f_lo) / (hi - lo);
    if (!(std::abs(a) > 1e-12 * (1.0 + std::abs(f_lo) + std::abs(f_hi)))) {
      throw InputError("Hammerstein-Wiener gauge: f takes the same value at both ends of its range, so its mean "
                       "slope cannot be normalised to 1");
    }
    // f = a·f̃ with f̃'s mean slope 1; then x = a·x̃, which g takes as g(a·x̃).
    std::vector<double> g_params = m.output_params;
    Nonlinearity g = m.output;
    if (!MapInputAffine(a, 0.0, g, g_params) || !MapOutputAffine(m.input, 1.0 / a, 0.0, m.input_params)) {
      throw InputError("Hammerstein-Wiener gauge: normalising f's slope needs f and g that absorb scales");
    }
    m.output = std::move(g);
    m.output_params = std::move(g_params);
  }
}

}  // namespace derrick::identification
