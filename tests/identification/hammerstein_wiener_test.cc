// Block-oriented models and their fit: the simulations against SimulateOe (an independent
// recursion), their Jet derivatives, the gauges (same output, constraints met), and the recovery of
// simulated Hammerstein–Wiener and Wiener–Hammerstein systems; freeze_linear, multi-start
// determinism, and InputError for malformed fits.

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

// Ceres's headers bring glog, whose CHECK macro Catch's must replace: include Ceres first.
#include <ceres/jet.h>

#include "derrick/check.h"
#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/nonlinear_fit.h"
#include "derrick/identification/oe_model.h"
#include "derrick/identification/wiener_hammerstein.h"
#include "derrick/input_error.h"
#include "support/jet_check.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

// Signals from mt19937's raw output (specified exactly by the standard), not from <random>'s
// distributions (implementation-defined): the same data, and so the same measured errors, everywhere.
class Signals final {
 public:
  explicit Signals(unsigned seed) : gen_(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(gen_()) / 4294967296.0); }
  double Gaussian(double sigma) {  // Box–Muller
    const double u1 = (static_cast<double>(gen_()) + 1.0) / 4294967297.0, u2 = Uniform(0.0, 1.0);
    return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // Uniform levels held for `hold` samples: excites the dynamics and visits the whole amplitude range.
  std::vector<double> HeldUniform(int n, double amplitude, int hold) {
    std::vector<double> u(n);
    double level = 0.0;
    for (int t = 0; t < n; ++t) {
      if (t % hold == 0) level = Uniform(-amplitude, amplitude);
      u[t] = level;
    }
    return u;
  }

 private:
  std::mt19937 gen_;
};

double FitPercent(const std::vector<double>& y, const std::vector<double>& y_hat) {
  double mean = 0.0;
  for (double v : y) mean += v / static_cast<double>(y.size());
  double err = 0.0, var = 0.0;
  for (size_t t = 0; t < y.size(); ++t) {
    err += (y[t] - y_hat[t]) * (y[t] - y_hat[t]);
    var += (y[t] - mean) * (y[t] - mean);
  }
  return 100.0 * (1.0 - std::sqrt(err / var));
}

std::vector<double> AddNoise(std::vector<double> y, double sigma, unsigned seed) {
  Signals s(seed);
  for (double& v : y) v += s.Gaussian(sigma);
  return y;
}

// The example: input saturation ±0.7, OE(2,2,1) with poles 0.75 ± 0.37i (|p| = 0.84) and
// unit static gain (0.2/0.2), output 1 + 0.5·x². An even g: the gauge B(1)/F(1) = 1 also fixes the
// sign of x that g alone could not tell.
HammersteinWienerModel SaturationQuadratic() {
  HammersteinWienerModel m;
  m.input = Nonlinearity::Saturation();
  m.input_params = {-0.7, 0.7};
  m.orders = {2, 2, 1};
  m.oe_params = {0.12, 0.08, -1.5, 0.7};
  m.output = Nonlinearity::Polynomial(2);
  m.output_params = {1.0, 0.0, 0.5};
  return m;
}

// x1 = 0.3/(1 − 0.7q⁻¹)·u(t−1), saturation [−0.5, 0.6], ŷ = (1 + 0.6q⁻¹)/(1 − 0.2q⁻¹)·v (gain 2).
WienerHammersteinModel SandwichedSaturation() {
  WienerHammersteinModel m;
  m.first_orders = {1, 1, 1};
  m.first_params = {0.3, -0.7};
  m.nonlinearity = Nonlinearity::Saturation();
  m.nonlinearity_params = {-0.5, 0.6};
  m.second_orders = {2, 1, 0};
  m.second_params = {1.0, 0.6, -0.2};
  return m;
}

std::vector<double> SimulateOeVector(const OeOrders& o, const std::vector<double>& theta, const std::vector<double>& u) {
  std::vector<double> y(u.size());
  SimulateOe(o, theta.data(), u.data(), static_cast<int>(u.size()), y.data());
  return y;
}

