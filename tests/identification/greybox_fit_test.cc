#include "derrick/identification/greybox_fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/limit_cycle.h"
#include "derrick/identification/torsional_rig_model.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::identification {
namespace {

// A linear torsional oscillator driven by its top speed (the rig model without dry friction, with a
// unit inertia): θ̇ = ω_top − ω, ω̇ = k·θ + c·(ω_top − ω) − b·ω. Smooth, so the linearised
// covariance is the estimates' true spread, which the Monte Carlo test checks.
struct Oscillator {
  GreyBoxSignature signature() const {
    GreyBoxSignature s;
    s.name = "oscillator";
    s.states = {{"twist", "rad", ""}, {"speed", "rad/s", ""}};
    s.inputs = {{"top_speed", "rad/s", ""}};
    s.parameters = {{"k", "1/s2", ""}, {"c", "1/s", ""}, {"b", "1/s", ""}};
    s.outputs = {{"speed", "rad/s", ""}};
    return s;
  }
  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    xdot[0] = T(u[0]) - x[1];
    xdot[1] = p[0] * x[0] + p[1] * (T(u[0]) - x[1]) - p[2] * x[1];
  }
  template <typename T>
  void Outputs(const T* x, const double*, const T*, T* y) const {
    y[0] = x[1];
  }
};

GreyBoxRecord Excited(int n, double dt, double level) {
  GreyBoxRecord r;
  r.name = "multisine";
  r.sample_time = dt;
  r.inputs.assign(1, std::vector<double>(n));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    r.inputs[0][k] = level + std::sin(2.1 * t) + 0.5 * std::sin(5.3 * t + 1.0) + 0.3 * std::sin(11.7 * t + 2.0);
  }
  r.outputs.assign(1, {});
  r.initial_state = {0.0, level};
  return r;
}

GreyBoxFitSpec OscillatorSpec() {
  GreyBoxFitSpec s;
  s.parameters = {{"k", 30.0, 1.0, 200.0, 30.0}, {"c", 2.0, 0.0, 50.0, 2.0}, {"b", 0.5, 0.0, 10.0, 0.5}};
  s.free = {true, true, true};
  s.output_weights = {1.0};
  s.substeps = 2;
  return s;
}

TEST_CASE("grey-box: a smooth model's parameters are recovered within the predicted standard deviations (Monte Carlo)") {
  const Oscillator model;
  const GreyBoxModelOf<Oscillator> m(model);
  const std::vector<double> truth = {40.0, 3.0, 0.8};
  GreyBoxRecord clean = Excited(800, 0.01, 1.0);
  clean.outputs[0] = SimulateGreyBox(m, truth, clean, clean.initial_state, 2)[0];
  const double sigma = 0.02;
  const int runs = 40;
  std::vector<std::vector<double>> estimates(3);
  std::vector<double> predicted(3, 0.0);
  int covered = 0;
  for (int run = 0; run < runs; ++run) {
    std::mt19937_64 rng(100 + run);
    std::normal_distribution<double> noise(0.0, sigma);
    GreyBoxRecord r = clean;
    for (double& y : r.outputs[0]) y += noise(rng);
    const GreyBoxFit fit = FitGreyBox(m, {r}, OscillatorSpec());
    REQUIRE(fit.converged());
    for (int i = 0; i < 3; ++i) {
      estimates[i].push_back(fit.parameters[i]);
      predicted[i] += fit.uncertainty.standard_deviations[i] / runs;
      covered += std::abs(fit.parameters[i] - truth[i]) <= 1.96 * fit.uncertainty.standard_deviations[i] ? 1 : 0;
    }
    // With the true noise as the weight, the residual variance estimates 1.
    CHECK(fit.uncertainty.residual_variance == Approx(sigma * sigma).epsilon(0.2));
  }
  for (int i = 0; i < 3; ++i) {
    double mean = 0, var = 0;
    for (double e : estimates[i]) mean += e / runs;
    for (double e : estimates[i]) var += (e - mean) * (e - mean) / (runs - 1);
    const double spread = std::sqrt(var);
    INFO("parameter " << i << ": mean " << mean << ", spread " << spread << ", predicted " << predicted[i]);
    CHECK(std::abs(mean - truth[i]) < 3.0 * spread / std::sqrt(runs) + 1e-9);  // unbiased
    CHECK(spread / predicted[i] > 0.6);                                         // the predicted σ is the spread
    CHECK(spread / predicted[i] < 1.6);
  }
  // About 95 % of the 95 % intervals hold the truth (120 intervals).
  CHECK(covered >= 0.85 * 3 * runs);
}

