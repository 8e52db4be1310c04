#include "multi_start.h"
#include "fit_solver_options.h"
#include "uncertainty_at_optimum.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "derrick/identification/narx_model.h"
#include "derrick/input_error.h"
#include "derrick/solvers/distributed.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification::internal {
namespace {

// Perturbation of the multi-start, relative to each parameter's scale (and absolute on pole radii
// and angles): large enough to leave a local minimum's basin, small enough to stay in the region
// the data describe.
constexpr double kPerturbation = 0.15;

// The residual of one record, r = y − ŷ over t ≥ init and every output, for double and Jet.

template <typename T>
void SimulateBlocks(const HammersteinWienerModel& m, const T* theta, const double* const* u, int n, T* y, int skip,
                    const T* state) {
  SimulateHammersteinWiener(m, theta, u[0], n, y, skip, state);
}
template <typename T>
void SimulateBlocks(const WienerHammersteinModel& m, const T* theta, const double* const* u, int n, T* y, int skip,
                    const T* state) {
  SimulateWienerHammerstein(m, theta, u[0], n, y, skip, state);
}
template <typename T>
void SimulateBlocks(const NarxModel& m, const T* theta, const double* const* u, int n, T* y, int skip, const T* state) {
  SimulateNarx(m, theta, u, n, y, skip, state);
}

int OutputsOf(const HammersteinWienerModel&) { return 1; }
int OutputsOf(const WienerHammersteinModel&) { return 1; }
int OutputsOf(const NarxModel& m) { return m.orders.outputs; }

// Every output's free run of a record (y[j][t]).
std::vector<std::vector<double>> SimulateRecord(const HammersteinWienerModel& m, const MimoRecord& r,
                                                const std::vector<double>& state) {
  return {Simulate(m, r.u[0], state)};
}
std::vector<std::vector<double>> SimulateRecord(const WienerHammersteinModel& m, const MimoRecord& r,
                                                const std::vector<double>& state) {
  return {Simulate(m, r.u[0], state)};
}
std::vector<std::vector<double>> SimulateRecord(const NarxModel& m, const MimoRecord& r, const std::vector<double>& state) {
  return Simulate(m, r, state);
}

// Where an estimated initial state starts. A block model's state is an injection into its linear
// blocks: zero is rest. A NARX model's state is its output over the first max_lag samples, so the
// measured outputs there are the natural start (zero would be a jump from rest to the record).
std::vector<double> StateStart(const HammersteinWienerModel&, const MimoRecord&, int nx) {
  return std::vector<double>(nx, 0.0);
}
std::vector<double> StateStart(const WienerHammersteinModel&, const MimoRecord&, int nx) {
  return std::vector<double>(nx, 0.0);
}
std::vector<double> StateStart(const NarxModel& m, const MimoRecord& r, int nx) {
  const int outputs = m.orders.outputs;
  std::vector<double> state(nx, 0.0);
  for (int k = 0; k < nx && k / outputs < r.samples(); ++k) state[k] = r.y[k % outputs][k / outputs];
  return state;
}

// The optimiser's vector is [the free model parameters | each experiment's initial state…]; this
// experiment's state starts at state_index (−1: from rest).
template <class Model>
class ExperimentResidual final {
 public:
  ExperimentResidual(const Model& structure, const Parameterization& param, const MimoRecord& record, int init,
                     int state_index)
      : structure_(&structure),
        param_(&param),
        record_(&record),
        n_(record.samples()),
        outputs_(OutputsOf(structure)),
        init_(init),
        state_index_(state_index) {
    for (const std::vector<double>& c : record.u) u_.push_back(c.data());
  }

  template <typename T>
  bool operator()(const T* free, T* r) const {
    // An unstable denominator is not a model: Ceres rejects the step and shrinks the trust region.
    if (!param_->Stable(free)) return false;
    std::vector<T> full(param_->num_full());
    param_->Expand(free, full.data());
    SimulateBlocks(*structure_, full.data(), u_.data(), n_, r, init_, state_index_ >= 0 ? free + state_index_ : nullptr);
    for (int i = 0; i < n_ - init_; ++i) {
      for (int j = 0; j < outputs_; ++j) r[i * outputs_ + j] = record_->y[j][init_ + i] - r[i * outputs_ + j];
    }
    return true;
  }

