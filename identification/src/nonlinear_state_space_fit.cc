// PNLSS identification (nonlinear_state_space_fit.h): an ARX start realised in state space, the
// linear model refined on the simulation error, then the polynomial terms added and all refined.

#include "derrick/identification/nonlinear_state_space_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "derrick/identification/validation.h"
#include "derrick/input_error.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"
#include "fit_solver_options.h"
#include "uncertainty_at_optimum.h"

namespace derrick::identification {
namespace {

constexpr double kMaxStartRadius = 0.99;

// Per channel mean and standard deviation over every record (a constant channel keeps scale 1).
void Normalise(const std::vector<MimoRecord>& records, NonlinearStateSpaceModel& m) {
  auto stats = [&](auto channels_of, int count, std::vector<double>& mean, std::vector<double>& scale) {
    for (int c = 0; c < count; ++c) {
      double sum = 0.0, sq = 0.0, n = 0.0;
      for (const MimoRecord& r : records) {
        for (double v : channels_of(r)[c]) sum += v, sq += v * v, n += 1.0;
      }
      mean[c] = sum / n;
      const double var = std::max(0.0, sq / n - mean[c] * mean[c]);
      scale[c] = var > 0.0 ? std::sqrt(var) : 1.0;
    }
  };
  stats([](const MimoRecord& r) -> const std::vector<std::vector<double>>& { return r.u; }, m.inputs, m.u_mean, m.u_scale);
  stats([](const MimoRecord& r) -> const std::vector<std::vector<double>>& { return r.y; }, m.outputs, m.y_mean, m.y_scale);
}

// The start: per output j, ȳ_j(t) = −Σ_k a_k ȳ_j(t−k) + Σ_i Σ_k b_ik ū_i(t−k) (k = 1 … n, and
// k = 0 with feedthrough) by least squares, realised in observable canonical form,
//   A_j = [−a | I; 0], B_j row k−1 = b_·k (minus b_·0·a_k with feedthrough), C row j = e_1, D = b_·0,
// the blocks stacked on the diagonal. Poles outside 0.99 are scaled onto it (a_k → a_k·r^k).
void ArxStart(const std::vector<MimoRecord>& records, NonlinearStateSpaceModel& m, int init) {
  const int n = m.states / m.outputs, nu = m.inputs, first_lag = m.feedthrough ? 0 : 1;
  const int columns = n + nu * (n + 1 - first_lag);
  for (int j = 0; j < m.outputs; ++j) {
    std::vector<std::vector<double>> rows;
    std::vector<double> target;
    for (const MimoRecord& r : records) {
      auto un = [&](int i, int t) { return (r.u[i][t] - m.u_mean[i]) / m.u_scale[i]; };
      auto yn = [&](int t) { return (r.y[j][t] - m.y_mean[j]) / m.y_scale[j]; };
      for (int t = std::max(n, init); t < r.samples(); ++t) {
        std::vector<double> row;
        for (int k = 1; k <= n; ++k) row.push_back(-yn(t - k));
        for (int i = 0; i < nu; ++i) {
          for (int k = first_lag; k <= n; ++k) row.push_back(un(i, t - k));
        }
        rows.push_back(row);
        target.push_back(yn(t));
      }
    }
    if (static_cast<int>(rows.size()) < 2 * columns) {
      throw InputError("nonlinear state-space fit: too few samples for the linear start (" + std::to_string(rows.size()) +
                       " rows for " + std::to_string(columns) + " coefficients)");
    }
    Eigen::MatrixXd phi(rows.size(), columns);
    Eigen::VectorXd y(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      for (int c = 0; c < columns; ++c) phi(r, c) = rows[r][c];
      y(r) = target[r];
    }
    const Eigen::VectorXd w = phi.colPivHouseholderQr().solve(y);
    std::vector<double> a(w.data(), w.data() + n);
    // Poles: the companion matrix's eigenvalues; scale them into the circle if needed.
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) companion(k, 0) = -a[k];
    for (int k = 0; k + 1 < n; ++k) companion(k, k + 1) = 1.0;
    const double radius = companion.eigenvalues().cwiseAbs().maxCoeff();
    if (!(radius < kMaxStartRadius)) {
      const double s = kMaxStartRadius / radius;
      double p = 1.0;
      for (int k = 0; k < n; ++k) p *= s, a[k] *= p;
    }
    const int base = j * n;
    double* theta = m.theta.data();
    for (int k = 0; k < n; ++k) theta[(base + k) * m.states + base] = -a[k];
    for (int k = 0; k + 1 < n; ++k) theta[(base + k) * m.states + base + k + 1] = 1.0;
    for (int i = 0; i < nu; ++i) {
      const double* b = w.data() + n + i * (n + 1 - first_lag);  // b[k − first_lag] = b_ik
      const double b0 = m.feedthrough ? b[0] : 0.0;
      for (int k = 1; k <= n; ++k) theta[m.offset_b() + (base + k - 1) * nu + i] = b[k - first_lag] - b0 * a[k - 1];
      if (m.feedthrough) theta[m.offset_d() + j * nu + i] = b0;
    }
    theta[m.offset_c() + j * m.states + base] = 1.0;
  }
}

// r = y − ŷ over every output and sample t ≥ init of one record. The optimiser's vector is [the
// free entries of θ (free_index) | every record's initial state]; this record's state starts at
// state_index (−1: rest).
class RecordResidual final {
 public:
  RecordResidual(const NonlinearStateSpaceModel& structure, const std::vector<int>& free_index, const MimoRecord& record,
                 int init, int state_index)
      : m_(&structure), free_(&free_index), record_(&record), init_(init), state_index_(state_index) {}

