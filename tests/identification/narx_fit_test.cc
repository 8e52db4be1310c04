// NARX models (narx_model.h) and their fit (narx_fit.h): FROLS finds the true terms of a simulated
// polynomial NARX system and leaves the spurious candidates out; the simulation-error refinement
// recovers the coefficients under output noise, where the one-step fit is biased.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/duffing_oscillator.h"
#include "derrick/identification/narx_fit.h"
#include "derrick/identification/validation.h"
#include "derrick/input_error.h"
#include "uniform_input.h"

namespace derrick::identification {
namespace {

// y(t) = 0.1 + 0.6·y(t−1) − 0.1·y(t−2) + 0.5·u(t−1) + 0.2·y(t−1)·u(t−1) − 0.05·y(t−1)² (ny = nu = 2,
// nk = 1: φ = [y(t−1), y(t−2), u(t−1), u(t−2)]), a system in the form of Billings's examples.
NarxModel TrueModel() {
  NarxModel m;
  m.orders = {2, 2, 1};
  m.terms = {{}, {0}, {1}, {2}, {0, 2}, {0, 0}};
  m.theta = {0.1, 0.6, -0.1, 0.5, 0.2, -0.05};
  return m;
}

using testing::UniformInput;

// Equation-error noise: e(t) enters the recursion, so the one-step regression is unbiased.
std::vector<double> SimulateWithEquationNoise(const NarxModel& m, const std::vector<double>& u, double sigma,
                                              unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> y(u.size(), 0.0);
  double phi[32];
  for (int t = m.orders.max_lag(); t < static_cast<int>(u.size()); ++t) {
    FillRegressors(m.orders, [&](int s) { return y[s]; }, u.data(), t, phi);
    y[t] = EvaluateTerms(m.terms, m.theta.data(), phi) + noise(gen);
  }
  return y;
}

double CoefficientOf(const NarxModel& m, const NarxTerm& term) {
  for (size_t i = 0; i < m.terms.size(); ++i) {
    if (m.terms[i] == term) return m.theta[i];
  }
  return NAN;
}

TEST_CASE("NARX candidate terms are every monomial up to the degree, named by their lags", "[identification][narx]") {
  const NarxOrders o{2, 2, 1};
  const std::vector<NarxTerm> c = CandidateTerms(o, 2);
  CHECK(c.size() == 15);  // C(4 + 2, 2)
  CHECK(c.front().empty());
  CHECK(ToString(NarxTerm{0, 0, 3}, o) == "y(t-1)^2*u(t-2)");
  CHECK(ToString(NarxTerm{}, o) == "1");
  CHECK(ToString(NarxTerm{1}, NarxOrders{1, 1, 0}) == "u(t)");  // nk = 0: the input acts at once
  CHECK(CandidateTerms(NarxOrders{3, 3, 1}, 3).size() == 84);  // C(6 + 3, 3)
}

TEST_CASE("NARX free run from the measured first outputs reproduces a noise-free record exactly", "[identification][narx]") {
  const NarxModel m = TrueModel();
  const std::vector<double> u = UniformInput(500, 3);
  const std::vector<double> y = SimulateWithEquationNoise(m, u, 0.0, 1);
  const std::vector<double> y_hat = Simulate(m, u, {y[0], y[1]});
  for (size_t t = 0; t < y.size(); ++t) REQUIRE(y_hat[t] == y[t]);
  const std::vector<double> one_step = PredictOneStep(m, u, y);
  CHECK(std::isnan(one_step[1]));
  CHECK(one_step[100] == y[100]);
}

TEST_CASE("FROLS selects the true terms of a polynomial NARX system and rejects the spurious ones",
          "[identification][narx]") {
  const NarxModel truth = TrueModel();
  const std::vector<double> u = UniformInput(2000, 7);
  const std::vector<double> y = SimulateWithEquationNoise(truth, u, 0.01, 11);
  NarxSpec spec;
  spec.orders = {2, 2, 1};
  spec.degree = 2;
  spec.max_terms = 12;
  spec.criterion = TermCriterion::kBic;
  const TermSelection sel = SelectNarxTerms(spec, {u}, {y}, 0);
  CHECK(sel.candidates == 15);
  REQUIRE(sel.kept == 6);  // the six true terms; BIC rejects the nine others
  for (size_t i = 0; i < truth.terms.size(); ++i) {
    INFO(ToString(truth.terms[i], truth.orders));
    CHECK(CoefficientOf(sel.model, truth.terms[i]) == Approx(truth.theta[i]).margin(0.01));
  }
  // The ERRs of the kept terms account for nearly all of Σy²; the next ones for noise only.
  double kept_err = 0.0;
  for (int k = 0; k < sel.kept; ++k) kept_err += sel.steps[k].err;
  CHECK(kept_err > 0.999);
  for (size_t k = sel.kept; k < sel.steps.size(); ++k) CHECK(sel.steps[k].err < 1e-4);

  // AIC is looser, never stricter.
  spec.criterion = TermCriterion::kAic;
  CHECK(SelectNarxTerms(spec, {u}, {y}, 0).kept >= 6);
  // ERR threshold: stop once 1 − ΣERR < 1e-3, which the true terms reach.
  spec.criterion = TermCriterion::kErr;
  spec.err_tolerance = 1e-3;
  CHECK(SelectNarxTerms(spec, {u}, {y}, 0).kept <= 6);
}

// Output (measurement) noise, y = y_clean + v: the one-step regression reads noisy regressors.
std::vector<double> WithOutputNoise(std::vector<double> y, double sigma, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (double& v : y) v += noise(gen);
  return y;
}

TEST_CASE("NARX refinement on the simulation error recovers the coefficients under output noise",
          "[identification][narx]") {
  const NarxModel truth = TrueModel();
  const std::vector<double> u = UniformInput(3000, 5);
  const std::vector<double> y = WithOutputNoise(SimulateWithEquationNoise(truth, u, 0.0, 1), 0.05, 17);
  // The true terms, every coefficient 20 % off: the free run must bring them back.
  NarxModel start = truth;
  for (double& c : start.theta) c *= 0.8;
  NonlinearFitOptions o;
  o.starts = 1;
  o.init_samples = 2;
  o.estimate_initial_state = true;
  const NarxFit fit = FitNarx(start, {u}, {y}, o);
  REQUIRE(fit.status != SolverStatus::kFailed);
  CHECK(fit.final_cost < fit.selection_free_run_cost);
  for (size_t i = 0; i < truth.terms.size(); ++i) {
    INFO(ToString(truth.terms[i], truth.orders));
    CHECK(fit.model.theta[i] == Approx(truth.theta[i]).margin(0.02));
  }
  // The free-run error is the noise's: RMS near 0.05.
  const double rms = std::sqrt(fit.final_cost / (y.size() - 2));
  CHECK(rms < 0.055);
  CHECK(rms > 0.045);
}

TEST_CASE("A NARX fit selects its terms one step ahead and then lowers the free-run error", "[identification][narx]") {
  const NarxModel truth = TrueModel();
  const std::vector<double> u = UniformInput(3000, 9);
  const std::vector<double> y = WithOutputNoise(SimulateWithEquationNoise(truth, u, 0.0, 1), 0.01, 23);
  NarxSpec spec;
  spec.orders = {2, 2, 1};
  spec.degree = 2;
  spec.max_terms = 10;
  NonlinearFitOptions o;
  o.starts = 2;
  o.init_samples = 2;
  o.estimate_initial_state = true;
  const NarxFit fit = FitNarx(spec, {u}, {y}, o);
  REQUIRE(fit.status != SolverStatus::kFailed);
  CHECK(fit.selection.kept >= 6);
  CHECK(fit.final_cost <= fit.selection_free_run_cost);
  CHECK(fit.fit_percent[0] > 95.0);
  CHECK(fit.starts.size() == 2);
}

TEST_CASE("NARX specs and models out of range are refused with the place named", "[identification][narx]") {
  NarxSpec spec;
  spec.degree = 0;
  CHECK_THROWS_WITH(ValidateNarxSpec(spec, "here"), Catch::Contains("here: degree = 0"));
  spec.degree = 2;
  spec.max_terms = 100;
  CHECK_THROWS_WITH(ValidateNarxSpec(spec, "here"), Catch::Contains("max_terms = 100, expected 1..15"));
  spec.max_terms = 3;
  spec.orders.ny = 17;
  CHECK_THROWS_WITH(ValidateNarxSpec(spec, "here"), Catch::Contains("ny = 17"));
  NarxModel m = TrueModel();
  m.terms[4] = {2, 0};
  CHECK_THROWS_WITH(ValidateNarxModel(m, "model"), Catch::Contains("term 4: regressor indices must be sorted"));
  m = TrueModel();
  m.theta.pop_back();
  CHECK_THROWS_WITH(ValidateNarxModel(m, "model"), Catch::Contains("5 coefficients for 6 terms"));
}

}  // namespace
}  // namespace derrick::identification

