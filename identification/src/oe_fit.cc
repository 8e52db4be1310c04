#include "derrick/identification/oe_fit.h"

#include "derrick/identification/initial_state.h"
#include "derrick/identification/validation.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <random>
#include <string>
#include <utility>

#include <Eigen/QR>

#include "derrick/identification/arx.h"
#include "derrick/identification/denominator.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/solvers/distributed.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

constexpr int kMaxOrder = 50;  // ValidateOeOrders' bound; sizes the stack buffer below
// Starts are pulled this far inside the unit circle, so the first evaluation passes the strict
// stability test of the residual.
constexpr double kStartRadius = 1.0 - 1e-9;

// ŷ = B/F·u from rest for one experiment.
std::vector<double> Simulate(const OeOrders& o, const std::vector<double>& theta, const std::vector<double>& u) {
  std::vector<double> y(u.size());
  SimulateOe<double, double>(o, theta.data(), u.data(), static_cast<int>(u.size()), y.data());
  return y;
}

// Σ (y − ŷ)² over the fitted samples, ŷ = B/F·u + offset from rest, or from `states` (one per
// experiment) when given.
double Cost(const OeModel& m, const std::vector<Experiment>& experiments, int skip,
            const std::vector<std::vector<double>>* states = nullptr) {
  const std::vector<double> theta = m.Parameters();
  double sum = 0.0;
  for (size_t e = 0; e < experiments.size(); ++e) {
    const Experiment& x = experiments[e];
    std::vector<double> yhat(x.u.size());
    const double* d = states && !(*states)[e].empty() ? (*states)[e].data() : nullptr;
    SimulateOe<double, double>(m.orders, theta.data(), x.u.data(), static_cast<int>(x.u.size()), yhat.data(), d);
    for (size_t t = static_cast<size_t>(skip); t < x.y.size(); ++t) {
      const double r = x.y[t] - yhat[t] - m.offset;
      sum += r * r;
    }
  }
  return sum;
}

// The least-squares B (and offset, with_offset) for a fixed F: ŷ = B·(u/F) + c because the
// operators commute from rest, so B is linear regression on the filtered input u_f = u/F (itself
// simulated from rest), with a column of ones for c.
void FitNumerator(OeModel& m, const std::vector<Experiment>& experiments, int skip, bool with_offset) {
  const OeOrders& o = m.orders;
  const OeOrders filter{1, o.nf, 0};
  std::vector<double> theta_f{1.0};
  theta_f.insert(theta_f.end(), m.f.begin(), m.f.end());
  int rows = 0;
  for (const Experiment& e : experiments) rows += static_cast<int>(e.u.size()) - skip;
  const int cols = o.nb + (with_offset ? 1 : 0);
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::VectorXd target(rows);
  int row = 0;
  for (const Experiment& e : experiments) {
    const std::vector<double> uf = Simulate(filter, theta_f, e.u);
    for (int t = skip; t < static_cast<int>(e.u.size()); ++t, ++row) {
      for (int j = 0; j < o.nb; ++j) {
        const int k = t - o.nk - j;
        if (k >= 0) phi(row, j) = uf[k];
      }
      if (with_offset) phi(row, o.nb) = 1.0;
      target(row) = e.y[t];
    }
  }
  Eigen::VectorXd s = phi.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    if (!(s(j) > 0.0)) s(j) = 1.0;
  }
  const Eigen::VectorXd x =
      Eigen::MatrixXd(phi * s.cwiseInverse().asDiagonal()).colPivHouseholderQr().solve(target).cwiseQuotient(s);
  m.b.assign(x.data(), x.data() + o.nb);
  if (with_offset) m.offset = x(o.nb);
}

// The records minus their pooled means: what the linear starts (ARX, IV) are fitted to when the
// model carries an offset, since their regressions have none.
std::vector<Experiment> Demeaned(const std::vector<Experiment>& experiments) {
  double su = 0.0, sy = 0.0, n = 0.0;
  for (const Experiment& e : experiments) {
    for (size_t t = 0; t < e.u.size(); ++t) su += e.u[t], sy += e.y[t], n += 1.0;
  }
  std::vector<Experiment> out = experiments;
  for (Experiment& e : out) {
    for (double& v : e.u) v -= su / n;
    for (double& v : e.y) v -= sy / n;
  }
  return out;
}

struct Start {
  std::string name;
  OeModel model;
  double cost = 0.0;
};