  template <typename T>
  bool operator()(const T* z, T* r) const {
    std::vector<T> theta(m_->theta.begin(), m_->theta.end());
    for (size_t k = 0; k < free_->size(); ++k) theta[(*free_)[k]] = z[k];
    std::vector<double> a(m_->states * m_->states);
    for (size_t i = 0; i < a.size(); ++i) a[i] = ValueOf(theta[i]);
    if (!(SpectralRadiusOfA(*m_, a.data()) < 1.0)) return false;  // the linear part must stay stable
    if (!SimulateNonlinearStateSpace(*m_, theta.data(), *record_, state_index_ >= 0 ? z + state_index_ : nullptr, r, init_)) {
      return false;
    }
    const int n = record_->samples();
    for (int t = init_; t < n; ++t) {
      for (int j = 0; j < m_->outputs; ++j) {
        T& e = r[(t - init_) * m_->outputs + j];
        e = T(record_->y[j][t]) - e;
      }
    }
    return true;
  }

 private:
  const NonlinearStateSpaceModel* m_;
  const std::vector<int>* free_;
  const MimoRecord* record_;
  int init_, state_index_;
};

using Residual = solvers::ResidualModelOf<RecordResidual>;


struct Stage {
  solvers::LeastSquaresResult result;
  std::vector<double> z;
};

// One least-squares stage over θ's entries free_index (the rest held at m.theta) and, with
// estimate_state, every record's state (starting at `states`). Writes the optimum into m.theta.
Stage RunStage(NonlinearStateSpaceModel& m, const std::vector<int>& free_index, const std::vector<double>& scales,
               const std::vector<MimoRecord>& records, std::vector<std::vector<double>>& states,
               const NonlinearFitOptions& options, std::vector<std::unique_ptr<Residual>>* kept_blocks = nullptr) {
  const int nx = options.estimate_initial_state ? m.states : 0;
  const int nfree = static_cast<int>(free_index.size());
  const int unknowns = nfree + static_cast<int>(records.size()) * nx;
  std::vector<std::unique_ptr<Residual>> blocks;
  for (size_t e = 0; e < records.size(); ++e) {
    blocks.push_back(std::make_unique<Residual>(
        RecordResidual(m, free_index, records[e], options.init_samples, nx > 0 ? nfree + static_cast<int>(e) * nx : -1),
        unknowns, (records[e].samples() - options.init_samples) * m.outputs));
  }
  solvers::LeastSquaresProblem problem;
  solvers::ParameterSet set{"theta", {}};
  for (int k = 0; k < nfree; ++k) set.parameters.push_back({"p" + std::to_string(k), m.theta[free_index[k]], -1e300, 1e300, scales[k]});
  for (size_t e = 0; e < records.size(); ++e) {
    for (int i = 0; i < nx; ++i) set.parameters.push_back({"x0", states[e][i], -1e300, 1e300, 1.0});
  }
  problem.parameter_sets.push_back(std::move(set));
  for (size_t e = 0; e < blocks.size(); ++e) problem.blocks.push_back({"record " + std::to_string(e), blocks[e].get(), 0, 1.0});
  int rows = 0;
  for (const auto& b : blocks) rows += b->num_residuals();
  const solvers::LeastSquaresOptions o = internal::FitSolverOptions(options, options.threads, static_cast<double>(rows) * unknowns);
  Stage s;
  s.result = solvers::SolveLeastSquares(problem, o);
  s.z = s.result.parameters[0];
  // The engine returns its best point; keep it only if it is one (a failed stage keeps the start).
  if (s.result.status != solvers::SolverStatus::kFailed && std::isfinite(s.result.final_cost)) {
    for (int k = 0; k < nfree; ++k) m.theta[free_index[k]] = s.z[k];
    for (size_t e = 0; e < records.size(); ++e) {
      for (int i = 0; i < nx; ++i) states[e][i] = s.z[nfree + e * nx + i];
    }
  }
  if (kept_blocks) *kept_blocks = std::move(blocks);
  return s;
}

double CostOf(const NonlinearStateSpaceModel& m, const std::vector<MimoRecord>& records,
              const std::vector<std::vector<double>>& states, int init, bool with_states) {
  double cost = 0.0;
  for (size_t e = 0; e < records.size(); ++e) {
    const std::vector<std::vector<double>> y = Simulate(m, records[e], with_states ? states[e] : std::vector<double>{});
    for (int j = 0; j < m.outputs; ++j) {
      for (int t = init; t < records[e].samples(); ++t) cost += (records[e].y[j][t] - y[j][t]) * (records[e].y[j][t] - y[j][t]);
    }
  }
  return std::isfinite(cost) ? cost : INFINITY;
}

}  // namespace