namespace derrick::identification {
namespace {

double ErrorPercentOfRms(const std::vector<double>& y_hat, const std::vector<double>& y) {
  double e = 0.0, p = 0.0;
  for (size_t t = 0; t < y.size(); ++t) e += (y_hat[t] - y[t]) * (y_hat[t] - y[t]), p += y[t] * y[t];
  return 100.0 * std::sqrt(e / p);
}

// The Duffing case, shortened (3000 samples instead of the benchmark's 100 000): the cubic
// spring sits inside the oscillator's feedback loop, so the NARX model, whose past outputs enter its
// polynomial, reproduces the validation record (other multisine phases) in free run; a Hammerstein–
// Wiener model, whose nonlinearities act on the input or the output only, cannot.
TEST_CASE("A NARX model reproduces a Duffing oscillator in free run, a Hammerstein-Wiener model does not",
          "[identification][narx]") {
  DuffingSpec spec;
  spec.samples = 3000;
  spec.noise = 0.01;
  spec.seed = 1;
  const DuffingRecord est = SimulateDuffing(spec);
  spec.seed = 2;
  const DuffingRecord val = SimulateDuffing(spec);
  NarxSpec ns;
  ns.orders = {2, 2, 1};
  ns.degree = 3;
  ns.max_terms = 20;
  ns.sample_time = spec.sample_time;
  NonlinearFitOptions o;
  o.starts = 1;
  const NarxFit narx = FitNarx(ns, {est.u}, {est.y}, o);
  const double narx_error = ErrorPercentOfRms(Simulate(narx.model, val.u), val.y_clean);
  // A cubic term of the past output is what carries k3·x³.
  bool cubic_in_y = false;
  for (const NarxTerm& t : narx.model.terms) cubic_in_y = cubic_in_y || t == NarxTerm{0, 0, 0};
  CHECK(cubic_in_y);
  HammersteinWienerSpec hs;
  hs.input = ParseNonlinearity("poly(3)");
  hs.output = ParseNonlinearity("poly(3)");
  hs.orders = {2, 2, 1};
  hs.sample_time = spec.sample_time;
  o.starts = 2;
  const HammersteinWienerFit hw = FitHammersteinWiener(hs, {est.u}, {est.y}, o);
  const double hw_error = ErrorPercentOfRms(Simulate(hw.model, val.u), val.y_clean);
  INFO("NARX " << narx_error << " %, HW " << hw_error << " % of the output RMS");
  CHECK(narx_error < 2.0);
  CHECK(hw_error > 10.0 * narx_error);
}

TEST_CASE("The Duffing generator refuses a band beyond Nyquist and non-positive parameters", "[identification][narx]") {
  DuffingSpec s;
  s.f_high = 6.0;  // Nyquist is 5 Hz at 0.1 s
  CHECK_THROWS_WITH(SimulateDuffing(s), Catch::Contains("Nyquist"));
  s = DuffingSpec{};
  s.mass = 0.0;
  CHECK_THROWS_WITH(SimulateDuffing(s), Catch::Contains("mass must be > 0"));
}

}  // namespace
}  // namespace derrick::identification

