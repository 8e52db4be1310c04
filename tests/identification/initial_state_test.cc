// Initial states (oe_model.h's injection, initial_state.h's window estimate) on records cut out of
// longer runs, so that the true state at the cut is the simulation's own: a model started from
// the right state must reproduce the rest of the record to round-off, and fits that estimate the
// state must recover the parameters a start from rest gets wrong.

#include <algorithm>
#include <cmath>
#include <vector>

// Ceres's headers bring glog, whose CHECK macro Catch's must replace: include Ceres first.
#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/initial_state.h"
#include "derrick/identification/nonlinear_fit.h"
#include "derrick/identification/oe_fit.h"
#include "derrick/identification/validation.h"
#include "derrick/identification/wiener_hammerstein.h"
#include "derrick/input_error.h"
#include "support/test_signals.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

using testing::GaussianNoise;
using testing::RandomBinary;

constexpr int kCut = 500;  // the record starts here, far from rest

OeModel Oe221() {
  OeModel m;
  m.orders = {2, 2, 1};
  m.b = {1.0, 0.5};
  m.f = {-1.5, 0.7};  // poles 0.75 ± 0.37i, |p| = 0.84
  return m;
}

std::vector<double> Tail(const std::vector<double>& v) { return {v.begin() + kCut, v.end()}; }

double MaxErrorAfter(const std::vector<double>& y, const std::vector<double>& yhat, int skip) {
  double e = 0.0;
  for (size_t t = static_cast<size_t>(skip); t < y.size(); ++t) e = std::max(e, std::abs(y[t] - yhat[t]));
  return e;
}

TEST_CASE("OE: the state from the first nx samples reproduces the rest of a record cut from a run",
          "[identification][initial_state]") {
  const OeModel truth = Oe221();
  REQUIRE(InitialStateSize(truth) == 2);  // max(nf = 2, nk + nb − 1 = 2)
  const std::vector<double> u_long = RandomBinary(1000, 3, 11);
  const std::vector<double> u = Tail(u_long), y = Tail(SimulateModel(truth, u_long));
  const double from_rest = MaxErrorAfter(y, SimulateModel(truth, u), 2);
  const std::vector<double> d = EstimateInitialState(truth, u, y, 2);
  const double from_state = MaxErrorAfter(y, SimulateModel(truth, u, d), 2);
  INFO("max error after the window: from rest " << from_rest << ", from the estimated state " << from_state);
  CHECK(from_rest > 0.5);
  CHECK(from_state < 1e-9);
  // A longer window gives the same state on noise-free data.
  const std::vector<double> d10 = EstimateInitialState(truth, u, y, 10);
  CHECK(d10[0] == Approx(d[0]).margin(1e-8));
  CHECK(d10[1] == Approx(d[1]).margin(1e-8));
}

TEST_CASE("OE fit with an estimated initial state and offset recovers a record that starts in motion",
          "[identification][initial_state][oe]") {
  OeModel truth = Oe221();
  const std::vector<double> u_long = RandomBinary(1500, 2, 12);
  std::vector<double> y_long = SimulateModel(truth, u_long);
  const std::vector<double> noise = GaussianNoise(y_long.size(), 0.05, 13);
  for (size_t t = 0; t < y_long.size(); ++t) y_long[t] += 2.5 + noise[t];  // a 2.5 offset, not detrended
  const std::vector<double> u = Tail(u_long), y = Tail(y_long);
  OeFitOptions options;
  options.estimate_initial_state = true;
  options.estimate_offset = true;
  const OeFitResult fit = FitOe(truth.orders, {{u, y}}, 1.0, options);
  INFO(fit.termination << "; b = " << fit.model.b[0] << ", " << fit.model.b[1] << "; f = " << fit.model.f[0] << ", "
                       << fit.model.f[1] << "; offset " << fit.model.offset);
  // 1000 samples at σ = 0.05 against a unit-level output: the parameters are known to ~0.3 %.
  for (int i = 0; i < 2; ++i) {
    CHECK(fit.model.b[i] == Approx(truth.b[i]).epsilon(0.01));
    CHECK(fit.model.f[i] == Approx(truth.f[i]).epsilon(0.01));
  }
  CHECK(fit.model.offset == Approx(2.5).margin(0.01));
  REQUIRE(fit.initial_states.size() == 1);
  REQUIRE(fit.initial_states[0].size() == 2);
  // Without the estimates the same record gives a visibly worse model.
  OeFitOptions plain;
  const OeFitResult rest = FitOe(truth.orders, {{u, y}}, 1.0, plain);
  CHECK(rest.final_cost > 10.0 * fit.final_cost);
}

HammersteinWienerModel SaturationCubic() {
  HammersteinWienerModel m;
  m.input = Nonlinearity::Saturation();
  m.input_params = {-0.7, 0.7};
  m.orders = {2, 2, 1};
  m.oe_params = {0.12, 0.08, -1.5, 0.7};  // unit static gain
  m.output = Nonlinearity::Polynomial(2);
  m.output_params = {0.2, 1.0, 0.3};  // increasing for x > −1.67, which the data stay above
  return m;
}