TEST_CASE("block simulations equal SimulateOe composed with the static maps", "[identification][hw]") {
  const std::vector<double> u = Signals(1).HeldUniform(300, 1.0, 3);
  HammersteinWienerModel hw = SaturationQuadratic();
  std::vector<double> v(u.size());
  for (size_t t = 0; t < u.size(); ++t) v[t] = std::clamp(u[t], -0.7, 0.7);
  const std::vector<double> x = SimulateOeVector(hw.orders, hw.oe_params, v);
  const std::vector<double> y = Simulate(hw, u);
  for (size_t t = 0; t < u.size(); ++t) REQUIRE(y[t] == Approx(1.0 + 0.5 * x[t] * x[t]).margin(1e-12));

  // skip drops the first samples without storing them.
  const std::vector<double> theta = PackParameters(hw);
  std::vector<double> tail(u.size() - 50);
  SimulateHammersteinWiener(hw, theta.data(), u.data(), static_cast<int>(u.size()), tail.data(), 50);
  for (size_t t = 0; t < tail.size(); ++t) REQUIRE(tail[t] == y[t + 50]);

  // Wiener–Hammerstein with a unit gain in the middle is the cascade of its two OE blocks.
  WienerHammersteinModel wh = SandwichedSaturation();
  wh.nonlinearity = Nonlinearity::UnitGain();
  wh.nonlinearity_params = {};
  const std::vector<double> cascade =
      SimulateOeVector(wh.second_orders, wh.second_params, SimulateOeVector(wh.first_orders, wh.first_params, u));
  const std::vector<double> y_wh = Simulate(wh, u);
  for (size_t t = 0; t < u.size(); ++t) REQUIRE(y_wh[t] == Approx(cascade[t]).margin(1e-12));

  hw.oe_params.pop_back();
  CHECK_THROWS_AS(Simulate(hw, u), InputError);
}

TEST_CASE("a packed θ of another size is a caller's bug, not bad input", "[identification][hw]") {
  HammersteinWienerModel hw = SaturationQuadratic();
  std::vector<double> theta = PackParameters(hw);
  REQUIRE_NOTHROW(UnpackParameters(theta, hw));
  theta.pop_back();
  CHECK_THROWS_AS(UnpackParameters(theta, hw), InternalError);
}

TEST_CASE("Jet derivatives of simulated outputs agree with central differences", "[identification][hw][jet]") {
  using testing::CheckJetAgainstCentralDifferences;
  const std::vector<double> u = Signals(2).HeldUniform(40, 1.0, 2);
  // pwlinear(3) → OE(1,1,1) → poly(2): 3 + 2 + 3 parameters.
  HammersteinWienerModel hw;
  hw.input = Nonlinearity::PiecewiseLinear({-1.0, 0.1, 1.0});
  hw.orders = {1, 1, 1};
  hw.output = Nonlinearity::Polynomial(2);
  CheckJetAgainstCentralDifferences<8>(
      [&](const auto& theta) {
        using S = typename std::decay_t<decltype(theta)>::value_type;
        std::vector<S> y(u.size());
        SimulateHammersteinWiener(hw, theta.data(), u.data(), static_cast<int>(u.size()), y.data());
        return y;
      },
      {-0.8, 0.2, 1.3, 0.4, -0.6, 0.1, 1.0, 0.3});
  // OE(1,1,1) → sigmoid(1) → OE(1,1,0): 2 + 5 + 2.
  WienerHammersteinModel wh;
  wh.first_orders = {1, 1, 1};
  wh.nonlinearity = Nonlinearity::SigmoidNetwork(1, -1, 1);
  wh.second_orders = {1, 1, 0};
  CheckJetAgainstCentralDifferences<9>(
      [&](const auto& theta) {
        using S = typename std::decay_t<decltype(theta)>::value_type;
        std::vector<S> y(u.size());
        SimulateWienerHammerstein(wh, theta.data(), u.data(), static_cast<int>(u.size()), y.data());
        return y;
      },
      {0.5, -0.5, 0.1, 0.8, 1.5, 2.0, -0.3, 0.7, -0.4});
}

