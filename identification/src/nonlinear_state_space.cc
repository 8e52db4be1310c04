#include "derrick/identification/nonlinear_state_space.h"

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "derrick/input_error.h"

namespace derrick::identification {

void NonlinearStateSpaceModel::SetStructure(int nx, int nu, int ny, int sdeg, int odeg, bool d) {
  states = nx;
  inputs = nu;
  outputs = ny;
  state_degree = sdeg;
  output_degree = odeg;
  feedthrough = d;
  state_terms = sdeg >= 2 ? PolynomialTerms(nx + nu, 2, sdeg) : std::vector<NarxTerm>{};
  output_terms = odeg >= 2 ? PolynomialTerms(nx + nu, 2, odeg) : std::vector<NarxTerm>{};
  theta.assign(num_parameters(), 0.0);
  u_mean.assign(nu, 0.0);
  u_scale.assign(nu, 1.0);
  y_mean.assign(ny, 0.0);
  y_scale.assign(ny, 1.0);
}

int NonlinearStateSpaceModel::num_parameters() const {
  return offset_f() + outputs * static_cast<int>(output_terms.size());
}

void ValidateNonlinearStateSpaceModel(const NonlinearStateSpaceModel& m, const std::string& where) {
  if (m.states < 1 || m.states > 12) throw InputError(where + ": states = " + std::to_string(m.states) + ", expected 1..12");
  if (m.inputs < 1 || m.inputs > 8 || m.outputs < 1 || m.outputs > 8) {
    throw InputError(where + ": 1..8 inputs and outputs expected");
  }
  if (m.state_degree > 4 || m.output_degree > 4) throw InputError(where + ": polynomial degrees above 4");
  if (static_cast<int>(m.theta.size()) != m.num_parameters()) {
    throw InputError(where + ": " + std::to_string(m.theta.size()) + " coefficients, expected " +
                     std::to_string(m.num_parameters()));
  }
  for (double v : m.theta) {
    if (!std::isfinite(v)) throw InputError(where + ": a coefficient is not finite");
  }
  auto check = [&](const std::vector<double>& mean, const std::vector<double>& scale, int n, const char* what) {
    if (static_cast<int>(mean.size()) != n || static_cast<int>(scale.size()) != n) {
      throw InputError(where + ": " + what + " normalisation has the wrong size");
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(mean[i]) || !(scale[i] > 0.0) || !std::isfinite(scale[i])) {
        throw InputError(where + ": " + what + " normalisation must be finite with positive scales");
      }
    }
  };
  check(m.u_mean, m.u_scale, m.inputs, "the input");
  check(m.y_mean, m.y_scale, m.outputs, "the output");
  for (const auto* terms : {&m.state_terms, &m.output_terms}) {
    for (const NarxTerm& t : *terms) {
      for (int k : t) {
        if (k < 0 || k >= m.states + m.inputs) throw InputError(where + ": a monomial names a variable out of range");
      }
    }
  }
  if (!(m.sample_time > 0.0) || !std::isfinite(m.sample_time)) throw InputError(where + ": sample_time must be > 0");
}

double SpectralRadiusOfA(const NonlinearStateSpaceModel& m, const double* theta) {
  Eigen::MatrixXd a(m.states, m.states);
  for (int i = 0; i < m.states; ++i) {
    for (int j = 0; j < m.states; ++j) a(i, j) = theta[i * m.states + j];
  }
  if (!a.allFinite()) return INFINITY;
  return a.eigenvalues().cwiseAbs().maxCoeff();
}

std::vector<std::vector<double>> Simulate(const NonlinearStateSpaceModel& m, const MimoRecord& record,
                                          const std::vector<double>& initial_state) {
  const int n = record.samples();
  // NaN where nothing is written: after a divergence the outputs up to it stay, the rest are NaN.
  std::vector<double> flat(static_cast<size_t>(n) * m.outputs, NAN);
  std::vector<std::vector<double>> y(m.outputs);
  SimulateNonlinearStateSpace(m, m.theta.data(), record, initial_state.empty() ? nullptr : initial_state.data(), flat.data());
  for (int j = 0; j < m.outputs; ++j) {
    y[j].resize(n);
    for (int t = 0; t < n; ++t) y[j][t] = flat[static_cast<size_t>(t) * m.outputs + j];
  }
  return y;
}

}  // namespace derrick::identification
