#include "derrick/identification/initial_state.h"

#include <cmath>
#include <memory>
#include <string>

#include "derrick/input_error.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

// One simulation entry point per model type, with the state as the only unknown.
template <typename T>
void SimulateWithState(const OeModel& m, const T* theta, const double* u, int n, T* y, const T* d) {
  std::vector<double> shifted(u, u + n);
  for (double& v : shifted) v -= m.input_offset;
  SimulateOe<T, double>(m.orders, theta, shifted.data(), n, y, d);
  for (int t = 0; t < n; ++t) y[t] += T(m.offset);
}
template <typename T>
void SimulateWithState(const HammersteinWienerModel& m, const T* theta, const double* u, int n, T* y, const T* d) {
  SimulateHammersteinWiener(m, theta, u, n, y, 0, d);
}
template <typename T>
void SimulateWithState(const WienerHammersteinModel& m, const T* theta, const double* u, int n, T* y, const T* d) {
  SimulateWienerHammerstein(m, theta, u, n, y, 0, d);
}

template <typename T>
void SimulateWithState(const NarxModel& m, const T* theta, const double* u, int n, T* y, const T* d) {
  SimulateNarx(m, theta, u, n, y, 0, d);
}

// Where LM starts: rest for a block model's injection; a NARX model's state is its output over the
// first max_lag samples, so the measured outputs there (exact when the window is that long).
double StateStart(const OeModel&, const std::vector<double>&, int) { return 0.0; }
double StateStart(const HammersteinWienerModel&, const std::vector<double>&, int) { return 0.0; }
double StateStart(const WienerHammersteinModel&, const std::vector<double>&, int) { return 0.0; }
double StateStart(const NarxModel&, const std::vector<double>& y, int i) { return y[i]; }

std::vector<double> Theta(const OeModel& m) { return m.Parameters(); }
std::vector<double> Theta(const NarxModel& m) { return m.theta; }
std::vector<double> Theta(const HammersteinWienerModel& m) { return PackParameters(m); }
std::vector<double> Theta(const WienerHammersteinModel& m) { return PackParameters(m); }

// r(t) = y(t) − ŷ(t; d) over the window, the model's parameters held fixed.
template <class Model>
struct WindowResidual {
  const Model* model;
  std::vector<double> theta;
  const double* u;
  const double* y;
  int window;

  template <typename T>
  bool operator()(const T* d, T* r) const {
    std::vector<T> theta_t(theta.begin(), theta.end());
    SimulateWithState(*model, theta_t.data(), u, window, r, d);
    for (int t = 0; t < window; ++t) r[t] = y[t] - r[t];
    return true;
  }
};

template <class Model>
std::vector<double> Estimate(const Model& model, const std::vector<double>& u, const std::vector<double>& y,
                             int window) {
  const std::string where = "initial state";
  const int nx = InitialStateSize(model);
  if (u.size() != y.size()) {
    throw InputError(where + ": u has " + std::to_string(u.size()) + " samples and y " + std::to_string(y.size()));
  }
  if (window < nx) {
    throw InputError(where + ": a window of " + std::to_string(window) + " samples cannot determine the " +
                     std::to_string(nx) + " values of the model's initial state; use init_samples >= " +
                     std::to_string(nx));
  }
  if (static_cast<size_t>(window) > u.size()) {
    throw InputError(where + ": the window of " + std::to_string(window) + " samples is longer than the record (" +
                     std::to_string(u.size()) + ")");
  }
  double scale = 0.0;
  for (int t = 0; t < window; ++t) {
    if (!std::isfinite(u[t]) || !std::isfinite(y[t])) {
      throw InputError(where + ": sample " + std::to_string(t) + " of the window is not finite");
    }
    scale = std::max(scale, std::abs(y[t]));
  }
  if (nx == 0) return {};
  const solvers::ResidualModelOf<WindowResidual<Model>> residual(
      WindowResidual<Model>{&model, Theta(model), u.data(), y.data(), window}, nx, window);
  solvers::LeastSquaresProblem problem;
  solvers::ParameterSet set{"initial state", {}};
  for (int i = 0; i < nx; ++i) {
    set.parameters.push_back({"d" + std::to_string(i), StateStart(model, y, i), -1e300, 1e300, scale > 0.0 ? scale : 1.0});
  }
  problem.parameter_sets.push_back(std::move(set));
  problem.blocks.push_back({"window", &residual, 0, 1.0});
  solvers::LeastSquaresOptions options;
  options.max_iterations = 50;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  const solvers::LeastSquaresResult r = solvers::SolveLeastSquares(problem, options);
  return r.parameters[0];
}

}  // namespace

std::vector<double> EstimateInitialState(const OeModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window) {
  ValidateOeOrders(model.orders, "initial state");
  if (static_cast<int>(model.b.size()) != model.orders.nb || static_cast<int>(model.f.size()) != model.orders.nf) {
    throw InputError("initial state: the model's coefficient counts do not match its orders");
  }
  return Estimate(model, u, y, window);
}

std::vector<double> EstimateInitialState(const HammersteinWienerModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window) {
  ValidateHammersteinWienerModel(model, "initial state");
  return Estimate(model, u, y, window);
}

std::vector<double> EstimateInitialState(const WienerHammersteinModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window) {
  ValidateWienerHammersteinModel(model, "initial state");
  return Estimate(model, u, y, window);
}

std::vector<double> EstimateInitialState(const NarxModel& model, const std::vector<double>& u,
                                         const std::vector<double>& y, int window) {
  ValidateNarxModel(model, "initial state");
  return Estimate(model, u, y, window);
}

}  // namespace derrick::identification