 private:
  const Model* structure_;
  const Parameterization* param_;
  const MimoRecord* record_;
  std::vector<const double*> u_;
  int n_, outputs_, init_, state_index_;
};

// 100·(1 − ‖y − ŷ‖/‖y − ȳ‖) over t ≥ init, per output.
template <class Model>
std::vector<double> FitPercentOf(const Model& m, const MimoRecord& r, int init, const std::vector<double>& state) {
  const std::vector<std::vector<double>> y_hat = SimulateRecord(m, r, state);
  std::vector<double> fits;
  for (size_t j = 0; j < y_hat.size(); ++j) {
    const std::vector<double>& y = r.y[j];
    double mean = 0.0;
    for (size_t t = init; t < y.size(); ++t) mean += y[t];
    mean /= static_cast<double>(y.size() - init);
    double err = 0.0, var = 0.0;
    for (size_t t = init; t < y.size(); ++t) {
      err += (y[t] - y_hat[j][t]) * (y[t] - y_hat[j][t]);
      var += (y[t] - mean) * (y[t] - mean);
    }
    fits.push_back(100.0 * (1.0 - std::sqrt(err / std::max(var, 1e-300))));
  }
  return fits;
}

// Multi-start LM from `start` (a model in the gauge `param` assumes; its parameters define the
// start), over the free parameters of `param`.

}  // namespace

