#include "derrick/identification/initial_state.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "derrick/input_error.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

// One simulation entry point per model type, with the state as the only unknown; u[i] is input
// i's record (the block-oriented models have one), y every output's, sample by sample.
template <typename T>
void SimulateWithState(const OeModel& m, const T* theta, const double* const* u, int n, T* y, const T* d) {
  std::vector<double> shifted(u[0], u[0] + n);
  for (double& v : shifted) v -= m.input_offset;
  SimulateOe<T, double>(m.orders, theta, shifted.data(), n, y, d);
  for (int t = 0; t < n; ++t) y[t] += T(m.offset);
}
template <typename T>
void SimulateWithState(const HammersteinWienerModel& m, const T* theta, const double* const* u, int n, T* y, const T* d) {
  SimulateHammersteinWiener(m, theta, u[0], n, y, 0, d);
}
template <typename T>
void SimulateWithState(const WienerHammersteinModel& m, const T* theta, const double* const* u, int n, T* y, const T* d) {
  SimulateWienerHammerstein(m, theta, u[0], n, y, 0, d);
}

template <typename T>
void SimulateWithState(const NarxModel& m, const T* theta, const double* const* u, int n, T* y, const T* d) {
  SimulateNarx(m, theta, u, n, y, 0, d);
}

int OutputsOf(const OeModel&) { return 1; }
int OutputsOf(const HammersteinWienerModel&) { return 1; }
int OutputsOf(const WienerHammersteinModel&) { return 1; }
int OutputsOf(const NarxModel& m) { return m.orders.outputs; }

// Where LM starts: rest for a block model's injection; a NARX model's state is its output over the
// first max_lag samples, so the measured outputs there (exact when the window is that long).
double StateStart(const OeModel&, const MimoRecord&, int) { return 0.0; }
double StateStart(const HammersteinWienerModel&, const MimoRecord&, int) { return 0.0; }
double StateStart(const WienerHammersteinModel&, const MimoRecord&, int) { return 0.0; }
double StateStart(const NarxModel& m, const MimoRecord& r, int i) {
  return r.y[i % m.orders.outputs][i / m.orders.outputs];
}

std::vector<double> Theta(const OeModel& m) { return m.Parameters(); }
std::vector<double> Theta(const NarxModel& m) { return m.theta; }
std::vector<double> Theta(const HammersteinWienerModel& m) { return PackParameters(m); }
std::vector<double> Theta(const WienerHammersteinModel& m) { return PackParameters(m); }

// r(t) = y(t) − ŷ(t; d) over the window and every output, the model's parameters held fixed.
template <class Model>
struct WindowResidual {
  const Model* model;
  std::vector<double> theta;
  std::vector<const double*> u;
  const MimoRecord* record;
  int window;

  template <typename T>
  bool operator()(const T* d, T* r) const {
    std::vector<T> theta_t(theta.begin(), theta.end());
    SimulateWithState(*model, theta_t.data(), u.data(), window, r, d);
    const int outputs = static_cast<int>(record->y.size());
    for (int t = 0; t < window; ++t) {
      for (int j = 0; j < outputs; ++j) r[t * outputs + j] = record->y[j][t] - r[t * outputs + j];
    }
    return true;
  }
};

template <class Model>
std::vector<double> Estimate(const Model& model, const MimoRecord& record, int window) {
  const std::string where = "initial state";
  const int nx = InitialStateSize(model), outputs = OutputsOf(model);
  if (record.y.size() != static_cast<size_t>(outputs) || record.u.empty()) {
    throw InputError(where + ": a record of " + std::to_string(record.u.size()) + " inputs and " +
                     std::to_string(record.y.size()) + " outputs for a model of " + std::to_string(outputs) + " outputs");
  }
  const size_t n = record.u[0].size();
  for (const auto* channels : {&record.u, &record.y}) {
    for (const std::vector<double>& c : *channels) {
      if (c.size() != n) {
        throw InputError(where + ": u has " + std::to_string(n) + " samples and y " + std::to_string(c.size()));
      }
    }
  }
  if (window < nx) {
    throw InputError(where + ": a window of " + std::to_string(window) + " samples cannot determine the " +
                     std::to_string(nx) + " values of the model's initial state; use init_samples >= " +
                     std::to_string(nx));
  }
  if (static_cast<size_t>(window) > n) {
    throw InputError(where + ": the window of " + std::to_string(window) + " samples is longer than the record (" +
                     std::to_string(n) + ")");
  }
  double scale = 0.0;
  for (int t = 0; t < window; ++t) {
    for (const auto* channels : {&record.u, &record.y}) {
      for (const std::vector<double>& c : *channels) {
        if (!std::isfinite(c[t])) throw InputError(where + ": sample " + std::to_string(t) + " of the window is not finite");
      }
    }
    for (const std::vector<double>& c : record.y) scale = std::max(scale, std::abs(c[t]));
  }
  if (nx == 0) return {};
  std::vector<const double*> u;
  for (const std::vector<double>& c : record.u) u.push_back(c.data());
  const solvers::ResidualModelOf<WindowResidual<Model>> residual(
      WindowResidual<Model>{&model, Theta(model), u, &record, window}, nx, window * outputs);
  solvers::LeastSquaresProblem problem;
  solvers::ParameterSet set{"initial state", {}};
  for (int i = 0; i < nx; ++i) {
    set.parameters.push_back({"d" + std::to_string(i), StateStart(model, record, i), -1e300, 1e300, scale > 0.0 ? scale : 1.0});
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

template <class Model>
std::vector<double> Estimate(const Model& model, const std::vector<double>& u, const std::vector<double>& y, int window) {
  return Estimate(model, MimoRecord{{u}, {y}}, window);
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

std::vector<double> EstimateInitialState(const NarxModel& model, const MimoRecord& record, int window) {
  ValidateNarxModel(model, "initial state");
  if (static_cast<int>(record.u.size()) != model.orders.inputs) {
    throw InputError("initial state: a record of " + std::to_string(record.u.size()) + " inputs for a NARX model of " +
                     std::to_string(model.orders.inputs));
  }
  return Estimate(model, record, window);
}

}  // namespace derrick::identification