TEST_CASE("ApplyGauge leaves the output unchanged and meets the gauge's constraints", "[identification][hw]") {
  const std::vector<double> u = Signals(3).HeldUniform(200, 1.0, 4);
  // Both nonlinearities absorb scales: unit linear gain and unit mean slope of f.
  HammersteinWienerModel hw;
  hw.input = Nonlinearity::PiecewiseLinear({-1.0, -0.5, 0.0, 0.5, 1.0});
  hw.input_params = {-1.4, -0.3, 0.2, 0.5, 0.6};
  hw.orders = {2, 1, 1};
  hw.oe_params = {0.5, 0.25, -0.7};  // gain 2.5
  hw.output = Nonlinearity::Polynomial(2);
  hw.output_params = {0.1, 1.0, -0.3};
  const HammersteinWienerGauge gauge = GaugeFor(hw);
  REQUIRE(gauge.unit_linear_gain);
  REQUIRE(gauge.unit_input_slope);
  const std::vector<double> before = Simulate(hw, u);
  ApplyGauge(gauge, hw);
  const std::vector<double> after = Simulate(hw, u);
  for (size_t t = 0; t < u.size(); ++t) REQUIRE(after[t] == Approx(before[t]).margin(1e-12));
  CHECK(OeStaticGain(hw.orders, hw.oe_params.data()) == Approx(1.0).margin(1e-14));
  // Mean slope over the breakpoints −1 … 1: (y_5 − y_1)/2 = 1.
  CHECK((hw.input_params.back() - hw.input_params.front()) / 2.0 == Approx(1.0).margin(1e-14));

  // Neither block absorbs a gain: nothing to fix, and GaugeFor says so.
  const HammersteinWienerGauge none = GaugeFor(SaturationQuadratic().input.kind(), NonlinearityKind::kDeadZone);
  CHECK_FALSE(none.unit_linear_gain);
  CHECK_FALSE(none.unit_input_slope);

  // A saturation between two linear blocks passes a gain through by homogeneity.
  WienerHammersteinModel wh = SandwichedSaturation();
  wh.first_params[0] = 0.15;  // first gain 0.5
  const std::vector<double> wh_before = Simulate(wh, u);
  const WienerHammersteinGauge wh_gauge = GaugeFor(wh);
  REQUIRE(wh_gauge.unit_first_gain);
  REQUIRE_FALSE(wh_gauge.unit_second_gain);
  ApplyGauge(wh_gauge, wh);
  const std::vector<double> wh_after = Simulate(wh, u);
  for (size_t t = 0; t < u.size(); ++t) REQUIRE(wh_after[t] == Approx(wh_before[t]).margin(1e-12));
  CHECK(OeStaticGain(wh.first_orders, wh.first_params.data()) == Approx(1.0).margin(1e-14));
  CHECK(wh.nonlinearity_params[0] == Approx(-1.0).margin(1e-14));  // −0.5 / 0.5
}

// Recovery: 2000 samples of held uniform input (±1, 5 samples per level), output noise σ = 0.01,
// fixed seeds. Tolerances are about 4× the largest error measured over 20 input and noise
// realisations with these settings (limits 0.0026, b 0.0014, f 0.0017, g 0.0037; validation fit
// ≥ 99.37 %), so they hold for this data with a wide margin and would fail for a fit stuck in one of
// the local minima (an escaped limit gives errors of 0.05 and more, and fits near 75 %).
TEST_CASE("Hammerstein-Wiener fit recovers input saturation ±0.7, OE(2,2,1) and g = 1 + 0.5x²",
          "[identification][hw][fit]") {
  const HammersteinWienerModel truth = SaturationQuadratic();
  Signals signals(101);
  const std::vector<double> u = signals.HeldUniform(2000, 1.0, 5), u_val = signals.HeldUniform(2000, 1.0, 5);
  const std::vector<double> y = AddNoise(Simulate(truth, u), 0.01, 7);

  HammersteinWienerSpec spec;
  spec.input = ParseNonlinearity("saturation");
  spec.output = ParseNonlinearity("poly(2)");
  spec.orders = {2, 2, 1};
  spec.sample_time = 0.1;
  const HammersteinWienerFit fit = FitHammersteinWiener(spec, {u}, {y}, NonlinearFitOptions{});
  INFO(fit.termination);
  CHECK(fit.status == SolverStatus::kConverged);
  const HammersteinWienerModel& m = fit.model;
  // The truth is already in the fit's gauge (unit static gain), so parameters compare directly.
  CHECK(m.input_params[0] == Approx(-0.7).margin(0.01));
  CHECK(m.input_params[1] == Approx(0.7).margin(0.01));
  CHECK(m.oe_params[0] == Approx(0.12).margin(0.005));
  CHECK(m.oe_params[1] == Approx(0.08).margin(0.005));
  CHECK(m.oe_params[2] == Approx(-1.5).margin(0.005));
  CHECK(m.oe_params[3] == Approx(0.7).margin(0.005));
  CHECK(m.output_params[0] == Approx(1.0).margin(0.015));
  CHECK(m.output_params[1] == Approx(0.0).margin(0.015));
  CHECK(m.output_params[2] == Approx(0.5).margin(0.015));
  CHECK(m.sample_time == 0.1);
  // The residual is the noise: Σe² ≈ 2000·σ² = 0.2 (χ² with ~2000 d.o.f.: ±6 % at 2σ).
  CHECK(fit.final_cost == Approx(0.2).epsilon(0.12));
  CHECK(FitPercent(Simulate(truth, u_val), Simulate(m, u_val)) >= 98.0);
  CHECK(fit.fit_percent.size() == 1);
}