// Residual r_t = y(t) − ŷ(t) for t ≥ skip of one experiment, and `false` for an unstable F so
// that the optimiser rejects the step (stability is a discrete decision on the value of θ).
// θ = [b…, f…, offset (offset_index ≥ 0), each experiment's initial state…]; this experiment's
// state starts at state_index (−1: from rest).
struct SimulationError {
  OeOrders orders;
  const Experiment* experiment;
  int skip;
  int offset_index = -1, state_index = -1;

  template <typename T>
  bool operator()(const T* theta, T* r) const {
    double f[kMaxOrder];
    for (int i = 0; i < orders.nf; ++i) f[i] = ValueOf(theta[orders.nb + i]);
    if (!IsStableDenominator(f, orders.nf)) return false;
    const int n = static_cast<int>(experiment->u.size());
    std::vector<T> yhat(static_cast<size_t>(n));
    SimulateOe<T, double>(orders, theta, experiment->u.data(), n, yhat.data(),
                          state_index >= 0 ? theta + state_index : nullptr);
    const T offset = offset_index >= 0 ? theta[offset_index] : T(0.0);
    for (int t = skip; t < n; ++t) r[t - skip] = T(experiment->y[t]) - yhat[t] - offset;
    return true;
  }
};

// One start's refinement: LM's outcome (final_cost is V(θ) of `model`) and its end point.
struct Refined : solvers::SolverOutcome {
  OeModel model;
  std::vector<std::vector<double>> states;  ///< per experiment; empty without the estimate
};

double RmsOf(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

Refined Refine(const Start& start, const std::vector<Experiment>& experiments, const OeFitOptions& options) {
  const OeOrders& o = start.model.orders;
  std::vector<std::unique_ptr<solvers::ResidualModelOf<SimulationError>>> models;
  solvers::LeastSquaresProblem problem;
  solvers::ParameterSet set{"oe", {}};
  // Scale b by its largest magnitude in the start (the prototype's b are ~1e-6): the optimiser's
  // step tolerance is in scale units. f are O(1) by construction (monic F, poles within the circle).
  double b_scale = 0.0;
  for (double b : start.model.b) b_scale = std::max(b_scale, std::abs(b));
  if (!(b_scale > 0.0)) b_scale = 1.0;
  for (int j = 0; j < o.nb; ++j) {
    set.parameters.push_back({"b" + std::to_string(j + 1), start.model.b[j], -1e300, 1e300, b_scale});
  }
  for (int i = 0; i < o.nf; ++i) {
    set.parameters.push_back({"f" + std::to_string(i + 1), start.model.f[i], -1e300, 1e300, 1.0});
  }
  // Offset and states are in y's units: scaled by the records' RMS level.
  double y_scale = 0.0;
  for (const Experiment& e : experiments) y_scale = std::max(y_scale, RmsOf(e.y));
  if (!(y_scale > 0.0)) y_scale = 1.0;
  const int offset_index = options.estimate_offset ? static_cast<int>(set.parameters.size()) : -1;
  if (options.estimate_offset) set.parameters.push_back({"offset", start.model.offset, -1e300, 1e300, y_scale});
  const int nx = options.estimate_initial_state ? InitialStateSize(o) : 0;
  const int first_state = static_cast<int>(set.parameters.size());
  for (size_t e = 0; e < experiments.size(); ++e) {
    for (int i = 0; i < nx; ++i) {
      set.parameters.push_back({"x0_" + std::to_string(e) + "_" + std::to_string(i), 0.0, -1e300, 1e300, y_scale});
    }
  }
  const int num_parameters = static_cast<int>(set.parameters.size());
  problem.parameter_sets.push_back(std::move(set));
  for (size_t e = 0; e < experiments.size(); ++e) {
    const int n = static_cast<int>(experiments[e].u.size()) - options.init_samples;
    const int state_index = nx > 0 ? first_state + static_cast<int>(e) * nx : -1;
    models.push_back(std::make_unique<solvers::ResidualModelOf<SimulationError>>(
        SimulationError{o, &experiments[e], options.init_samples, offset_index, state_index}, num_parameters, n));
    problem.blocks.push_back({"experiment " + std::to_string(e), models.back().get(), 0, 1.0});
  }
  solvers::LeastSquaresOptions lm;
  lm.threads = options.threads;
  lm.max_iterations = options.max_iterations;
  lm.method = options.method;
  lm.optimality_tolerance = options.optimality_tolerance;
  // Tight: the poles of slow plants live in the 7th digit of f (see the header).
  lm.function_tolerance = 1e-12;
  lm.parameter_tolerance = 1e-12;
  lm.gradient_tolerance = 1e-14;
  lm.distribute = true;  // under mpirun, outside a shared start: the experiments over the ranks
  const solvers::LeastSquaresResult r = solvers::SolveLeastSquares(problem, lm);
  Refined out;
  out.model = start.model;
  const std::vector<double>& theta = r.parameters[0];
  out.model.b.assign(theta.begin(), theta.begin() + o.nb);
  out.model.f.assign(theta.begin() + o.nb, theta.begin() + o.num_parameters());
  if (offset_index >= 0) out.model.offset = theta[offset_index];
  out.states.resize(experiments.size());
  for (size_t e = 0; e < experiments.size() && nx > 0; ++e) {
    const auto begin = theta.begin() + first_state + static_cast<int>(e) * nx;
    out.states[e].assign(begin, begin + nx);
  }
  static_cast<solvers::SolverOutcome&>(out) = r;
  return out;
}

void ValidateOptions(const OeFitOptions& o, const OeOrders& orders, double sample_time) {
  const std::string where = "OE fit options";
  if (o.init_samples < 0) {
    throw InputError(where + ": init_samples must be >= 0, got " + std::to_string(o.init_samples));
  }
  if (o.max_iterations < 1) {
    throw InputError(where + ": max_iterations must be >= 1, got " + std::to_string(o.max_iterations));
  }
  if (o.starts < 1) throw InputError(where + ": starts must be >= 1, got " + std::to_string(o.starts));
  if (o.threads < 1) throw InputError(where + ": threads must be >= 1, got " + std::to_string(o.threads));
  if (o.initial_model) {
    const OeModel& m = *o.initial_model;
    if (m.orders.nb != orders.nb || m.orders.nf != orders.nf || m.orders.nk != orders.nk ||
        static_cast<int>(m.b.size()) != orders.nb || static_cast<int>(m.f.size()) != orders.nf) {
      throw InputError(where + ": initial_model has other orders than the fit");
    }
    if (m.sample_time != sample_time) throw InputError(where + ": initial_model has another sample time than the fit");
    for (double v : m.Parameters()) {
      if (!std::isfinite(v)) throw InputError(where + ": initial_model has a non-finite coefficient");
    }
  }
}

}  // namespace

