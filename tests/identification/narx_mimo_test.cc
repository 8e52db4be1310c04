// MIMO polynomial NARX (narx_model.h, narx_fit.h): a two-output, two-input system whose outputs feed
// each other. The system is written out by hand below (not through the library's regressor code), so
// the simulation, FROLS's selection and the free-run refinement are checked against an independent
// computation. SISO behaviour is narx_fit_test.cc's, unchanged.

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/initial_state.h"
#include "derrick/identification/narx_fit.h"
#include "derrick/input_error.h"
#include "uniform_input.h"

namespace derrick::identification {
namespace {

// ny = 2, nu = 1, nk = 1 for every pair: φ_j = [y1(t−1), y1(t−2), y2(t−1), y2(t−2), u1(t−1), u2(t−1)],
// indices 0 … 5, the same for both equations.
//   y1(t) = 0.5 y1(t−1) − 0.1 y1(t−2) + 0.2 y2(t−1) + 0.8 u1(t−1) + 0.1 y1(t−1) u2(t−1)
//   y2(t) = 0.1 + 0.3 y1(t−1) + 0.4 y2(t−1) + 0.6 u2(t−1) − 0.15 y2(t−1)² + 0.2 u1(t−1) u2(t−1)
// Each output enters the other's equation (0.2 y2(t−1), 0.3 y1(t−1)).
void Step(const std::vector<std::vector<double>>& u, std::vector<std::vector<double>>& y, int t, double e1, double e2) {
  const double y1a = y[0][t - 1], y1b = y[0][t - 2], y2a = y[1][t - 1], u1 = u[0][t - 1], u2 = u[1][t - 1];
  y[0][t] = 0.5 * y1a - 0.1 * y1b + 0.2 * y2a + 0.8 * u1 + 0.1 * y1a * u2 + e1;
  y[1][t] = 0.1 + 0.3 * y1a + 0.4 * y2a + 0.6 * u2 - 0.15 * y2a * y2a + 0.2 * u1 * u2 + e2;
}

NarxModel TrueModel() {
  NarxModel m;
  m.orders.ny = 2;
  m.orders.nu = 1;
  m.orders.nk = 1;
  m.orders.outputs = 2;
  m.orders.inputs = 2;
  m.terms = {{0}, {1}, {2}, {4}, {0, 5},            // output 1
             {}, {0}, {2}, {5}, {2, 2}, {4, 5}};     // output 2
  m.theta = {0.5, -0.1, 0.2, 0.8, 0.1, 0.1, 0.3, 0.4, 0.6, -0.15, 0.2};
  m.terms_per_output = {5, 6};
  return m;
}

using testing::UniformInput;

// The system from rest, with equation noise (white, σ_e, entering the recursion) and output noise
// (σ_v, added to what is measured).
MimoRecord Record(int n, unsigned seed, double equation_noise, double output_noise) {
  MimoRecord r;
  r.u = {UniformInput(n, seed), UniformInput(n, seed + 1)};
  r.y.assign(2, std::vector<double>(n, 0.0));
  std::mt19937 gen(seed + 2);
  std::normal_distribution<double> e(0.0, 1.0);
  for (int t = 2; t < n; ++t) Step(r.u, r.y, t, equation_noise * e(gen), equation_noise * e(gen));
  for (auto& channel : r.y) {
    for (double& v : channel) v += output_noise * e(gen);
  }
  return r;
}

// Candidates of degree 2 in the true model's regressors.
NarxSpec SpecFor(const NarxModel& truth, int max_terms) {
  NarxSpec spec;
  spec.orders = truth.orders;
  spec.degree = 2;
  spec.max_terms = max_terms;
  return spec;
}

// One start, each record's state fitted from its first 2 samples (the model's max_lag).
NonlinearFitOptions FromMeasuredState() {
  NonlinearFitOptions o;
  o.starts = 1;
  o.init_samples = 2;
  o.estimate_initial_state = true;
  return o;
}

double CoefficientOf(const NarxModel& m, int output, const NarxTerm& term) {
  for (int i = m.FirstTerm(output); i < m.FirstTerm(output) + m.TermCount(output); ++i) {
    if (m.terms[i] == term) return m.theta[i];
  }
  return NAN;
}

TEST_CASE("MIMO NARX regressors and free run match the system written out by hand", "[identification][narx][mimo]") {
  const NarxModel m = TrueModel();
  REQUIRE_NOTHROW(ValidateNarxModel(m, "truth"));
  CHECK(m.orders.num_regressors(0) == 6);
  CHECK(m.orders.max_lag() == 2);
  CHECK(InitialStateSize(m) == 4);
  CHECK(CandidateTerms(m.orders, 2, 1).size() == 28);  // C(6 + 2, 2)
  CHECK(ToString({0, 5}, m.orders, 0) == "y1(t-1)*u2(t-1)");
  CHECK(ToString({2, 2}, m.orders, 1) == "y2(t-1)^2");
  const MimoRecord r = Record(400, 3, 0.0, 0.0);
  // From the measured first two samples (zero: the record starts at rest) the free run is the record.
  const std::vector<std::vector<double>> y = Simulate(m, r, std::vector<double>(4, 0.0));
  for (int j = 0; j < 2; ++j) {
    for (int t = 0; t < 400; ++t) REQUIRE(y[j][t] == Approx(r.y[j][t]).margin(1e-12));
  }
  // Per-pair lag matrices equal to the scalars describe the same model.
  NarxModel rows = m;
  rows.orders.output_lags = {{2, 2}, {2, 2}};
  rows.orders.input_lags = {{1, 1}, {1, 1}};
  rows.orders.input_delays = {{1, 1}, {1, 1}};
  CHECK(Simulate(rows, r)[1] == Simulate(m, r)[1]);
  // Leaving y2's past out of output 1's equation shifts the indices of the inputs.
  rows.orders.output_lags = {{2, 0}, {2, 2}};
  CHECK(rows.orders.num_regressors(0) == 4);
  CHECK(ToString({2, 3}, rows.orders, 0) == "u1(t-1)*u2(t-1)");
}

TEST_CASE("FROLS selects the true terms of each output of a cross-coupled 2 x 2 NARX and rejects the spurious ones",
          "[identification][narx][mimo]") {
  const NarxModel truth = TrueModel();
  const MimoRecord r = Record(3000, 7, 0.01, 0.0);
  const NarxSpec spec = SpecFor(truth, 12);
  const TermSelection sel = SelectNarxTerms(spec, {r}, 0);
  REQUIRE(sel.other_outputs.size() == 1);
  CHECK(sel.candidates == 28);
  CHECK(sel.output(1).candidates == 28);
  // BIC keeps exactly the true terms of each equation: 5 and 6, the cross terms among them.
  REQUIRE(sel.kept == 5);
  REQUIRE(sel.output(1).kept == 6);
  REQUIRE(sel.model.terms_per_output == std::vector<int>{5, 6});
  for (int j = 0; j < 2; ++j) {
    for (int i = truth.FirstTerm(j); i < truth.FirstTerm(j) + truth.TermCount(j); ++i) {
      INFO("output " << j + 1 << ": " << ToString(truth.terms[i], truth.orders, j));
      CHECK(CoefficientOf(sel.model, j, truth.terms[i]) == Approx(truth.theta[i]).margin(0.01));
    }
    // What FROLS tried beyond the kept terms explains only noise.
    const OutputTermSelection& o = sel.output(j);
    for (size_t k = o.kept; k < o.steps.size(); ++k) CHECK(o.steps[k].err < 1e-4);
  }
}

TEST_CASE("MIMO NARX refinement on the joint free-run error recovers the coefficients under output noise",
          "[identification][narx][mimo]") {
  const NarxModel truth = TrueModel();
  const MimoRecord r = Record(3000, 5, 0.0, 0.05);
  // The true terms, every coefficient 20 % off: the coupled free run must bring them back.
  NarxModel start = truth;
  for (double& c : start.theta) c *= 0.8;
  const NarxFit fit = FitNarx(start, {r}, FromMeasuredState());
  REQUIRE(fit.status != SolverStatus::kFailed);
  CHECK(fit.final_cost < fit.selection_free_run_cost);
  for (size_t i = 0; i < truth.terms.size(); ++i) {
    INFO("coefficient " << i << " (" << fit.uncertainty.names[i] << ")");
    CHECK(fit.model.theta[i] == Approx(truth.theta[i]).margin(0.02));
  }
  // The free-run error of both outputs together is the output noise's: RMS near 0.05.
  const double rms = std::sqrt(fit.final_cost / (2.0 * (3000 - 2)));
  CHECK(rms < 0.053);
  CHECK(rms > 0.047);
  // The covariance covers every output's coefficients and the 4 state values, named by equation.
  REQUIRE(fit.uncertainty.names.size() == truth.terms.size() + 4);
  CHECK(fit.uncertainty.names[4] == "y1: y1(t-1)*u2(t-1)");
  CHECK(fit.uncertainty.names[9] == "y2: y2(t-1)^2");
  for (size_t i = 0; i < truth.terms.size(); ++i) {
    CHECK(fit.uncertainty.standard_deviations[i] > 0.0);
    CHECK(fit.uncertainty.standard_deviations[i] < 0.01);
  }
  REQUIRE(fit.output_fit_percent.size() == 1);
  REQUIRE(fit.output_fit_percent[0].size() == 2);
  // Each output's fit is what its noise allows: 100·(1 − σ_v/σ_y) over the record.
  for (int j = 0; j < 2; ++j) {
    double mean = 0.0, var = 0.0;
    for (double v : r.y[j]) mean += v / r.y[j].size();
    for (double v : r.y[j]) var += (v - mean) * (v - mean) / r.y[j].size();
    CHECK(fit.output_fit_percent[0][j] == Approx(100.0 * (1.0 - 0.05 / std::sqrt(var))).margin(1.0));
  }
  CHECK(fit.fit_percent[0] == fit.output_fit_percent[0][0]);
  // A validation record's state from its first samples, every output.
  const MimoRecord v = Record(500, 50, 0.0, 0.0);
  CHECK(EstimateInitialState(fit.model, v, 10).size() == 4);
}

TEST_CASE("A MIMO NARX fit selects by FROLS per output, then refines every output together", "[identification][narx][mimo]") {
  const NarxModel truth = TrueModel();
  const MimoRecord est = Record(3000, 9, 0.0, 0.01);
  const NarxFit fit = FitNarx(SpecFor(truth, 10), {est}, FromMeasuredState());
  REQUIRE(fit.status != SolverStatus::kFailed);
  CHECK(fit.final_cost <= fit.selection_free_run_cost);
  for (double f : fit.output_fit_percent[0]) CHECK(f > 95.0);
}

TEST_CASE("MIMO NARX orders, models and records that do not fit are refused with the place named",
          "[identification][narx][mimo]") {
  NarxOrders o = TrueModel().orders;
  o.output_lags = {{2, 2}};  // one row for two outputs
  CHECK_THROWS_WITH(ValidateNarxOrders(o, "here"), Catch::Contains("here: na has 1 rows, expected 2 x 2 (outputs x outputs)"));
  o.output_lags.clear();
  o.input_delays = {{1, 1}, {1}};
  CHECK_THROWS_WITH(ValidateNarxOrders(o, "here"), Catch::Contains("nk row 2 has 1 entries, expected 2 x 2 (outputs x inputs)"));
  o.input_delays = {{1, 1}, {1, 17}};
  CHECK_THROWS_WITH(ValidateNarxOrders(o, "here"), Catch::Contains("nk[2][2] = 17"));
  o.input_delays.clear();
  o.outputs = 9;
  CHECK_THROWS_WITH(ValidateNarxOrders(o, "here"), Catch::Contains("outputs = 9, expected 1..8"));

  NarxModel m = TrueModel();
  m.terms_per_output = {5, 5};
  CHECK_THROWS_WITH(ValidateNarxModel(m, "model"), Catch::Contains("add up to 10, the model has 11 terms"));
  m.terms_per_output.clear();
  CHECK_THROWS_WITH(ValidateNarxModel(m, "model"), Catch::Contains("0 term counts for 2 outputs"));

  NarxSpec spec;
  spec.orders = TrueModel().orders;
  spec.degree = 1;
  spec.max_terms = 3;
  MimoRecord one_output = Record(200, 1, 0.0, 0.0);
  one_output.y.pop_back();
  CHECK_THROWS_WITH(SelectNarxTerms(spec, {one_output}, 0), Catch::Contains("2 inputs and 1 outputs, expected 2 and 2"));
  spec.selection = TermSelectionMethod::kSimulationError;
  CHECK_THROWS_WITH(ValidateNarxSpec(spec, "spec"), Catch::Contains("single-output model"));
}

}  // namespace
}  // namespace derrick::identification