TEST_CASE("grey-box: Monte Carlo intervals of a smooth model agree with the linearised ones") {
  const GreyBoxModelOf<Oscillator> m(Oscillator{});
  GreyBoxRecord r = Excited(800, 0.01, 1.0);
  r.outputs[0] = SimulateGreyBox(m, {40.0, 3.0, 0.8}, r, r.initial_state, 2)[0];
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (double& y : r.outputs[0]) y += noise(rng);
  const GreyBoxFit fit = FitGreyBox(m, {r}, OscillatorSpec());
  const MonteCarloIntervals mc = GreyBoxMonteCarlo(m, {r}, OscillatorSpec(), fit, 40, 11);
  CHECK(mc.runs == 40);
  CHECK(mc.failed == 0);
  REQUIRE(mc.names == fit.uncertainty.names);
  for (size_t i = 0; i < 3; ++i) {
    INFO("parameter " << i);
    const double linear = fit.uncertainty.standard_deviations[i];
    CHECK(mc.standard_deviation[i] / linear > 0.6);
    CHECK(mc.standard_deviation[i] / linear < 1.6);
    CHECK(mc.lower95[i] < fit.parameters[i]);
    CHECK(mc.upper95[i] > fit.parameters[i]);
    CHECK(std::abs(mc.mean[i] - fit.parameters[i]) < 2.0 * linear);
  }
}

TEST_CASE("grey-box: sensitivities by Jets through the simulation equal central differences") {
  // The rig model in slip (the top at 12 rad/s keeps the bit off the stick band): smooth there.
  // One element, and three (the string's inertia on two inner nodes).
  for (int elements : {1, 3}) {
    const auto model = MakeTorsionalRigModel(BitLaw::kStribeck, BitLawScaling::kConstant, StickModel::kSwitch, elements);
    GreyBoxRecord r;
    r.name = "slip";
    r.sample_time = 1e-3;
    const int n = 400;
    r.inputs.assign(2, std::vector<double>(n, 500.0));
    for (int k = 0; k < n; ++k) r.inputs[0][k] = 12.0 + 0.5 * std::sin(30.0 * k * 1e-3);
    r.outputs.assign(2, {});
    // Near its equilibrium (k·θ = the sliding friction at 12 rad/s, θ shared by the sections) and
    // well damped (ζ ≈ 0.4).
    r.initial_state.clear();
    for (int i = 0; i < elements; ++i) r.initial_state.push_back(0.9 / elements);
    for (int i = 1; i < elements; ++i) r.initial_state.push_back(12.0);
    r.initial_state.push_back(12.0);
    // inertia, stiffness, damping, stick_band, static_excess, coulomb, stribeck_speed, viscous
    std::vector<double> p = {3e-3, 1.2, 0.05, 0.05, 1.5, 1.0, 5.0, 2e-3};
    if (elements > 1) p.push_back(2e-3);  // string_inertia
    const auto s = GreyBoxSensitivities(*model, p, r, r.initial_state, 2);
    for (size_t i = 0; i < p.size(); ++i) {
      if (i == 3) continue;  // the stick band: a switch, no derivative
      const double h = 1e-6 * std::max(1.0, std::abs(p[i]));
      std::vector<double> up = p, down = p;
      up[i] += h;
      down[i] -= h;
      const auto yu = SimulateGreyBox(*model, up, r, r.initial_state, 2);
      const auto yd = SimulateGreyBox(*model, down, r, r.initial_state, 2);
      for (int j = 0; j < 2; ++j) {
        double worst = 0, scale = 0;
        for (int k = 0; k < n; ++k) {
          const double fd = (yu[j][k] - yd[j][k]) / (2 * h);
          worst = std::max(worst, std::abs(fd - s[j][k][i]));
          scale = std::max(scale, std::abs(fd));
        }
        INFO(elements << " elements, parameter " << i << ", output " << j);
        CHECK(worst <= 1e-5 * std::max(scale, 1e-6));
      }
    }
  }
}

