#include "derrick/identification/greybox_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/scalar.h"
#include "derrick/solvers/distributed.h"
#include "derrick/solvers/jet_cost_function.h"
#include "derrick/solvers/least_squares.h"

namespace derrick::identification {

int GreyBoxSignature::IndexOf(const std::vector<GreyBoxQuantity>& list, const std::string& name) {
  for (size_t i = 0; i < list.size(); ++i) {
    if (list[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

using Jet = solvers::TuningJet;

// One RK4 step of length h (a Jet where it ends on an event) from the fraction f0 of the sample
// interval k to f0 + df, the inputs linear between samples (evaluated at value times).
template <typename T>
struct Stepper {
  const GreyBoxModel& m;
  const T* p;
  const GreyBoxRecord& r;
  int n, ni;
  std::vector<double> ua, ub, uc;
  std::vector<T> k1, k2, k3, k4, xt;

  Stepper(const GreyBoxModel& model, const T* params, const GreyBoxRecord& record)
      : m(model), p(params), r(record), n(model.num_states()), ni(model.num_inputs()), ua(ni), ub(ni), uc(ni),
        k1(n), k2(n), k3(n), k4(n), xt(n) {}

  void Inputs(int k, double frac, std::vector<double>& out) const {
    for (int i = 0; i < ni; ++i) {
      const std::vector<double>& s = r.inputs[i];
      out[i] = frac == 0.0 ? s[k] : s[k] + frac * (s[k + 1] - s[k]);
    }
  }

  void Step(const std::vector<T>& x, int k, double f0, double df, const T& h, std::vector<T>& out) {
    Inputs(k, f0, ua);
    Inputs(k, f0 + 0.5 * df, ub);
    Inputs(k, f0 + df, uc);
    const T half = T(0.5) * h;
    m.Derivatives(x.data(), ua.data(), p, k1.data());
    for (int i = 0; i < n; ++i) xt[i] = x[i] + half * k1[i];
    m.Derivatives(xt.data(), ub.data(), p, k2.data());
    for (int i = 0; i < n; ++i) xt[i] = x[i] + half * k2[i];
    m.Derivatives(xt.data(), ub.data(), p, k3.data());
    for (int i = 0; i < n; ++i) xt[i] = x[i] + h * k3[i];
    m.Derivatives(xt.data(), uc.data(), p, k4.data());
    out.resize(n);
    for (int i = 0; i < n; ++i) out[i] = x[i] + h / T(6.0) * (k1[i] + T(2.0) * (k2[i] + k3[i]) + k4[i]);
  }
};

// The free run: the outputs at every sample to `on_sample(k, y)`; RK4 with `substeps` steps per
// sample and the inputs linear between samples. A model with events has each step that crosses a
// switch cut there: the crossing fraction θ is found on values (regula falsi on the event
// function), then taken in Jets from the bracket's ends, θ = g_a/(g_a − g_b), so that the step to
// the switch (θ·h) and the rest after it ((1 − θ)·h) carry the switching time's derivative. False
// when a state stops being finite.
template <typename T, class OnSample>
bool Run(const GreyBoxModel& m, const T* p, std::vector<T> x, const GreyBoxRecord& r, int substeps,
         OnSample on_sample) {
  const int n = m.num_states(), ne = m.num_events();
  const int samples = r.samples();
  const double h = r.sample_time / substeps;
  const double df = 1.0 / substeps;
  Stepper<T> stepper(m, p, r);
  std::vector<double> u(m.num_inputs());
  std::vector<T> y(m.num_outputs()), next(n), probe(n), g0(ne), g1(ne), gm(ne);
  // Events are measured at a step's ends with the inputs there.
  auto events = [&](const std::vector<T>& state, int k, double frac, std::vector<T>& g) {
    stepper.Inputs(k, frac, u);
    m.Events(state.data(), u.data(), p, g.data());
  };
  for (int k = 0; k < samples; ++k) {
    stepper.Inputs(k, 0.0, u);
    m.Outputs(x.data(), u.data(), p, y.data());
    on_sample(k, y.data());
    if (k + 1 == samples) break;
    for (int s = 0; s < substeps; ++s) {
      // Where the step starts in the sample interval (a fraction, for the inputs), what remains
      // of it (the same, and its length in seconds as a scalar: a Jet once a switch has cut it).
      double f = s * df, left = df;
      T rest = T(h);
      for (int cut = 0; cut < 4 && left > 1e-12 * df; ++cut) {
        stepper.Step(x, k, f, left, rest, next);
        // The event that changes sign first over the step (by linear interpolation of each; two
        // switches in one step, a stick's end and the band's exit, must be taken in their order).
        int e = -1;
        if (ne > 0) {
          events(x, k, f, g0);
          events(next, k, f + left, g1);
          double first = 2.0;
          for (int i = 0; i < ne; ++i) {
            const double a0 = ValueOf(g0[i]), a1 = ValueOf(g1[i]);
            if ((a0 < 0) == (a1 < 0) || a0 == 0.0) continue;
            const double at = a0 / (a0 - a1);
            if (at < first) first = at, e = i;
          }
        }
        if (e < 0) {
          x.swap(next);
          left = 0.0;
          break;
        }
        // The Illinois variant of regula falsi on values: the bracket [lo, hi] of fractions of what
        // remains, narrowed to 1e-12 (a probe past the switch mixes the two sides in its last RK4
        // stages; plain regula falsi would keep that stale end).
        double lo = 0.0, hi = 1.0, glo = ValueOf(g0[e]), ghi = ValueOf(g1[e]);
        T glo_jet = g0[e], ghi_jet = g1[e];
        int side = 0;
        for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
          const double c = std::clamp(lo + (hi - lo) * glo / (glo - ghi), lo + 1e-3 * (hi - lo), hi - 1e-3 * (hi - lo));
          stepper.Step(x, k, f, c * left, rest * T(c), probe);
          events(probe, k, f + c * left, gm);
          const double gc = ValueOf(gm[e]);
          if ((gc < 0) == (glo < 0)) {
            lo = c, glo = gc, glo_jet = gm[e];
            if (side == -1) ghi *= 0.5;
            side = -1;
          } else {
            hi = c, ghi = gc, ghi_jet = gm[e];
            if (side == 1) glo *= 0.5;
            side = 1;
          }
        }
        // The switching fraction in Jets by one Newton step from the near side, θ = lo − g(lo)/g'(lo)
        // (g' on values, from a second near-side probe): beyond the switch a probe mixes the two
        // sides in its last RK4 stages, so only the near side is smooth. The step goes to just before
        // the switch (every RK4 stage on its near side), a micro-step crosses it, and the rest of the
        // step is shortened by the Jet length of the first: that is the saltation of the
        // sensitivities, (f⁻ − f⁺)·∂t_switch/∂p.
        const double back = std::max(lo - 1e-6, 0.5 * lo);
        double slope = 0.0;
        if (back < lo) {
          stepper.Step(x, k, f, back * left, rest * T(back), probe);
          events(probe, k, f + back * left, gm);
          slope = (glo - ValueOf(gm[e])) / (lo - back);
        }
        if (!(std::abs(slope) > 0.0) || lo == 0.0) {
          slope = (ghi - glo) / (hi - lo);  // the switch at the very start: the bracket's secant
          glo_jet = g0[e];
        }
        const T theta = (T(lo) - glo_jet / T(slope)) * T(1.0 - 1e-9);
        const double theta_value = std::clamp(ValueOf(theta), 0.0, 1.0);
        stepper.Step(x, k, f, theta_value * left, rest * theta, next);
        x.swap(next);
        f += theta_value * left;
        left -= theta_value * left;
        rest = rest - rest * theta;
        // The micro-step across the switch: 2e-9 of the step, no event check.
        const double micro = std::min(left, 2e-9 * df);
        const T micro_length = T(h * micro / df);
        stepper.Step(x, k, f, micro, micro_length, next);
        x.swap(next);
        f += micro;
        left -= micro;
        rest = rest - micro_length;
      }
      if (left > 1e-12 * df) {  // more than 4 switches in one step: finish it without cutting
        stepper.Step(x, k, f, left, rest, next);
        x.swap(next);
      }
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(ValueOf(x[i]))) return false;
    }
  }
  return true;
}

// Where each entry of the packed vector z goes: a free model parameter, or a fitted initial state.
struct Layout {
  std::vector<int> free;                   // z index → model parameter
  std::vector<std::vector<int>> state;     // [record][state] → z index, or −1 (from the record)
  std::vector<double> values;              // every model parameter (the fixed ones' values)
  std::vector<std::string> names;          // of z
  std::vector<solvers::BoundedParameter> bounds;  // of z
};

struct RecordResiduals {
  const GreyBoxModel* model;
  const GreyBoxRecord* record;
  const Layout* layout;
  int record_index;
  std::vector<double> weights;  // per output, 0 = not in the cost
  int skip, substeps;

  template <typename T>
  bool operator()(const T* z, T* r) const {
    const Layout& l = *layout;
    std::vector<T> p(l.values.size());
    for (size_t i = 0; i < p.size(); ++i) p[i] = T(l.values[i]);
    for (size_t f = 0; f < l.free.size(); ++f) p[l.free[f]] = z[f];
    std::vector<T> x0(model->num_states());
    for (size_t i = 0; i < x0.size(); ++i) {
      const int slot = l.state[record_index][i];
      x0[i] = slot >= 0 ? z[slot] : T(record->initial_state[i]);
    }
    int index = 0;
    return Run(*model, p.data(), std::move(x0), *record, substeps, [&](int k, const T* y) {
      if (k < skip) return;
      for (size_t j = 0; j < weights.size(); ++j) {
        if (weights[j] > 0) r[index++] = T(weights[j]) * (T(record->outputs[j][k]) - y[j]);
      }
    });
  }
  int num_residuals() const {
    int outputs = 0;
    for (double w : weights) outputs += w > 0 ? 1 : 0;
    return outputs * (record->samples() - skip);
  }
};

// Residuals and their row-major Jacobian at p through the least-squares engine's own Jet passes.
bool JacobianOf(const solvers::ResidualModel& model, const std::vector<double>& p, int threads, double* residuals,
                double* jacobian) {
  const solvers::JetCostFunction cost(model, std::vector<double>(p.size(), 1.0), 1.0, threads);
  const double* blocks[] = {p.data()};
  double* jacobians[] = {jacobian};
  return cost.Evaluate(blocks, residuals, jacobians);
}

// The free run's outputs as the "residuals" of a model over the parameters.
struct FreeRun {
  const GreyBoxModel* model;
  const GreyBoxRecord* record;
  std::vector<double> x0;
  int substeps;
  template <typename T>
  bool operator()(const T* p, T* y) const {
    std::vector<T> x(x0.begin(), x0.end());
    const int no = model->num_outputs();
    return Run(*model, p, std::move(x), *record, substeps, [&](int k, const T* out) {
      for (int j = 0; j < no; ++j) y[static_cast<size_t>(j) * record->samples() + k] = out[j];
    });
  }
};

void Validate(const GreyBoxModel& m, const std::vector<GreyBoxRecord>& records, const GreyBoxFitSpec& s) {
  const std::string where = "grey-box model '" + m.signature().name + "'";
  if (static_cast<int>(s.parameters.size()) != m.num_parameters() || static_cast<int>(s.free.size()) != m.num_parameters()) {
    throw InputError(where + ": " + std::to_string(m.num_parameters()) + " parameters, the fit gives " +
                     std::to_string(s.parameters.size()));
  }
  solvers::ValidateBoundedParameters(s.parameters, where);
  if (static_cast<int>(s.output_weights.size()) != m.num_outputs()) {
    throw InputError(where + ": one output weight per output (" + std::to_string(m.num_outputs()) + ")");
  }
  if (s.substeps < 1 || s.skip < 0 || s.starts < 1 || s.max_iterations < 1 || s.threads < 1) {
    throw InputError(where + ": substeps, starts, max_iterations and threads must be >= 1 and skip >= 0");
  }
  if (records.empty()) throw InputError(where + ": no record to fit");
  for (const GreyBoxRecord& r : records) {
    const std::string rw = where + ", record '" + r.name + "'";
    if (!(r.sample_time > 0)) throw InputError(rw + ": the sample time must be > 0");
    if (static_cast<int>(r.inputs.size()) != m.num_inputs()) {
      throw InputError(rw + ": " + std::to_string(r.inputs.size()) + " inputs for the model's " +
                       std::to_string(m.num_inputs()));
    }
    if (static_cast<int>(r.outputs.size()) != m.num_outputs()) {
      throw InputError(rw + ": one measured series (or an empty one) per model output");
    }
    if (static_cast<int>(r.initial_state.size()) != m.num_states()) {
      throw InputError(rw + ": one initial state (or NaN: fitted) per model state");
    }
    if (r.samples() <= s.skip + 1) throw InputError(rw + ": fewer samples than skip + 2");
    for (const auto& series : r.inputs) {
      if (static_cast<int>(series.size()) != r.samples()) throw InputError(rw + ": inputs of different lengths");
      for (double v : series) {
        if (!std::isfinite(v)) throw InputError(rw + ": an input sample is not finite");
      }
    }
    for (const auto& series : r.outputs) {
      if (!series.empty() && static_cast<int>(series.size()) != r.samples()) {
        throw InputError(rw + ": an output series differs in length from the inputs");
      }
      for (double v : series) {
        if (!std::isfinite(v)) throw InputError(rw + ": an output sample is not finite");
      }
    }
    for (size_t i = 0; i < r.initial_state.size(); ++i) {
      if (std::isnan(r.initial_state[i]) && s.initial_state_bounds.size() != r.initial_state.size()) {
        throw InputError(rw + ": the initial state '" + m.signature().states[i].name +
                         "' is fitted, but the fit gives no bounds for it");
      }
    }
  }
}

double Std(const std::vector<GreyBoxRecord>& records, int j) {
  double sum = 0, sq = 0;
  int n = 0;
  for (const GreyBoxRecord& r : records) {
    for (double v : r.outputs[j]) sum += v, sq += v * v, ++n;
  }
  if (n < 2) return 0;
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sq / n - mean * mean));
}

// A random start in the bounds: log-uniform for positive finite bounds, uniform for other finite
// ones, the start ± its scale where a bound is open.
std::vector<double> RandomStart(const std::vector<solvers::BoundedParameter>& b, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> z;
  for (const solvers::BoundedParameter& p : b) {
    const bool finite = p.lower > -1e299 && p.upper < 1e299;
    double v;
    if (finite && p.lower > 0) {
      v = std::exp(std::log(p.lower) + unit(rng) * (std::log(p.upper) - std::log(p.lower)));
    } else if (finite) {
      v = p.lower + unit(rng) * (p.upper - p.lower);
    } else {
      v = std::clamp(p.initial + p.scale * (2.0 * unit(rng) - 1.0), p.lower, p.upper);
    }
    z.push_back(v);
  }
  return z;
}

}  // namespace