namespace {

// F0 = Π (1 − p·q⁻¹) as [f0_1 … f0_n] (the leading 1 left out).
std::vector<double> KnownDenominator(const std::vector<double>& poles) {
  std::vector<double> f = {1.0};
  for (double p : poles) {
    std::vector<double> next(f.size() + 1, 0.0);
    for (size_t i = 0; i < f.size(); ++i) next[i] += f[i], next[i + 1] -= p * f[i];
    f = next;
  }
  return std::vector<double>(f.begin() + 1, f.end());
}

// The fit with known poles (OeFitOptions::known_poles): B/F̃ on the input filtered by 1/F0.
OeFitResult FitWithKnownPoles(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time,
                              const OeFitOptions& options) {
  const int n0 = static_cast<int>(options.known_poles.size());
  for (double p : options.known_poles) {
    if (!std::isfinite(p)) throw InputError("OE fit: known_poles must be finite");
  }
  if (n0 > orders.nf) {
    throw InputError("OE fit: " + std::to_string(n0) + " known poles for nf = " + std::to_string(orders.nf) +
                     " (the known poles are counted in nf)");
  }
  const std::vector<double> f0 = KnownDenominator(options.known_poles);
  const OeOrders reduced{orders.nb, orders.nf - n0, orders.nk};
  OeFitOptions o = options;
  o.known_poles.clear();
  o.initial_model.reset();  // its denominator would include the known poles
  // v = (u − u0)/F0 from rest: v(t) = u(t) − u0 − Σ f0_i·v(t − i), then the reduced fit B/F̃ on v.
  const auto fit_at = [&](double u0) {
    std::vector<Experiment> filtered = experiments;
    for (Experiment& e : filtered) {
      for (double& v : e.u) v -= u0;
      for (size_t t = 0; t < e.u.size(); ++t) {
        for (int i = 1; i <= n0 && static_cast<int>(t) >= i; ++i) e.u[t] -= f0[i - 1] * e.u[t - i];
      }
    }
    return FitOe(reduced, filtered, sample_time, o);
  };
  // A pole at z = 1 integrates any offset of the input: a record detrended by its own mean keeps a
  // small constant (for a hoist, the mean acceleration over the record), which the integrator turns
  // into a drift that no output offset absorbs. So with a known pole at 1 the input offset u0 is
  // estimated too, by a golden-section search on the reduced fit's cost over ±10 % of the input's
  // range (for fixed u0 the fit is an ordinary OE fit). Other known poles leave u0 = 0.
  const bool integrates = std::any_of(options.known_poles.begin(), options.known_poles.end(),
                                      [](double p) { return std::abs(p - 1.0) < 1e-12; });
  double u0 = 0.0;
  if (integrates) {
    double range = 0.0;
    for (const Experiment& e : experiments) {
      for (double v : e.u) range = std::max(range, std::abs(v));
    }
    double lo = -0.1 * range, hi = 0.1 * range;
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    double fa = fit_at(a).final_cost, fb = fit_at(b).final_cost;
    for (int k = 0; k < 40 && hi - lo > 1e-9 * range; ++k) {
      if (fa < fb) {
        hi = b, b = a, fb = fa, a = hi - golden * (hi - lo), fa = fit_at(a).final_cost;
      } else {
        lo = a, a = b, fa = fb, b = lo + golden * (hi - lo), fb = fit_at(b).final_cost;
      }
    }
    u0 = fa < fb ? a : b;
  }
  OeFitResult r = fit_at(u0);
  // The whole model: F = F0·F̃.
  std::vector<double> full = {1.0};
  {
    std::vector<double> a = {1.0}, b = {1.0};
    a.insert(a.end(), f0.begin(), f0.end());
    b.insert(b.end(), r.model.f.begin(), r.model.f.end());
    full.assign(a.size() + b.size() - 1, 0.0);
    for (size_t i = 0; i < a.size(); ++i) {
      for (size_t j = 0; j < b.size(); ++j) full[i + j] += a[i] * b[j];
    }
  }
  OeModel m = r.model;
  m.orders = orders;
  m.f.assign(full.begin() + 1, full.end());
  m.input_offset = u0;
  r.model = m;
  // The reduced fit's injections belong to B/F̃ on the filtered input; the whole model's states come
  // from each record's window, the model fixed, and the cost follows from them.
  if (options.estimate_initial_state) {
    double cost = 0.0;
    for (size_t e = 0; e < experiments.size(); ++e) {
      r.initial_states[e] = EstimateInitialState(m, experiments[e].u, experiments[e].y, options.init_samples);
      const std::vector<double> y = SimulateModel(m, experiments[e].u, r.initial_states[e]);
      for (size_t t = options.init_samples; t < y.size(); ++t) cost += (experiments[e].y[t] - y[t]) * (experiments[e].y[t] - y[t]);
    }
    r.final_cost = cost;
    r.termination += "; initial states estimated on each record's first init_samples samples for the whole model";
  }
  return r;
}

}  // namespace