TEST_CASE("Wiener-Hammerstein fit reproduces a sandwiched saturation", "[identification][wh][fit]") {
  const WienerHammersteinModel truth = SandwichedSaturation();
  Signals signals(202);
  const std::vector<double> u = signals.HeldUniform(3000, 1.5, 4), u_val = signals.HeldUniform(3000, 1.5, 4);
  const std::vector<double> y = AddNoise(Simulate(truth, u), 0.01, 8);
  const std::vector<double> y_val = Simulate(truth, u_val);
  WienerHammersteinSpec spec;
  spec.first_orders = {1, 1, 1};
  spec.second_orders = {2, 1, 0};

  SECTION("with the right structure the parameters are recovered in the gauge") {
    // Gauge: first gain 1 (the truth's already is), the second carries the rest. Tolerances as for
    // the Hammerstein–Wiener fit: σ = 0.01 on 3000 samples moves these by a few 1e-3 at most.
    spec.nonlinearity = ParseNonlinearity("saturation");
    const WienerHammersteinFit fit = FitWienerHammerstein(spec, {u}, {y}, NonlinearFitOptions{});
    const WienerHammersteinModel& m = fit.model;
    CHECK(m.first_params[0] == Approx(0.3).margin(0.005));
    CHECK(m.first_params[1] == Approx(-0.7).margin(0.005));
    CHECK(m.nonlinearity_params[0] == Approx(-0.5).margin(0.01));
    CHECK(m.nonlinearity_params[1] == Approx(0.6).margin(0.01));
    CHECK(m.second_params[0] == Approx(1.0).margin(0.01));
    CHECK(m.second_params[1] == Approx(0.6).margin(0.01));
    CHECK(m.second_params[2] == Approx(-0.2).margin(0.005));
    CHECK(FitPercent(y_val, Simulate(m, u_val)) >= 99.0);
  }
  SECTION("with pwlinear(10) the output is reproduced; the parameters are not comparable") {
    // Ten straight segments cannot make a saturation's two corners, and the gains of both linear
    // blocks are normalised to 1 with the total gain in h: what is asserted is the simulated output
    // on fresh data. Measured: 98.2 % here, 97.6 … 98.9 % over ten other input and noise
    // realisations; the structural error (the corners) dominates the noise.
    spec.nonlinearity = ParseNonlinearity("pwlinear(10)");
    const WienerHammersteinFit fit = FitWienerHammerstein(spec, {u}, {y}, NonlinearFitOptions{});
    INFO(fit.termination);
    CHECK(FitPercent(y_val, Simulate(fit.model, u_val)) >= 95.0);
    CHECK(OeStaticGain(fit.model.first_orders, fit.model.first_params.data()) == Approx(1.0).margin(1e-12));
    CHECK(OeStaticGain(fit.model.second_orders, fit.model.second_params.data()) == Approx(1.0).margin(1e-12));
  }
}