std::vector<std::vector<double>> SimulateGreyBox(const GreyBoxModel& model, const std::vector<double>& parameters,
                                                 const GreyBoxRecord& record, const std::vector<double>& x0,
                                                 int substeps) {
  if (static_cast<int>(parameters.size()) != model.num_parameters() || static_cast<int>(x0.size()) != model.num_states() ||
      static_cast<int>(record.inputs.size()) != model.num_inputs() || !(record.sample_time > 0) || substeps < 1) {
    throw InputError("grey-box model '" + model.signature().name + "': record '" + record.name +
                     "' does not fit the model (inputs, states, parameters, sample time or substeps)");
  }
  std::vector<std::vector<double>> out(model.num_outputs(), std::vector<double>(record.samples()));
  const bool ok = Run(model, parameters.data(), x0, record, substeps, [&](int k, const double* y) {
    for (size_t j = 0; j < out.size(); ++j) out[j][k] = y[j];
  });
  if (!ok) throw DivergenceError("grey-box model '" + model.signature().name + "' diverged on '" + record.name + "'", 0, "");
  return out;
}

MonteCarloIntervals GreyBoxMonteCarlo(const GreyBoxModel& model, const std::vector<GreyBoxRecord>& records,
                                      const GreyBoxFitSpec& spec, const GreyBoxFit& fit, int runs,
                                      std::uint64_t seed) {
  if (runs < 2) throw InputError("grey-box Monte Carlo: need at least 2 runs");
  MonteCarloIntervals mc;
  mc.names = fit.uncertainty.names;
  const double s = std::sqrt(fit.uncertainty.residual_variance);
  // The noise-free data: each record's free run at the fit.
  std::vector<GreyBoxRecord> clean = records;
  for (size_t r = 0; r < records.size(); ++r) {
    const auto y = SimulateGreyBox(model, fit.parameters, records[r], fit.initial_states[r], spec.substeps);
    for (size_t j = 0; j < y.size(); ++j) {
      if (!clean[r].outputs[j].empty()) clean[r].outputs[j] = y[j];
    }
  }
  // Refits from the fit's end point (its parameters and fitted states), one start each.
  GreyBoxFitSpec refit = spec;
  refit.starts = 1;
  refit.output_weights = fit.output_weights;
  for (size_t i = 0; i < refit.parameters.size(); ++i) refit.parameters[i].initial = fit.parameters[i];
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<std::vector<double>> draws(mc.names.size());
  for (int run = 0; run < runs; ++run) {
    std::vector<GreyBoxRecord> noisy = clean;
    for (auto& r : noisy) {
      for (size_t j = 0; j < r.outputs.size(); ++j) {
        if (fit.output_weights[j] <= 0) continue;
        for (double& v : r.outputs[j]) v += s / fit.output_weights[j] * gauss(rng);
      }
    }
    try {
      const GreyBoxFit f = FitGreyBox(model, noisy, refit);
      if (f.status == solvers::SolverStatus::kFailed) {
        ++mc.failed;
        continue;
      }
      for (size_t i = 0; i < draws.size() && i < f.uncertainty.values.size(); ++i) draws[i].push_back(f.uncertainty.values[i]);
    } catch (const InputError&) {
      ++mc.failed;
    }
  }
  mc.runs = runs;
  for (auto& d : draws) {
    std::sort(d.begin(), d.end());
    const size_t n = d.size();
    double mean = 0, var = 0;
    for (double v : d) mean += v / std::max<size_t>(n, 1);
    for (double v : d) var += (v - mean) * (v - mean) / std::max<size_t>(n - 1, 1);
    auto pct = [&](double q) -> double {
      if (n == 0) return NAN;
      const double at = q * (n - 1);
      const size_t i = static_cast<size_t>(at);
      return i + 1 < n ? d[i] + (at - i) * (d[i + 1] - d[i]) : d[n - 1];
    };
    mc.mean.push_back(n ? mean : NAN);
    mc.standard_deviation.push_back(n > 1 ? std::sqrt(var) : NAN);
    mc.lower95.push_back(pct(0.025));
    mc.upper95.push_back(pct(0.975));
  }
  return mc;
}