TEST_CASE("Hammerstein-Wiener and Wiener-Hammerstein: the window state reproduces the rest of the record",
          "[identification][initial_state][hw]") {
  const std::vector<double> u_long = RandomBinary(1000, 4, 14);
  const std::vector<double> u = Tail(u_long);
  const HammersteinWienerModel hw = SaturationCubic();
  const std::vector<double> y_hw = Tail(Simulate(hw, u_long));
  const std::vector<double> d_hw = EstimateInitialState(hw, u, y_hw, 10);
  INFO("HW: from rest " << MaxErrorAfter(y_hw, Simulate(hw, u), 10) << ", from the state "
                        << MaxErrorAfter(y_hw, Simulate(hw, u, d_hw), 10));
  CHECK(MaxErrorAfter(y_hw, Simulate(hw, u), 10) > 0.01);
  CHECK(MaxErrorAfter(y_hw, Simulate(hw, u, d_hw), 10) < 1e-7);

  WienerHammersteinModel wh;
  wh.first_orders = {1, 1, 1};
  wh.first_params = {0.3, -0.7};
  wh.nonlinearity = Nonlinearity::Polynomial(3);
  wh.nonlinearity_params = {0.0, 1.0, 0.0, -0.2};  // a soft saturation, increasing on |x| < 1.29
  wh.second_orders = {2, 1, 0};
  wh.second_params = {1.0, 0.6, -0.2};
  REQUIRE(InitialStateSize(wh) == 2);
  const std::vector<double> y_wh = Tail(Simulate(wh, u_long));
  const std::vector<double> d_wh = EstimateInitialState(wh, u, y_wh, 10);
  INFO("WH: from rest " << MaxErrorAfter(y_wh, Simulate(wh, u), 10) << ", from the state "
                        << MaxErrorAfter(y_wh, Simulate(wh, u, d_wh), 10));
  CHECK(MaxErrorAfter(y_wh, Simulate(wh, u), 10) > 0.01);
  CHECK(MaxErrorAfter(y_wh, Simulate(wh, u, d_wh), 10) < 1e-7);
}

TEST_CASE("Hammerstein-Wiener fit with estimated initial states recovers the model from records in motion",
          "[identification][initial_state][hw]") {
  HammersteinWienerModel truth;
  truth.input = Nonlinearity::Saturation();
  truth.input_params = {-0.6, 0.7};
  truth.orders = {2, 2, 1};
  truth.oe_params = {0.12, 0.08, -1.5, 0.7};
  std::vector<std::vector<double>> us, ys;
  for (unsigned seed : {15u, 16u}) {
    // Gaussian, not binary: a saturation is told from a gain only by inputs between its limits.
    const std::vector<double> u_long = GaussianNoise(1300, 0.7, seed);
    std::vector<double> y_long = Simulate(truth, u_long);
    const std::vector<double> noise = GaussianNoise(y_long.size(), 0.01, seed + 100);
    for (size_t t = 0; t < y_long.size(); ++t) y_long[t] += noise[t];
    us.push_back(Tail(u_long));
    ys.push_back(Tail(y_long));
  }
  HammersteinWienerSpec spec;
  spec.input = ParseNonlinearity("saturation");
  spec.output = ParseNonlinearity("unitgain");
  spec.orders = truth.orders;
  NonlinearFitOptions options;
  options.estimate_initial_state = true;
  options.starts = 2;
  const HammersteinWienerFit fit = FitHammersteinWiener(spec, us, ys, options);
  INFO(fit.termination << "; limits " << fit.model.input_params[0] << ", " << fit.model.input_params[1]);
  REQUIRE(fit.initial_states.size() == 2);
  CHECK(fit.model.input_params[0] == Approx(-0.6).margin(0.01));
  CHECK(fit.model.input_params[1] == Approx(0.7).margin(0.01));
  for (int i = 0; i < 4; ++i) CHECK(fit.model.oe_params[i] == Approx(truth.oe_params[i]).margin(0.01));
  NonlinearFitOptions plain = options;
  plain.estimate_initial_state = false;
  const HammersteinWienerFit rest = FitHammersteinWiener(spec, us, ys, plain);
  INFO("cost with states " << fit.final_cost << ", from rest " << rest.final_cost);
  CHECK(rest.final_cost > 2.0 * fit.final_cost);
}

TEST_CASE("Initial-state misuse is an InputError", "[identification][initial_state]") {
  const OeModel m = Oe221();
  const std::vector<double> u = RandomBinary(50, 1, 1), y = SimulateModel(m, u);
  CHECK_THROWS_AS(EstimateInitialState(m, u, y, 1), InputError);   // 1 sample for 2 values
  CHECK_THROWS_AS(EstimateInitialState(m, u, y, 60), InputError);  // longer than the record
  CHECK_THROWS_AS(SimulateModel(m, u, {1.0}), InputError);         // wrong state size
  std::vector<double> bad = y;
  bad[0] = NAN;
  CHECK_THROWS_AS(EstimateInitialState(m, u, bad, 5), InputError);
}

}  // namespace
}  // namespace derrick::identification