TEST_CASE("freeze_linear keeps the given linear blocks exactly and fits the nonlinearities", "[identification][fit]") {
  const HammersteinWienerModel truth = SaturationQuadratic();
  Signals signals(303);
  const std::vector<double> u = signals.HeldUniform(1500, 1.0, 5);
  const std::vector<double> y = AddNoise(Simulate(truth, u), 0.01, 9);
  OeModel given;  // poles off by a few per cent, gain not 1: nothing may renormalise it
  given.orders = {2, 2, 1};
  given.b = {0.15, 0.1};
  given.f = {-1.45, 0.68};
  HammersteinWienerSpec spec;
  spec.input = ParseNonlinearity("saturation");
  spec.output = ParseNonlinearity("poly(2)");
  spec.orders = given.orders;
  spec.initial_linear = given;
  NonlinearFitOptions options;
  options.freeze_linear = true;
  const HammersteinWienerFit fit = FitHammersteinWiener(spec, {u}, {y}, options);
  CHECK(fit.model.oe_params == given.Parameters());
  CHECK(fit.final_cost < fit.starts[fit.best_start].initial_cost);
  CHECK(fit.model.input_params[1] == Approx(0.7).margin(0.1));  // the limits still come out near the truth

  // Without freezing, the same start is free to move (and does).
  options.freeze_linear = false;
  const HammersteinWienerFit free_fit = FitHammersteinWiener(spec, {u}, {y}, options);
  CHECK(free_fit.model.oe_params != given.Parameters());
  CHECK(free_fit.final_cost < fit.final_cost);

  // Wiener–Hammerstein: both blocks kept.
  WienerHammersteinModel wh = SandwichedSaturation();
  wh.first_params = {0.35, -0.65};
  const std::vector<double> y_wh = Simulate(SandwichedSaturation(), u);
  NonlinearFitOptions frozen;
  frozen.freeze_linear = true;
  const WienerHammersteinFit wh_fit = FitWienerHammerstein(wh, {u}, {y_wh}, frozen);
  CHECK(wh_fit.model.first_params == wh.first_params);
  CHECK(wh_fit.model.second_params == wh.second_params);

  spec.initial_linear.reset();
  CHECK_THROWS_AS(FitHammersteinWiener(spec, {u}, {y}, frozen), InputError);

  // Unit gains around a frozen block leave nothing to fit: the start comes back, converged.
  HammersteinWienerModel oe_only;
  oe_only.orders = given.orders;
  oe_only.oe_params = given.Parameters();
  const HammersteinWienerFit nothing = FitHammersteinWiener(oe_only, {u}, {y}, frozen);
  CHECK(nothing.status == SolverStatus::kConverged);
  CHECK(nothing.model.oe_params == given.Parameters());
  CHECK(nothing.starts.empty());
}

TEST_CASE("multi-start is deterministic for a seed and any thread count, other seeds perturb differently", "[identification][fit]") {
  Signals signals(404);
  const std::vector<double> u = signals.HeldUniform(1000, 1.0, 5);
  const std::vector<double> y = AddNoise(Simulate(SaturationQuadratic(), u), 0.01, 10);
  HammersteinWienerSpec spec;
  spec.input = ParseNonlinearity("pwlinear(5)");
  spec.output = ParseNonlinearity("poly(2)");
  spec.orders = {2, 2, 1};
  NonlinearFitOptions options;
  options.starts = 3;
  options.seed = 42;
  options.max_iterations = 15;
  const HammersteinWienerFit a = FitHammersteinWiener(spec, {u}, {y}, options);
  const HammersteinWienerFit b = FitHammersteinWiener(spec, {u}, {y}, options);
  REQUIRE(a.starts.size() == 3);
  CHECK(PackParameters(a.model) == PackParameters(b.model));
  CHECK(a.final_cost == b.final_cost);
  CHECK(a.best_start == b.best_start);
  for (size_t s = 0; s < a.starts.size(); ++s) {
    CHECK(a.starts[s].initial_cost == b.starts[s].initial_cost);
    CHECK(a.starts[s].final_cost == b.starts[s].final_cost);
  }
  // Starts run side by side on two threads, each as it would alone: the same result, bit for bit.
  options.threads = 2;
  const HammersteinWienerFit parallel = FitHammersteinWiener(spec, {u}, {y}, options);
  CHECK(PackParameters(parallel.model) == PackParameters(a.model));
  CHECK(parallel.final_cost == a.final_cost);
  options.threads = 1;
  options.seed = 43;
  const HammersteinWienerFit c = FitHammersteinWiener(spec, {u}, {y}, options);
  CHECK(c.starts[0].initial_cost == a.starts[0].initial_cost);  // start 0 is never perturbed
  CHECK(c.starts[1].initial_cost != a.starts[1].initial_cost);
  // The kept start is the best one.
  for (const NonlinearFitStart& s : a.starts) CHECK(a.final_cost <= s.final_cost);
}