// The rig model's limit cycle, simulated from known parameters: 4 s of stick-slip on a top speed
// of 6 rad/s, cut into windows (the job's split), each from its measured bit speed and its own
// fitted twist.
std::vector<GreyBoxRecord> StickSlipWindows(const GreyBoxModel& model, const std::vector<double>& truth,
                                            int windows_count) {
  GreyBoxRecord r;
  r.name = "synthetic";
  r.sample_time = 1e-3;
  const int n = 4000;
  r.inputs.assign(2, std::vector<double>(n, 500.0));
  for (int k = 0; k < n; ++k) r.inputs[0][k] = 6.0 + 0.3 * std::sin(9.0 * k * 1e-3);
  r.initial_state = {2.0, 6.0};
  r.outputs = SimulateGreyBox(model, truth, r, r.initial_state, 2);
  const LimitCycleStats cycle = MeasureLimitCycle(r.outputs[0], r.sample_time, 0.1);
  REQUIRE(cycle.cycles >= 3);  // it stick-slips
  REQUIRE(cycle.stick_fraction > 0.02);
  std::vector<GreyBoxRecord> windows;
  for (int w = 0; w < windows_count; ++w) {
    GreyBoxRecord piece;
    piece.name = "w" + std::to_string(w);
    piece.sample_time = r.sample_time;
    const int len = n / windows_count;
    for (const auto& in : r.inputs) piece.inputs.emplace_back(in.begin() + len * w, in.begin() + len * (w + 1));
    for (const auto& out : r.outputs) piece.outputs.emplace_back(out.begin() + len * w, out.begin() + len * (w + 1));
    piece.initial_state = {NAN, piece.outputs[0][0]};
    windows.push_back(std::move(piece));
  }
  return windows;
}

GreyBoxFitSpec RigSpec(double band) {
  GreyBoxFitSpec spec;
  spec.parameters = {{"inertia", 3.06e-3, 1e-4, 1e-1, 1e-3}, {"stiffness", 0.98, 0.1, 10.0, 1.0},
                     {"damping", 1e-3, 0.0, 0.1, 1e-3},      {"stick_band", band},
                     {"static_excess", 1.47, 0.0, 5.0, 1.0}, {"coulomb", 1.02, 0.0, 5.0, 1.0},
                     {"decay", 0.294, 0.0, 5.0, 0.1},        {"viscous", 1e-3, 0.0, 0.1, 1e-3}};
  spec.free = {true, true, false, false, true, true, true, false};
  spec.output_weights = {0.0, 0.0};  // from the data
  spec.initial_state_bounds = {{"twist", 1.98, -10.0, 10.0, 1.0}, {"bit_speed", 0.0}};
  spec.substeps = 2;
  spec.max_iterations = 200;
  return spec;
}

TEST_CASE("grey-box: a regularised (smooth) bit law is recovered exactly from its own stick-slip limit cycle") {
  const auto model = MakeTorsionalRigModel(BitLaw::kKarnopp, BitLawScaling::kConstant, StickModel::kSmooth);
  // inertia, stiffness, damping, stick_band (ε), static_excess, coulomb, decay, viscous
  const std::vector<double> truth = {3e-3, 1.0, 1e-3, 0.5, 1.5, 1.0, 0.3, 1e-3};
  // The first 2 s as one record: its initial twist (2 rad) is fitted from 1.98, the parameters from
  // 2 % off. (From 10 % off this cost has other minima: the job's multi-start is for them.)
  std::vector<GreyBoxRecord> windows = StickSlipWindows(*model, truth, 2);
  windows.resize(1);
  const GreyBoxFit fit = FitGreyBox(*model, windows, RigSpec(0.5));
  INFO(fit.OneLine());
  for (int i : {0, 1, 4, 5, 6}) {
    INFO("parameter " << i);
    CHECK(fit.parameters[i] == Approx(truth[i]).epsilon(1e-4));
  }
  CHECK(fit.initial_states[0][0] == Approx(2.0).epsilon(1e-4));
}

