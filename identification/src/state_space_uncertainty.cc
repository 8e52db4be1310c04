#include "derrick/identification/state_space_uncertainty.h"

#include <complex>
#include <map>
#include <string>

#include <Eigen/Dense>

#include "delta_method_response.h"
#include "derrick/identification/nonlinear_state_space_fit.h"
#include "derrick/input_error.h"

namespace derrick::identification {

FrequencyResponseBounds StateSpaceFrequencyResponse(const NonlinearStateSpaceModel& m, const ParameterUncertainty& u,
                                                    int input, int output, int points) {
  if (!m.state_terms.empty() || !m.output_terms.empty()) {
    throw InputError("state-space frequency response: the model has polynomial terms (a linear model expected)");
  }
  if (input < 0 || input >= m.inputs || output < 0 || output >= m.outputs) {
    throw InputError("state-space frequency response: input " + std::to_string(input) + " / output " +
                     std::to_string(output) + " out of range");
  }
  const int n = m.states;
  // Where each entry of θ sits in the covariance (entries it does not hold are fixed: no variance).
  std::map<std::string, int> row;
  for (size_t i = 0; i < u.names.size(); ++i) row[u.names[i]] = static_cast<int>(i);
  const std::vector<std::string> names = StateSpaceParameterNames(m);
  const auto index = [&](int k) {
    const auto it = row.find(names[k]);
    return it == row.end() ? -1 : it->second;
  };
  bool any = false;
  for (int k = 0; k < m.offset_state_bias(); ++k) any = any || index(k) >= 0;
  if (!any) throw InputError("state-space frequency response: the uncertainty holds none of A, B, C, D");

  Eigen::MatrixXcd a(n, n);
  Eigen::VectorXcd b(n), c(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) a(i, j) = m.theta[i * n + j];
    b(i) = m.theta[m.offset_b() + i * m.inputs + input];
    c(i) = m.theta[m.offset_c() + output * n + i];
  }
  const double d = m.feedthrough ? m.theta[m.offset_d() + output * m.inputs + input] : 0.0;
  // Normalised channels: ỹ = (y − ȳ)/s_y, ũ = (u − ū)/s_u, so G = G̃·s_y/s_u.
  const double scale = m.y_scale[output] / m.u_scale[input];
  return internal::DeltaMethodResponse(
      m.sample_time, points, u.covariance,
      [&](double w, std::complex<double>& g, std::vector<std::complex<double>>& dg) {
        const std::complex<double> z = std::exp(std::complex<double>(0.0, w));
        const Eigen::MatrixXcd inv = (z * Eigen::MatrixXcd::Identity(n, n) - a).inverse();
        const Eigen::RowVectorXcd cm = c.transpose() * inv;  // cᵀM
        const Eigen::VectorXcd mb = inv * b;                   // M b
        g = scale * ((cm * b)(0) + d);
        const auto add = [&](int k, std::complex<double> v) {
          if (const int r = index(k); r >= 0) dg[r] += scale * v;
        };
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) add(i * n + j, cm(i) * mb(j));
          add(m.offset_b() + i * m.inputs + input, cm(i));
          add(m.offset_c() + output * n + i, mb(i));
        }
        if (m.feedthrough) add(m.offset_d() + output * m.inputs + input, 1.0);
      });
}

}  // namespace derrick::identification