TEST_CASE("init_samples are simulated but not fitted", "[identification][fit]") {
  // Garbage in the first 100 output samples changes nothing when they are the initialisation window.
  const HammersteinWienerModel truth = SaturationQuadratic();
  Signals signals(505);
  const std::vector<double> u = signals.HeldUniform(1200, 1.0, 5);
  const std::vector<double> y = AddNoise(Simulate(truth, u), 0.01, 11);
  std::vector<double> y_corrupt = y;
  for (int t = 0; t < 100; ++t) y_corrupt[t] = 50.0 * std::sin(t);
  HammersteinWienerSpec spec;
  spec.input = ParseNonlinearity("saturation");
  spec.output = ParseNonlinearity("poly(2)");
  spec.orders = {2, 2, 1};
  spec.initial_linear = OeModel{spec.orders, {0.1, 0.1}, {-1.4, 0.6}, 1.0};  // the ARX start would see the garbage
  NonlinearFitOptions options;
  options.init_samples = 100;
  const HammersteinWienerFit clean = FitHammersteinWiener(spec, {u}, {y}, options);
  const HammersteinWienerFit corrupt = FitHammersteinWiener(spec, {u}, {y_corrupt}, options);
  CHECK(PackParameters(corrupt.model) == PackParameters(clean.model));
  CHECK(corrupt.final_cost == clean.final_cost);
  CHECK(clean.final_cost == Approx(1100 * 1e-4).epsilon(0.15));  // noise floor of the 1100 fitted samples
}

TEST_CASE("the fit never returns an unstable denominator, even for data from an unstable plant",
          "[identification][fit][stability]") {
  // y = 0.1/(1 − 1.02·q⁻¹)·u(t−1) grows, but stays finite over 200 samples. The best stable model
  // has its pole just inside the circle: LM is refused every step across it.
  const std::vector<double> u = Signals(606).HeldUniform(200, 1.0, 5);
  HammersteinWienerModel plant;
  plant.orders = {1, 1, 1};
  plant.oe_params = {0.1, -1.02};
  const std::vector<double> y = Simulate(plant, u);
  HammersteinWienerSpec spec;
  spec.orders = plant.orders;  // unit gains: a plain OE model with its gain free
  const HammersteinWienerFit fit = FitHammersteinWiener(spec, {u}, {y}, NonlinearFitOptions{});
  CHECK(std::abs(fit.model.oe_params[1]) < 1.0);
  for (const NonlinearFitStart& s : fit.starts) CHECK(s.stable);
}

TEST_CASE("malformed fits throw InputError", "[identification][fit]") {
  const std::vector<double> u = Signals(5).HeldUniform(100, 1.0, 5);
  const std::vector<double> y = Simulate(SaturationQuadratic(), u);
  HammersteinWienerSpec spec;
  spec.input = ParseNonlinearity("saturation");
  spec.output = ParseNonlinearity("poly(2)");
  const NonlinearFitOptions ok;
  CHECK_THROWS_AS(FitHammersteinWiener(spec, {u}, {}, ok), InputError);
  CHECK_THROWS_AS(FitHammersteinWiener(spec, {u}, {std::vector<double>(99, 0.0)}, ok), InputError);
  std::vector<double> y_nan = y;
  y_nan[17] = NAN;
  CHECK_THROWS_WITH(FitHammersteinWiener(spec, {u}, {y_nan}, ok), Catch::Matchers::Contains("sample 17"));
  NonlinearFitOptions bad = ok;
  bad.init_samples = 100;
  CHECK_THROWS_AS(FitHammersteinWiener(spec, {u}, {y}, bad), InputError);
  bad = ok;
  bad.starts = 0;
  CHECK_THROWS_AS(FitHammersteinWiener(spec, {u}, {y}, bad), InputError);
  HammersteinWienerSpec wrong_orders = spec;
  wrong_orders.initial_linear = OeModel{{1, 1, 1}, {0.5}, {-0.5}, 1.0};
  CHECK_THROWS_AS(FitHammersteinWiener(wrong_orders, {u}, {y}, ok), InputError);
  HammersteinWienerModel unstable = SaturationQuadratic();
  unstable.oe_params = {0.12, 0.08, -2.1, 1.2};  // |poles| = √1.2 > 1
  CHECK_THROWS_AS(FitHammersteinWiener(unstable, {u}, {y}, ok), InputError);
}

}  // namespace
}  // namespace derrick::identification