std::vector<std::vector<std::vector<double>>> GreyBoxSensitivities(const GreyBoxModel& model,
                                                                   const std::vector<double>& parameters,
                                                                   const GreyBoxRecord& record,
                                                                   const std::vector<double>& x0, int substeps) {
  SimulateGreyBox(model, parameters, record, x0, substeps);  // checks the sizes, throws on divergence
  const int np = model.num_parameters(), no = model.num_outputs(), n = record.samples();
  const solvers::ResidualModelOf<FreeRun> run(FreeRun{&model, &record, x0, substeps}, np, no * n);
  std::vector<double> y(static_cast<size_t>(no) * n), jacobian(y.size() * np);
  if (!JacobianOf(run, parameters, 1, y.data(), jacobian.data())) {
    throw DivergenceError("grey-box model '" + model.signature().name + "' diverged on '" + record.name + "'", 0, "");
  }
  std::vector<std::vector<std::vector<double>>> out(no, std::vector<std::vector<double>>(n, std::vector<double>(np)));
  for (int j = 0; j < no; ++j) {
    for (int k = 0; k < n; ++k) {
      const double* row = jacobian.data() + (static_cast<size_t>(j) * n + k) * np;
      out[j][k].assign(row, row + np);
    }
  }
  return out;
}

GreyBoxFit FitGreyBox(const GreyBoxModel& model, const std::vector<GreyBoxRecord>& records,
                      const GreyBoxFitSpec& spec) {
  Validate(model, records, spec);
  const auto start_time = std::chrono::steady_clock::now();
  const GreyBoxSignature& sig = model.signature();
  Layout layout;
  for (const auto& p : spec.parameters) layout.values.push_back(p.initial);
  for (int i = 0; i < model.num_parameters(); ++i) {
    if (!spec.free[i]) continue;
    layout.free.push_back(i);
    layout.names.push_back(sig.parameters[i].name);
    layout.bounds.push_back(spec.parameters[i]);
  }
  layout.state.resize(records.size());
  for (size_t r = 0; r < records.size(); ++r) {
    for (int i = 0; i < model.num_states(); ++i) {
      if (!std::isnan(records[r].initial_state[i])) {
        layout.state[r].push_back(-1);
        continue;
      }
      layout.state[r].push_back(static_cast<int>(layout.bounds.size()));
      solvers::BoundedParameter b = spec.initial_state_bounds[i];
      b.name = records[r].name + "." + sig.states[i].name + "(0)";
      layout.names.push_back(b.name);
      layout.bounds.push_back(b);
    }
  }
  if (layout.bounds.empty()) throw InputError("grey-box model '" + sig.name + "': nothing to fit (no free parameter)");

  GreyBoxFit fit;
  for (int j = 0; j < model.num_outputs(); ++j) {
    double w = spec.output_weights[j];
    bool measured = true;
    for (const GreyBoxRecord& r : records) measured = measured && !r.outputs[j].empty();
    if (std::isnan(w) || !measured) {
      w = 0;
    } else if (w <= 0) {
      const double sd = Std(records, j);
      if (!(sd > 0)) throw InputError("grey-box fit: the measured '" + sig.outputs[j].name + "' is constant: give its weight");
      w = 1.0 / sd;
    }
    fit.output_weights.push_back(w);
  }
  std::vector<std::unique_ptr<solvers::ResidualModelOf<RecordResiduals>>> blocks;
  solvers::LeastSquaresProblem problem;
  problem.parameter_sets.push_back({"grey-box", layout.bounds});
  const int nz = static_cast<int>(layout.bounds.size());
  for (size_t r = 0; r < records.size(); ++r) {
    RecordResiduals f{&model, &records[r], &layout, static_cast<int>(r), fit.output_weights, spec.skip, spec.substeps};
    const int m = f.num_residuals();
    if (m == 0) throw InputError("grey-box fit: record '" + records[r].name + "' measures none of the fitted outputs");
    blocks.push_back(std::make_unique<solvers::ResidualModelOf<RecordResiduals>>(f, nz, m));
    problem.blocks.push_back({records[r].name, blocks.back().get(), 0, 1.0});
  }
  solvers::LeastSquaresOptions lm;
  lm.max_iterations = spec.max_iterations;
  lm.threads = spec.threads;
  // Tight, as the OE fit's: a friction law's parameters lie along curved valleys (a static excess
  // against its decay), where LM's steps lower the cost slowly but surely.
  lm.function_tolerance = 1e-12;
  lm.parameter_tolerance = 1e-12;

  // Under mpirun a single start shares its records over the ranks (a solve inside a shared start
  // stays local: solvers/distributed.h).
  lm.distribute = true;

  // Every start's point is drawn first, in order, so that it does not depend on where it runs.
  std::mt19937_64 rng(spec.seed);
  std::vector<std::vector<double>> points;
  for (int s = 0; s < spec.starts; ++s) {
    std::vector<double> z0;
    for (const auto& b : layout.bounds) z0.push_back(b.initial);
    if (s > 0) {
      // Random model parameters; the fitted initial states start where the job starts them.
      const std::vector<double> random = RandomStart(layout.bounds, rng);
      for (size_t f = 0; f < layout.free.size(); ++f) z0[f] = random[f];
    }
    points.push_back(std::move(z0));
  }
  // One start: its result, or the reason it cannot be simulated (kept as text, so that a start
  // run on another rank reports it the same way). Start 0's InputError is the job's: thrown.
  struct StartOutcome {
    bool simulable = false;
    std::string error;
    solvers::LeastSquaresResult result;
  };
  auto run_start = [&](int s) {
    solvers::LeastSquaresProblem here = problem;  // its own start: starts may run side by side on the ranks
    for (size_t i = 0; i < points[s].size(); ++i) here.parameter_sets[0].parameters[i].initial = points[s][i];
    StartOutcome o;
    try {
      o.result = solvers::SolveLeastSquares(here, lm);
      o.simulable = true;
    } catch (const InputError& e) {
      if (s == 0) throw;  // the job's own start must simulate: at once, the other starts not run
      o.error = e.what();
    }
    return o;
  };
  std::vector<StartOutcome> outcomes;
  if (spec.starts == 1) {
    outcomes.push_back(run_start(0));
  } else {
    // Under mpirun the starts are shared over the ranks, one at a time on each (a start's solve
    // keeps every thread: starts side by side would evaluate one record's model on two threads).
    namespace dist = solvers::distributed;
    const std::vector<std::string> done = dist::ForEachItem(spec.starts, 1, [&](int s) {
      const StartOutcome o = run_start(s);
      dist::ByteWriter w;
      w.Put(o.simulable);
      w.Put(o.error);
      if (o.simulable) w.Put(dist::SerializeResult(o.result));
      return std::move(w.bytes());
    });
    for (const std::string& bytes : done) {
      dist::ByteReader in(bytes);
      StartOutcome o;
      o.simulable = in.Get<bool>();
      o.error = in.GetString();
      if (o.simulable) o.result = dist::DeserializeResult(in.GetString());
      outcomes.push_back(std::move(o));
    }
  }
  solvers::LeastSquaresResult best;
  bool have_best = false;
  for (int s = 0; s < spec.starts; ++s) {
    StartOutcome& o = outcomes[s];
    GreyBoxStart report;
    report.start.assign(points[s].begin(), points[s].begin() + layout.free.size());
    if (o.simulable) {
      report.final_cost = o.result.final_cost;
      report.status = ToString(o.result.status);
      // Strictly lower only: ties keep the earlier start.
      if (!have_best || o.result.final_cost < best.final_cost) best = std::move(o.result), have_best = true;
    } else {
      report.final_cost = NAN;
      report.status = "not simulable: " + o.error;
    }
    fit.starts.push_back(std::move(report));
  }
  static_cast<solvers::SolverOutcome&>(fit) = best;
  fit.initial_cost = best.initial_cost;
  const std::vector<double>& z = best.parameters[0];
  fit.parameters = layout.values;
  for (size_t f = 0; f < layout.free.size(); ++f) fit.parameters[layout.free[f]] = z[f];
  fit.initial_states.resize(records.size());
  for (size_t r = 0; r < records.size(); ++r) {
    for (int i = 0; i < model.num_states(); ++i) {
      const int slot = layout.state[r][i];
      fit.initial_states[r].push_back(slot >= 0 ? z[slot] : records[r].initial_state[i]);
    }
  }

  // The Jacobian at the optimum for the covariance: the engine's own Jet passes (JetCostFunction,
  // unit scales and weights), block by block, stacked row-major.
  std::vector<double> jacobian, residuals;
  for (const auto& block : blocks) {
    const int m = block->num_residuals();
    std::vector<double> r(m), rows(static_cast<size_t>(m) * nz);
    if (!JacobianOf(*block, z, spec.threads, r.data(), rows.data())) {
      // A failed fit (exit 1), not bad input: the job was read and the fit ran; its end point's
      // derivatives overflow (an expression such as k4^u^u^u).
      throw std::runtime_error("grey-box fit: the derivatives of '" + sig.name +
                               "' are not finite at the fit's end point, so its uncertainty cannot be estimated");
    }
    residuals.insert(residuals.end(), r.begin(), r.end());
    jacobian.insert(jacobian.end(), rows.begin(), rows.end());
  }
  fit.uncertainty = EstimateUncertainty(layout.names, z, jacobian, residuals);
  for (size_t i = 0; i < z.size(); ++i) {
    const solvers::BoundedParameter& b = layout.bounds[i];
    const double tol = 1e-9 * std::max(1.0, std::abs(z[i]));
    if (z[i] - b.lower <= tol || b.upper - z[i] <= tol) {
      fit.uncertainty.warnings.push_back("'" + layout.names[i] + "' ends on its " +
                                         (z[i] - b.lower <= tol ? "lower" : "upper") + " bound (" +
                                         FormatNumber(z[i], 6) + "): its interval is not a confidence interval");
    }
  }
  fit.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return fit;
}

}  // namespace derrick::identification