TEST_CASE("grey-box: the rig model's parameters are recovered from its noisy limit cycle within 3 predicted sigmas") {
  const auto model = MakeTorsionalRigModel(BitLaw::kKarnopp, BitLawScaling::kConstant, StickModel::kSmooth);
  const std::vector<double> truth = {3e-3, 1.0, 1e-3, 0.5, 1.5, 1.0, 0.3, 1e-3};
  std::vector<GreyBoxRecord> windows = StickSlipWindows(*model, truth, 2);
  windows.resize(1);
  // Sensor noise: 0.05 rad/s on the bit speed, 0.02 N.m on the torque on bit, weighted as such.
  std::mt19937_64 rng(21);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (double& v : windows[0].outputs[0]) v += 0.05 * gauss(rng);
  for (double& v : windows[0].outputs[1]) v += 0.02 * gauss(rng);
  GreyBoxFitSpec spec = RigSpec(0.5);
  spec.output_weights = {1.0 / 0.05, 1.0 / 0.02};
  const GreyBoxFit fit = FitGreyBox(*model, windows, spec);
  INFO(fit.OneLine());
  const auto& u = fit.uncertainty;
  const std::vector<int> free = {0, 1, 4, 5, 6};
  for (size_t k = 0; k < free.size(); ++k) {
    INFO(u.names[k] << ": " << fit.parameters[free[k]] << " +- " << u.standard_deviations[k] << " for " << truth[free[k]]);
    CHECK(std::abs(fit.parameters[free[k]] - truth[free[k]]) <= 3.0 * u.standard_deviations[k]);
  }
  CHECK(u.residual_variance == Approx(1.0).epsilon(0.2));  // the weights were the true noise levels
}

TEST_CASE("grey-box: with Karnopp's switch the fit lowers the cost but its Jacobian misses the event times") {
  // A documented limit (docs/identification.md): Jets differentiate each branch, not the times at
  // which the bit enters or leaves the stick band, so LM stalls near, not at, the truth.
  const auto model = MakeTorsionalRigModel(BitLaw::kKarnopp, BitLawScaling::kConstant, StickModel::kSwitch);
  const std::vector<double> truth = {3e-3, 1.0, 1e-3, 0.05, 1.5, 1.0, 0.3, 1e-3};
  std::vector<GreyBoxRecord> windows = StickSlipWindows(*model, truth, 2);
  windows.resize(1);
  const GreyBoxFit fit = FitGreyBox(*model, windows, RigSpec(0.05));
  INFO(fit.OneLine());
  // From the same 2 % start as the smooth law's test, the switch's fit lowers the cost (140 to 88
  // measured) and stalls there, its parameters near the truth but not on it.
  CHECK(fit.final_cost < fit.initial_cost);
  CHECK_FALSE(fit.converged());
  // Near: no parameter ends further than twice the start's 2 %. Not on it: the smooth law's fit
  // above recovers every one to 1e-4; here the largest error stays above 1e-3.
  double largest = 0.0;
  for (int i : {0, 1, 4, 5, 6}) {
    INFO("parameter " << i << ": " << fit.parameters[i] << " for " << truth[i]);
    const double error = std::abs(fit.parameters[i] / truth[i] - 1.0);
    CHECK(error < 2.0 * 0.02);
    largest = std::max(largest, error);
  }
  CHECK(largest > 1e-3);
}

// k and gain enter only as their product: unidentifiable apart.
struct Product {
  GreyBoxSignature signature() const {
    GreyBoxSignature s = Oscillator{}.signature();
    s.parameters = {{"k", "1/s2", ""}, {"gain", "1", ""}};
    return s;
  }
  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    xdot[0] = T(u[0]) - x[1];
    xdot[1] = p[0] * p[1] * x[0] + T(3.0) * (T(u[0]) - x[1]);
  }
  template <typename T>
  void Outputs(const T* x, const double*, const T*, T* y) const {
    y[0] = x[1];
  }
};

TEST_CASE("grey-box: an unidentifiable parameter pair is flagged at the optimum") {
  const GreyBoxModelOf<Product> m(Product{});
  GreyBoxRecord r = Excited(400, 0.01, 1.0);
  r.outputs[0] = SimulateGreyBox(m, {20.0, 2.0}, r, r.initial_state, 2)[0];
  for (size_t k = 0; k < r.outputs[0].size(); ++k) r.outputs[0][k] += 0.01 * std::sin(17.0 * k);
  GreyBoxFitSpec spec;
  spec.parameters = {{"k", 25.0, 1.0, 100.0, 10.0}, {"gain", 1.5, 0.1, 10.0, 1.0}};
  spec.free = {true, true};
  spec.output_weights = {1.0};
  spec.substeps = 2;
  const GreyBoxFit fit = FitGreyBox(m, {r}, spec);
  CHECK(fit.parameters[0] * fit.parameters[1] == Approx(40.0).epsilon(1e-3));
  CHECK(fit.uncertainty.rank == 1);
  bool flagged = false;
  for (const std::string& w : fit.uncertainty.warnings) flagged = flagged || w.find("rank-deficient") != std::string::npos;
  CHECK(flagged);
}