template <class Model>
NonlinearFit<Model> RunStarts(const Model& start, const Parameterization& param, const FullLayout& layout,
                              const std::vector<MimoRecord>& records, const NonlinearFitOptions& options,
                              const std::vector<std::string>& free_names) {
  const auto clock_start = std::chrono::steady_clock::now();
  const int init = options.init_samples;
  using Residual = solvers::ResidualModelOf<ExperimentResidual<Model>>;
  const int nx = options.estimate_initial_state ? InitialStateSize(start) : 0;
  const int num_unknowns = param.num_free() + static_cast<int>(records.size()) * nx;
  std::vector<std::unique_ptr<Residual>> residuals;
  int total_residuals = 0;
  for (size_t e = 0; e < records.size(); ++e) {
    const int m = (records[e].samples() - init) * OutputsOf(start);
    const int state_index = nx > 0 ? param.num_free() + static_cast<int>(e) * nx : -1;
    residuals.push_back(std::make_unique<Residual>(
        ExperimentResidual<Model>(start, param, records[e], init, state_index), num_unknowns, m));
    total_residuals += m;
  }
  std::vector<double> free0 = param.Compress(PackParameters(start));
  std::vector<double> scales = param.Compress(layout.scales);
  std::vector<double> lower = param.Compress(layout.lower), upper = param.Compress(layout.upper);
  // The states start at rest, scaled by the level of the output they explain (they enter the
  // linear blocks, whose gains the gauge keeps near the output's scale).
  for (size_t e = 0; e < records.size(); ++e) {
    double level = 0.0;
    for (const std::vector<double>& channel : records[e].y) {
      for (double v : channel) level = std::max(level, std::abs(v));
    }
    const std::vector<double> state0 = StateStart(start, records[e], nx);
    for (int i = 0; i < nx; ++i) {
      free0.push_back(state0[i]);
      scales.push_back(level > 0.0 ? level : 1.0);
      lower.push_back(-1e300);
      upper.push_back(1e300);
    }
  }
  const auto clamp_to_bounds = [&](std::vector<double>& z) {
    for (size_t i = 0; i < z.size(); ++i) z[i] = std::clamp(z[i], lower[i], upper[i]);
  };

  NonlinearFit<Model> fit;
  fit.model = start;
  std::vector<double> best_free = free0;
  double best_cost = std::numeric_limits<double>::infinity();

  auto start_simulates = [&](const std::vector<double>& z) {
    if (!param.Stable(z.data())) return false;
    for (const auto& r : residuals) {
      std::vector<double> out(r->num_residuals());
      if (!r->Evaluate(z.data(), out.data())) return false;
    }
    return true;
  };

  // Nothing to estimate (unit gains around a frozen linear block): the start is the result.
  const int starts = num_unknowns == 0 ? 0 : options.starts;
  // One start, self-contained: its perturbation depends on (seed, s) only, so starts may run in
  // any order or at once and give the same results.
  struct Outcome {
    NonlinearFitStart record;
    std::vector<double> free;
    bool solved = false;
  };
  const auto run_start = [&](int s, int threads) {
    Outcome out;
    std::vector<double> z = free0;
    clamp_to_bounds(z);
    if (s > 0) {
      Uniform rng(options.seed, s);
      // Halve the perturbation until the start can be simulated (a perturbed saturation or
      // pwlinear block can make a marginal model blow up); give up on this start after 8 halvings.
      double delta = kPerturbation;
      bool ok = false;
      for (int attempt = 0; attempt < 8 && !ok; ++attempt, delta *= 0.5) {
        z = free0;
        param.Perturb(z, scales, delta, rng);
        clamp_to_bounds(z);
        ok = start_simulates(z);
      }
      if (!ok) {
        out.record.termination = "no simulable perturbation of the start";
        return out;
      }
    } else if (!start_simulates(z)) {
      throw InputError("nonlinear fit: the start cannot be simulated (non-finite output or unstable F)");
    }

    solvers::LeastSquaresProblem problem;
    solvers::ParameterSet set{"theta", {}};
    for (int i = 0; i < num_unknowns; ++i) {
      set.parameters.push_back({"p" + std::to_string(i), z[i], lower[i], upper[i], scales[i]});
    }
    problem.parameter_sets.push_back(std::move(set));
    for (size_t e = 0; e < residuals.size(); ++e) {
      problem.blocks.push_back({"experiment " + std::to_string(e), residuals[e].get(), 0, 1.0});
    }
    const solvers::LeastSquaresOptions o =
        FitSolverOptions(options, threads, static_cast<double>(total_residuals) * param.num_free());
    const solvers::LeastSquaresResult r = solvers::SolveLeastSquares(problem, o);
    static_cast<solvers::SolverOutcome&>(out.record) = r;  // status, termination, iterations, cost, optimality
    out.record.initial_cost = r.initial_cost;
    out.record.wall_s = r.wall_s;
    out.record.evaluation_s = r.evaluation_s;
    out.record.linear_solver_s = r.linear_solver_s;
    // LM never accepts an unstable step (the residual refuses it), so this guards only against a
    // solver that returns a point it did not evaluate.
    out.record.stable = param.Stable(r.parameters[0].data());
    out.free = r.parameters[0];
    out.solved = true;
    return out;
  };

  // Starts run side by side when there are threads for it: a start parallelises only its Jacobian's
  // Jet passes, while its residual evaluations and linear solves are serial, so whole starts on
  // separate threads scale better. Leftover threads go to the passes. Under mpirun the starts are
  // shared over the ranks as well (solvers/distributed.h); a single start shares its experiments
  // instead (FitSolverOptions asks for that, and a solve inside a shared start stays local).
  std::vector<Outcome> outcomes(starts);
  const int concurrent = std::max(1, std::min(options.threads, starts));
  const int threads_per_start = std::max(1, options.threads / concurrent);
  if (starts == 1) {
    outcomes[0] = run_start(0, threads_per_start);
  } else {
    namespace dist = solvers::distributed;
    const std::vector<std::string> done = dist::ForEachItem(starts, concurrent, [&](int s) {
      const Outcome o = run_start(s, threads_per_start);
      dist::ByteWriter w;
      dist::PutSolverOutcome(w, o.record);
      for (double v : {o.record.initial_cost, o.record.wall_s, o.record.evaluation_s, o.record.linear_solver_s}) w.Put(v);
      w.Put(o.record.stable);
      w.Put(o.free);
      w.Put(o.solved);
      return std::move(w.bytes());
    });
    for (int s = 0; s < starts; ++s) {
      dist::ByteReader in(done[s]);
      Outcome& o = outcomes[s];
      dist::GetSolverOutcome(in, o.record);
      for (double* v : {&o.record.initial_cost, &o.record.wall_s, &o.record.evaluation_s, &o.record.linear_solver_s}) *v = in.Get<double>();
      o.record.stable = in.Get<bool>();
      o.free = in.GetDoubles();
      o.solved = in.Get<bool>();
    }
  }

  for (int s = 0; s < starts; ++s) {
    const Outcome& o = outcomes[s];
    fit.starts.push_back(o.record);
    // Strictly better only: ties keep the lower start, so the choice does not depend on timing.
    if (o.solved && o.record.stable && std::isfinite(o.record.final_cost) && o.record.final_cost < best_cost) {
      best_cost = o.record.final_cost;
      best_free = o.free;
      fit.best_start = s;
      static_cast<solvers::SolverOutcome&>(fit) = o.record;
    }
  }

  std::vector<double> full(param.num_full());
  param.Expand(best_free.data(), full.data());
  UnpackParameters(full, fit.model);
  fit.initial_states.assign(records.size(), {});
  for (size_t e = 0; e < records.size() && nx > 0; ++e) {
    const auto begin = best_free.begin() + param.num_free() + static_cast<int>(e) * nx;
    fit.initial_states[e].assign(begin, begin + nx);
  }
  if (!std::isfinite(best_cost)) {
    fit.status = starts == 0 ? SolverStatus::kConverged : SolverStatus::kFailed;
    fit.termination = starts == 0 ? "no free parameters; the model is the start"
                                  : "every start failed or ended unstable; the model is the start";
    best_cost = 0.0;
    for (const MimoRecord& r : records) {
      const std::vector<std::vector<double>> y_hat = SimulateRecord(fit.model, r, {});
      for (size_t j = 0; j < y_hat.size(); ++j) {
        for (size_t t = init; t < y_hat[j].size(); ++t) best_cost += (r.y[j][t] - y_hat[j][t]) * (r.y[j][t] - y_hat[j][t]);
      }
    }
  }
  fit.final_cost = best_cost;
  if (std::isfinite(best_cost) && fit.status != SolverStatus::kFailed && starts > 0) {
    std::vector<std::string> names;
    for (int i = 0; i < param.num_free(); ++i) {
      names.push_back(static_cast<int>(free_names.size()) == param.num_free() ? free_names[i] : "p" + std::to_string(i));
    }
    for (size_t e = 0; e < records.size(); ++e) {
      for (int i = 0; i < nx; ++i) names.push_back("state " + std::to_string(e) + "." + std::to_string(i));
    }
    std::vector<const solvers::ResidualModel*> blocks;
    for (const auto& r : residuals) blocks.push_back(r.get());
    fit.uncertainty = UncertaintyAtOptimum(names, best_free, blocks, options.threads);
  }
  for (size_t e = 0; e < records.size(); ++e) {
    fit.output_fit_percent.push_back(FitPercentOf(fit.model, records[e], init, fit.initial_states[e]));
    fit.fit_percent.push_back(fit.output_fit_percent.back()[0]);
  }
  fit.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return fit;
}

template HammersteinWienerFit RunStarts(const HammersteinWienerModel&, const Parameterization&, const FullLayout&,
                                        const std::vector<MimoRecord>&, const NonlinearFitOptions&,
                                        const std::vector<std::string>&);
template NonlinearFit<NarxModel> RunStarts(const NarxModel&, const Parameterization&, const FullLayout&,
                                           const std::vector<MimoRecord>&, const NonlinearFitOptions&,
                                           const std::vector<std::string>&);
template WienerHammersteinFit RunStarts(const WienerHammersteinModel&, const Parameterization&, const FullLayout&,
                                        const std::vector<MimoRecord>&, const NonlinearFitOptions&,
                                        const std::vector<std::string>&);

}  // namespace derrick::identification::internal