namespace derrick::identification {
namespace {

// The linearised standard deviations s·√((JᵀJ)⁻¹)_ii of a NARX fit against the spread of the
// estimates over 40 noise realisations (the grey-box fit's check, greybox_fit_test.cc).
TEST_CASE("NARX coefficient standard deviations match the Monte-Carlo spread of repeated noisy fits",
          "[identification][narx]") {
  const NarxModel truth = TrueModel();
  const std::vector<double> u = UniformInput(1000, 5);
  const std::vector<double> clean = SimulateWithEquationNoise(truth, u, 0.0, 1);
  NonlinearFitOptions o;
  o.starts = 1;
  const int runs = 40;
  std::vector<std::vector<double>> estimates(truth.terms.size());
  std::vector<double> predicted(truth.terms.size(), 0.0);
  for (int r = 0; r < runs; ++r) {
    const std::vector<double> y = WithOutputNoise(clean, 0.02, 100 + r);
    const NarxFit fit = FitNarx(truth, {u}, {y}, o);
    REQUIRE(fit.uncertainty.standard_deviations.size() == truth.terms.size());
    CHECK(fit.uncertainty.names[4] == "y(t-1)*u(t-1)");
    for (size_t i = 0; i < truth.terms.size(); ++i) {
      estimates[i].push_back(fit.model.theta[i]);
      predicted[i] += fit.uncertainty.standard_deviations[i] / runs;
    }
  }
  for (size_t i = 0; i < truth.terms.size(); ++i) {
    double mean = 0.0, var = 0.0;
    for (double v : estimates[i]) mean += v / runs;
    for (double v : estimates[i]) var += (v - mean) * (v - mean) / (runs - 1);
    INFO(ToString(truth.terms[i], truth.orders) << ": spread " << std::sqrt(var) << ", linearised " << predicted[i]);
    CHECK(std::sqrt(var) / predicted[i] > 0.6);
    CHECK(std::sqrt(var) / predicted[i] < 1.6);
  }
}

}  // namespace
}  // namespace derrick::identification