// ẋ = a below 1, b above it: x(T) = 1 + b·(T − 1/a) once past the switch, so ∂x/∂a = b/a² carries
// the switching time's dependence on a (1/a), which a Jet through a fixed step does not see.
struct Switching {
  GreyBoxSignature signature() const {
    GreyBoxSignature s;
    s.name = "switching";
    s.states = {{"x", "", ""}};
    s.inputs = {{"u", "", ""}};
    s.parameters = {{"a", "", ""}, {"b", "", ""}};
    s.outputs = {{"x", "", ""}};
    return s;
  }
  int num_events() const { return 1; }
  template <typename T>
  void Events(const T* x, const double*, const T*, T* g) const {
    g[0] = x[0] - T(1.0);
  }
  template <typename T>
  void Derivatives(const T* x, const double*, const T* p, T* xdot) const {
    xdot[0] = ValueOf(x[0]) < 1.0 ? p[0] : p[1];
  }
  template <typename T>
  void Outputs(const T* x, const double*, const T*, T* y) const {
    y[0] = x[0];
  }
};

TEST_CASE("grey-box: a step cut at a model's event carries the switching time's derivative") {
  const GreyBoxModelOf<Switching> m(Switching{});
  GreyBoxRecord r;
  r.name = "ramp";
  r.sample_time = 0.3;  // the switch at t = 1/a = 0.8 falls inside a step
  r.inputs.assign(1, std::vector<double>(8, 0.0));
  r.outputs.assign(1, {});
  r.initial_state = {0.0};
  const double a = 1.25, b = 3.0;
  const auto y = SimulateGreyBox(m, {a, b}, r, r.initial_state, 1);
  const auto s = GreyBoxSensitivities(m, {a, b}, r, r.initial_state, 1);
  const int k = 7;  // t = 2.1
  const double t = k * r.sample_time;
  CHECK(y[0][k] == Approx(1.0 + b * (t - 1.0 / a)).epsilon(1e-8));
  CHECK(s[0][k][0] == Approx(b / (a * a)).epsilon(1e-6));
  CHECK(s[0][k][1] == Approx(t - 1.0 / a).epsilon(1e-6));
}

TEST_CASE("grey-box: records that do not fit the model are bad input") {
  const GreyBoxModelOf<Oscillator> m(Oscillator{});
  GreyBoxRecord r = Excited(100, 0.01, 1.0);
  r.outputs[0] = std::vector<double>(100, 1.0);
  GreyBoxFitSpec spec = OscillatorSpec();
  GreyBoxRecord wrong = r;
  wrong.inputs.push_back(wrong.inputs[0]);
  CHECK_THROWS_AS(FitGreyBox(m, {wrong}, spec), InputError);
  wrong = r;
  wrong.outputs[0][3] = NAN;
  CHECK_THROWS_AS(FitGreyBox(m, {wrong}, spec), InputError);
  wrong = r;
  wrong.initial_state[0] = NAN;  // fitted, but no bounds given
  CHECK_THROWS_AS(FitGreyBox(m, {wrong}, spec), InputError);
  GreyBoxFitSpec bad = spec;
  bad.parameters[0].lower = 500.0;
  CHECK_THROWS_AS(FitGreyBox(m, {r}, bad), InputError);
}

TEST_CASE("limit-cycle statistics of a known square-ish wave") {
  // 10 rad/s for 0.3 s, stuck for 0.1 s: period 0.4 s, stick fraction 0.25, peak 10 rad/s.
  std::vector<double> w;
  for (int c = 0; c < 10; ++c) {
    for (int k = 0; k < 300; ++k) w.push_back(10.0 * std::sin(std::numbers::pi * k / 300.0));
    for (int k = 0; k < 100; ++k) w.push_back(0.0);
  }
  const LimitCycleStats s = MeasureLimitCycle(w, 1e-3, 0.05);
  CHECK(s.cycles == 9);
  CHECK(s.period_s == Approx(0.4).epsilon(1e-9));
  CHECK(s.stick_fraction == Approx(0.25).epsilon(0.02));
  CHECK(s.mean_peak == Approx(10.0).epsilon(1e-3));
}

}  // namespace
}  // namespace derrick::identification
