#include "derrick/identification/wiener_hammerstein.h"

#include <algorithm>
#include <cmath>

#include "derrick/check.h"

namespace derrick::identification {
namespace {

void ValidateLinear(const OeOrders& o, const std::vector<double>& theta, const std::string& where) {
  ValidateOeOrders(o, where);
  if (static_cast<int>(theta.size()) != o.num_parameters()) {
    throw InputError(where + ": takes nb + nf = " + std::to_string(o.num_parameters()) + " parameters, got " +
                     std::to_string(theta.size()));
  }
  for (size_t i = 0; i < theta.size(); ++i) {
    if (!std::isfinite(theta[i])) throw InputError(where + ": parameter " + std::to_string(i) + " is not finite");
  }
}

double NormalisableGain(const OeOrders& o, const std::vector<double>& theta, const char* block) {
  const double k = OeStaticGain(o, theta.data());
  if (!std::isfinite(k) || k == 0.0) {
    throw InputError(std::string("Wiener-Hammerstein gauge: the ") + block + " linear block's static gain is " +
                     std::to_string(k) + ", so it cannot be normalised to 1");
  }
  return k;
}

}  // namespace

void ValidateWienerHammersteinModel(const WienerHammersteinModel& m, const std::string& where) {
  ValidateLinear(m.first_orders, m.first_params, where + ": first linear block");
  m.nonlinearity.ValidateParameters(m.nonlinearity_params, where + ": nonlinearity");
  ValidateLinear(m.second_orders, m.second_params, where + ": second linear block");
  if (!(m.sample_time > 0.0) || !std::isfinite(m.sample_time)) throw InputError(where + ": sample_time must be > 0");
}

int NumParameters(const WienerHammersteinModel& m) {
  return m.first_orders.num_parameters() + m.nonlinearity.num_parameters() + m.second_orders.num_parameters();
}

std::vector<double> PackParameters(const WienerHammersteinModel& m) {
  std::vector<double> theta(m.first_params);
  theta.insert(theta.end(), m.nonlinearity_params.begin(), m.nonlinearity_params.end());
  theta.insert(theta.end(), m.second_params.begin(), m.second_params.end());
  return theta;
}

void UnpackParameters(const std::vector<double>& theta, WienerHammersteinModel& m) {
  DERRICK_CHECK(static_cast<int>(theta.size()) == NumParameters(m),
                "Wiener-Hammerstein model: " + std::to_string(NumParameters(m)) + " parameters expected, got " +
                    std::to_string(theta.size()));
  const auto a = theta.begin() + m.first_orders.num_parameters();
  const auto b = a + m.nonlinearity.num_parameters();
  m.first_params.assign(theta.begin(), a);
  m.nonlinearity_params.assign(a, b);
  m.second_params.assign(b, theta.end());
}

std::vector<double> Simulate(const WienerHammersteinModel& m, const std::vector<double>& u,
                             const std::vector<double>& initial_state) {
  ValidateWienerHammersteinModel(m, "Wiener-Hammerstein model");
  const double* x0 = InitialStateOrRest(initial_state, InitialStateSize(m), "Wiener-Hammerstein model");
  const std::vector<double> theta = PackParameters(m);
  std::vector<double> y(u.size());
  SimulateWienerHammerstein(m, theta.data(), u.data(), static_cast<int>(u.size()), y.data(), 0, x0);
  return y;
}

WienerHammersteinGauge GaugeFor(NonlinearityKind kind, bool linear_fixed) {
  if (linear_fixed) return {};
  return {.unit_first_gain = true, .unit_second_gain = AbsorbsAffine(kind)};
}

WienerHammersteinGauge GaugeFor(const WienerHammersteinModel& m, bool linear_fixed) {
  return GaugeFor(m.nonlinearity.kind(), linear_fixed);
}

void ApplyGauge(const WienerHammersteinGauge& gauge, WienerHammersteinModel& m) {
  ValidateWienerHammersteinModel(m, "Wiener-Hammerstein model");
  if (gauge.unit_first_gain) {
    const double k = NormalisableGain(m.first_orders, m.first_params, "first");
    // x1/k enters h(k·x); or h(k·x) = k·h'(x) (positive homogeneity of saturation and dead zone,
    // and a unit gain), and the second block takes k.
    if (!MapInputAffine(k, 0.0, m.nonlinearity, m.nonlinearity_params)) {
      if (m.nonlinearity.kind() == NonlinearityKind::kSaturation || m.nonlinearity.kind() == NonlinearityKind::kDeadZone) {
        double& lo = m.nonlinearity_params[0];
        double& hi = m.nonlinearity_params[1];
        const double new_lo = (k > 0.0 ? lo : hi) / k, new_hi = (k > 0.0 ? hi : lo) / k;
        lo = new_lo;
        hi = new_hi;
        // The range (the limits' bounds in a fit) follows the input it describes.
        const Nonlinearity& h = m.nonlinearity;
        const double r_lo = std::min(h.range_lo() / k, h.range_hi() / k), r_hi = std::max(h.range_lo() / k, h.range_hi() / k);
        m.nonlinearity = h.kind() == NonlinearityKind::kSaturation ? Nonlinearity::Saturation(r_lo, r_hi)
                                                                   : Nonlinearity::DeadZone(r_lo, r_hi);
      } else if (m.nonlinearity.kind() != NonlinearityKind::kUnitGain) {
        throw InputError("Wiener-Hammerstein gauge: the nonlinearity cannot absorb the first block's gain");
      }
      for (int j = 0; j < m.second_orders.nb; ++j) m.second_params[j] *= k;
    }
    for (int j = 0; j < m.first_orders.nb; ++j) m.first_params[j] /= k;
  }
  if (gauge.unit_second_gain) {
    const double k = NormalisableGain(m.second_orders, m.second_params, "second");
    if (!MapOutputAffine(m.nonlinearity, k, 0.0, m.nonlinearity_params)) {
      throw InputError("Wiener-Hammerstein gauge: the nonlinearity cannot absorb the second block's gain");
    }
    for (int j = 0; j < m.second_orders.nb; ++j) m.second_params[j] /= k;
  }
}

}  // namespace derrick::identification