std::vector<std::string> StateSpaceParameterNames(const NonlinearStateSpaceModel& m) {
  std::vector<std::string> names(m.num_parameters());
  auto block = [&](const std::string& name, int offset, int rows, int cols) {
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) names[offset + i * cols + j] = name + "[" + std::to_string(i) + "," + std::to_string(j) + "]";
    }
  };
  block("A", 0, m.states, m.states);
  block("B", m.offset_b(), m.states, m.inputs);
  block("C", m.offset_c(), m.outputs, m.states);
  if (m.feedthrough) block("D", m.offset_d(), m.outputs, m.inputs);
  block("a", m.offset_state_bias(), m.states, 1);
  block("c", m.offset_output_bias(), m.outputs, 1);
  block("E", m.offset_e(), m.states, static_cast<int>(m.state_terms.size()));
  block("F", m.offset_f(), m.outputs, static_cast<int>(m.output_terms.size()));
  return names;
}

NonlinearStateSpaceFit FitNonlinearStateSpace(const NonlinearStateSpaceSpec& spec, const std::vector<MimoRecord>& records,
                                              const NonlinearFitOptions& options) {
  const auto clock_start = std::chrono::steady_clock::now();
  ValidateNonlinearFitOptions(options);
  if (records.empty()) throw InputError("nonlinear state-space fit: no record given");
  const int nu = static_cast<int>(records[0].u.size()), ny = static_cast<int>(records[0].y.size());
  if (nu < 1 || ny < 1) throw InputError("nonlinear state-space fit: at least one input and one output expected");
  if (spec.states < 1 || spec.states % ny != 0) {
    throw InputError("nonlinear state-space fit: states = " + std::to_string(spec.states) + ", expected a positive multiple of the " +
                     std::to_string(ny) + " outputs");
  }
  ValidateMimoRecords(records, nu, ny, options.init_samples + spec.states, "nonlinear state-space fit");
  NonlinearStateSpaceFit fit;
  NonlinearStateSpaceModel& m = fit.model;
  m.SetStructure(spec.states, nu, ny, spec.state_degree, spec.output_degree, spec.feedthrough);
  m.sample_time = spec.sample_time;
  ValidateNonlinearStateSpaceModel(m, "nonlinear state-space fit");
  Normalise(records, m);
  ArxStart(records, m, options.init_samples);
  std::vector<std::vector<double>> states(records.size(), std::vector<double>(m.states, 0.0));
  const bool with_states = options.estimate_initial_state;
  fit.start_cost = CostOf(m, records, states, options.init_samples, with_states);

  // Stage 2: the linear coefficients.
  std::vector<int> linear_index, all_index;
  std::vector<double> linear_scales, all_scales;
  const auto is_bias = [&](int k) { return k >= m.offset_state_bias() && k < m.offset_e(); };
  for (int k = 0; k < m.offset_e(); ++k) {
    if (is_bias(k) && !spec.offsets) continue;
    linear_index.push_back(k);
    linear_scales.push_back(std::max(std::abs(m.theta[k]), 0.1));
  }
  std::vector<std::unique_ptr<Residual>> blocks;
  const bool nonlinear = m.num_parameters() > m.offset_e();
  // A linear model's last stage is this one: keep its residual blocks for the covariance.
  const Stage linear = RunStage(m, linear_index, linear_scales, records, states, options, nonlinear ? nullptr : &blocks);
  fit.linear_status = linear.result.status;
  fit.linear_iterations = linear.result.iterations;
  fit.linear = m;
  fit.linear_cost = CostOf(m, records, states, options.init_samples, with_states);

  // Stage 3: everything, the polynomial coefficients from zero (normalised signals: terms of order 1).
  for (int k = 0; k < m.num_parameters(); ++k) {
    if (is_bias(k) && !spec.offsets) continue;
    all_index.push_back(k);
    all_scales.push_back(k < m.offset_e() ? std::max(std::abs(m.theta[k]), 0.1) : 0.1);
  }
  const Stage last = nonlinear ? RunStage(m, all_index, all_scales, records, states, options, &blocks) : linear;
  static_cast<solvers::SolverOutcome&>(fit) = last.result;
  fit.final_cost = CostOf(m, records, states, options.init_samples, with_states);
  if (with_states) fit.initial_states = states;
  for (size_t e = 0; e < records.size(); ++e) {
    const std::vector<std::vector<double>> y = Simulate(m, records[e], with_states ? states[e] : std::vector<double>{});
    std::vector<double> per;
    for (int j = 0; j < ny; ++j) {
      const bool finite = std::all_of(y[j].begin(), y[j].end(), [](double v) { return std::isfinite(v); });
      per.push_back(finite ? FitPercent(records[e].y[j], y[j], options.init_samples) : NAN);
    }
    fit.fit_percent.push_back(per);
  }
  const std::vector<int>& fitted = nonlinear ? all_index : linear_index;  // what the last stage fitted
  if (fit.status != solvers::SolverStatus::kFailed) {
    // Over what the last stage fitted: the free entries of θ, then the states.
    const std::vector<std::string> all_names = StateSpaceParameterNames(m);
    std::vector<std::string> names;
    std::vector<double> z;
    for (int k : fitted) names.push_back(all_names[k]), z.push_back(m.theta[k]);
    for (size_t e = 0; e < records.size() && with_states; ++e) {
      for (int i = 0; i < m.states; ++i) names.push_back("state " + std::to_string(e) + "." + std::to_string(i));
    }
    for (size_t e = 0; e < records.size() && with_states; ++e) z.insert(z.end(), states[e].begin(), states[e].end());
    std::vector<const solvers::ResidualModel*> views;
    for (const auto& b : blocks) views.push_back(b.get());
    fit.uncertainty = internal::UncertaintyAtOptimum(names, z, views, options.threads);
  }
  fit.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return fit;
}

std::vector<double> EstimateInitialState(const NonlinearStateSpaceModel& model, const MimoRecord& record, int window) {
  ValidateNonlinearStateSpaceModel(model, "initial state");
  ValidateMimoRecords({record}, model.inputs, model.outputs, 0, "initial state");
  if (window < model.states || window > record.samples()) {
    throw InputError("initial state: a window of " + std::to_string(window) + " samples for " + std::to_string(model.states) +
                     " states and a record of " + std::to_string(record.samples()) + " (use init_samples >= " +
                     std::to_string(model.states) + ")");
  }
  MimoRecord head = record;
  for (auto* channels : {&head.u, &head.y}) {
    for (std::vector<double>& c : *channels) c.resize(window);
  }
  NonlinearStateSpaceModel m = model;
  std::vector<std::vector<double>> states(1, std::vector<double>(m.states, 0.0));
  NonlinearFitOptions o;
  o.estimate_initial_state = true;
  o.max_iterations = 50;
  RunStage(m, {}, {}, {head}, states, o);
  return states[0];
}

}  // namespace derrick::identification