OeFitResult FitOe(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time,
                  const OeFitOptions& options) {
  if (!options.known_poles.empty()) {
    ValidateOeOrders(orders, "OE fit");
    return FitWithKnownPoles(orders, experiments, sample_time, options);
  }
  ValidateOeOrders(orders, "OE fit");
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    throw InputError("OE fit: sample time " + std::to_string(sample_time) + " s, expected a positive time");
  }
  ValidateOptions(options, orders, sample_time);
  const int first_row = std::max(orders.nf, orders.nk + orders.nb - 1);
  ValidateExperiments(experiments, std::max(first_row, options.init_samples) + 1, "OE fit");
  const int skip = options.init_samples;

  // The starts, each stabilised and with B (and the offset) refitted to its (possibly moved) F.
  const bool offset = options.estimate_offset;
  const auto make_start = [&](std::string name, OeModel m) {
    const std::vector<double> f = StabilizeDenominator(m.f, kStartRadius, kStartRadius);
    if (f != m.f || offset) {
      m.f = f;
      FitNumerator(m, experiments, skip, offset);
    }
    Start s{std::move(name), std::move(m), 0.0};
    s.cost = Cost(s.model, experiments, skip);
    return s;
  };
  const std::vector<Experiment> start_data = offset ? Demeaned(experiments) : experiments;
  std::vector<Start> linear;
  linear.push_back(make_start("arx", FitArx(orders, start_data, sample_time)));
  try {
    linear.push_back(make_start("iv", FitInstrumentalVariables(orders, start_data, sample_time)));
  } catch (const InputError&) {
    // ζᵀφ singular while the ARX regression is not: the IV start is missing, ARX remains.
  }
  std::stable_sort(linear.begin(), linear.end(), [](const Start& a, const Start& b) { return a.cost < b.cost; });
  std::vector<Start> starts;
  if (options.initial_model) starts.push_back(make_start("initial", *options.initial_model));
  starts.insert(starts.end(), linear.begin(), linear.end());
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> xi(-1.0, 1.0);
  for (int k = 1; static_cast<int>(starts.size()) < options.starts; ++k) {
    OeModel m = linear.front().model;
    m.f = MovePoles(m.f, [&](std::complex<double> p) {
      const double a = 1.0 + 0.3 * xi(rng), phase = 1.0 + 0.3 * xi(rng);
      if (std::abs(p.imag()) <= 1e-12 * std::max(1.0, std::abs(p))) {
        return std::complex<double>(std::copysign(std::pow(std::abs(p.real()), a), p.real()), 0.0);
      }
      return std::polar(std::pow(std::abs(p), a), std::arg(p) * phase);
    });
    FitNumerator(m, experiments, skip, offset);
    starts.push_back(make_start("perturbed " + std::to_string(k), std::move(m)));
  }
  starts.resize(static_cast<size_t>(options.starts) < starts.size() ? static_cast<size_t>(options.starts)
                                                                    : starts.size());

  OeFitResult best;
  bool have = false;
  std::string failures;
  // Each start's refinement, one after the other, or under mpirun shared over the ranks (each
  // start wherever it runs as here; every rank gets every start's outcome). A single start shares
  // its experiments instead.
  namespace dist = solvers::distributed;
  const auto refine = [&](int i) {
    const Start& s = starts[i];
    dist::ByteWriter w;
    Refined r;
    try {
      r = Refine(s, experiments, options);
    } catch (const InputError& e) {
      w.Put(false);
      w.Put(std::string(e.what()));
      return std::move(w.bytes());
    }
    if (!IsStableDenominator(r.model.f)) {
      // Only reachable on the boundary (the residual rejects unstable steps): reflect, refit B.
      r.model.f = ReflectUnstablePoles(r.model.f);
      FitNumerator(r.model, experiments, skip, offset);
      r.states.assign(experiments.size(), {});
      r.final_cost = Cost(r.model, experiments, skip);
      r.termination += "; unstable poles reflected after the fit and B refitted (from rest)";
    }
    w.Put(true);
    dist::PutSolverOutcome(w, r);
    w.Put(r.model.b);
    w.Put(r.model.f);
    w.Put(r.model.offset);
    w.Put(r.model.input_offset);
    w.Put(static_cast<std::uint64_t>(r.states.size()));
    for (const std::vector<double>& x : r.states) w.Put(x);
    return std::move(w.bytes());
  };
  const std::vector<std::string> refined =
      starts.size() == 1 ? std::vector<std::string>{refine(0)} : dist::ForEachItem(static_cast<int>(starts.size()), 1, refine);
  for (size_t i = 0; i < starts.size(); ++i) {
    const Start& s = starts[i];
    OeFitStart record;
    record.name = s.name;
    record.initial_cost = s.cost;
    dist::ByteReader in(refined[i]);
    if (!in.Get<bool>()) {
      const std::string what = in.GetString();
      failures += "; start '" + s.name + "' could not be refined: " + what;
      record.status = solvers::SolverStatus::kFailed;
      record.final_cost = s.cost;
      record.termination = what;
      best.starts.push_back(std::move(record));
      continue;
    }
    Refined r;
    dist::GetSolverOutcome(in, r);
    r.model = s.model;  // orders and sample time; the fitted values below
    r.model.b = in.GetDoubles();
    r.model.f = in.GetDoubles();
    r.model.offset = in.Get<double>();
    r.model.input_offset = in.Get<double>();
    r.states.resize(in.Get<std::uint64_t>());
    for (std::vector<double>& x : r.states) x = in.GetDoubles();
    static_cast<solvers::SolverOutcome&>(record) = r;
    best.starts.push_back(record);
    if (!have || r.final_cost < best.final_cost) {
      have = true;
      static_cast<solvers::SolverOutcome&>(best) = r;
      best.model = r.model;
      best.start = s.name;
      best.initial_states = r.states;
    }
  }
  if (!have) {
    // Every refinement failed: the best start is the answer, and the message says why.
    best.model = starts.front().model;
    best.final_cost = starts.front().cost;
    best.start = starts.front().name;
    best.status = solvers::SolverStatus::kFailed;
    best.termination = "no start could be refined" + failures;
    best.initial_states.assign(experiments.size(), {});
  } else {
    best.termination += failures;
  }
  best.stable = IsStableDenominator(best.model.f);
  return best;
}

}  // namespace derrick::identification
