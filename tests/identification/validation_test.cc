// compare's fit percentage and resid's correlation tests: hand-computed values, white noise that
// must pass, coloured residuals and missing dynamics that must be flagged, and the whole chain on
// a fitted model.

#include <cmath>
#include <random>
#include <vector>

#include "derrick/identification/oe_fit.h"
#include "derrick/identification/validation.h"
#include "derrick/input_error.h"

#include "support/test_signals.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

using testing::GaussianNoise;
using testing::RandomBinary;

std::vector<double> RandomSigns(int n, unsigned seed) {
  std::mt19937 g(seed);
  std::vector<double> u(static_cast<size_t>(n));
  for (double& v : u) v = (g() >> 31) != 0u ? 1.0 : -1.0;
  return u;
}

TEST_CASE("Fit percent and RMS error of a hand-computed 3-sample example", "[identification][validation]") {
  // y = (1, 2, 3), ŷ = (1, 2, 4): ‖y − ŷ‖ = 1, ȳ = 2, ‖y − ȳ‖ = √2, fit = 100·(1 − 1/√2).
  const std::vector<double> y{1.0, 2.0, 3.0}, yhat{1.0, 2.0, 4.0};
  CHECK(FitPercent(y, yhat) == Approx(29.289321881345254).epsilon(1e-14));
  CHECK(RmsError(y, yhat) == Approx(std::sqrt(1.0 / 3.0)).epsilon(1e-14));
  // skip = 1: y = (2, 3), ŷ = (2, 4), ȳ = 2.5, ‖y − ȳ‖ = √0.5: fit = 100·(1 − √2), worse than the mean.
  CHECK(FitPercent(y, yhat, 1) == Approx(100.0 * (1.0 - std::sqrt(2.0))).epsilon(1e-14));
  CHECK(RmsError(y, yhat, 1) == Approx(std::sqrt(0.5)).epsilon(1e-14));
  CHECK(FitPercent(y, y) == 100.0);
  CHECK(FitPercent(y, {2.0, 2.0, 2.0}) == Approx(0.0).margin(1e-12));  // the mean explains nothing
}

TEST_CASE("Fit percent and RMS error reject what they cannot measure", "[identification][validation][errors]") {
  const std::vector<double> y{1.0, 2.0, 3.0};
  CHECK_THROWS_AS(FitPercent(y, {1.0, 2.0}), InputError);
  CHECK_THROWS_AS(FitPercent({2.0, 2.0, 2.0}, y), InputError);  // constant measurement: fit undefined
  CHECK_THROWS_AS(FitPercent(y, y, 3), InputError);
  CHECK_THROWS_AS(RmsError(y, {1.0, NAN, 3.0}), InputError);
}

TEST_CASE("White noise passes the 99 % autocorrelation and cross-correlation tests", "[identification][validation]") {
  constexpr int kN = 10000, kLags = 100;
  const std::vector<double> e = GaussianNoise(kN, 0.3, 1);
  const CorrelationTest auto_test = ResidualAutocorrelation(e, kLags);
  REQUIRE(auto_test.values.size() == kLags + 1);
  CHECK(auto_test.lags.front() == 0.0);
  CHECK(auto_test.lags.back() == kLags);
  CHECK(auto_test.values[0] == 1.0);
  CHECK(auto_test.bound == Approx(2.576 / 100.0));
  // 1 % of 100 lags fall outside by chance, about Poisson(1): this seed gives 1; 3 leaves a margin
  // of 2 (P(≥ 4) ≈ 2 % for an exact test).
  INFO("autocorrelation lags outside: " << auto_test.outside);
  CHECK(auto_test.outside <= 3);
  // The band is calibrated, not merely wide: pooled over 20 seeds (2000 lags, 20 expected outside,
  // standard deviation 4.5) the count stays within 20 ± 10. Seeds 1…20 give 22.
  int pooled = 0;
  for (unsigned seed = 1; seed <= 20; ++seed)
    pooled += ResidualAutocorrelation(GaussianNoise(kN, 0.3, seed), kLags).outside;
  INFO("pooled lags outside over 20 seeds: " << pooled);
  CHECK(pooled >= 10);
  CHECK(pooled <= 30);
  // An independent white input: the 201 cross-correlation lags behave the same way (this seed: 0).
  const CorrelationTest cross = InputResidualCrossCorrelation(RandomSigns(kN, 77), e, kLags);
  REQUIRE(cross.values.size() == 2 * kLags + 1);
  CHECK(cross.lags.front() == -kLags);
  INFO("cross-correlation lags outside: " << cross.outside);
  CHECK(cross.outside <= 6);
}

TEST_CASE("A coloured residual and missing dynamics are flagged", "[identification][validation]") {
  constexpr int kN = 5000;
  const std::vector<double> w = GaussianNoise(kN, 1.0, 5);
  // AR(1), e(t) = 0.5·e(t−1) + w(t): ρ(τ) = 0.5^τ, so lags 1…6 are far outside ±0.036.
  std::vector<double> e(kN);
  for (int t = 0; t < kN; ++t) e[t] = (t > 0 ? 0.5 * e[t - 1] : 0.0) + w[t];
  const CorrelationTest coloured = ResidualAutocorrelation(e, 25);
  CHECK(coloured.values[1] == Approx(0.5).margin(4.0 / std::sqrt(kN)));
  CHECK(coloured.values[2] == Approx(0.25).margin(4.0 / std::sqrt(kN)));
  CHECK(coloured.outside >= 5);
  // A residual that still contains 0.3·u(t − 2): the cross-correlation peaks at lag +2 (past input),
  // at 0.3/√(1 + 0.09) ≈ 0.29, and not at −2.
  const std::vector<double> u = RandomSigns(kN, 6);
  std::vector<double> leaky = w;
  for (int t = 2; t < kN; ++t) leaky[t] += 0.3 * u[t - 2];
  const CorrelationTest cross = InputResidualCrossCorrelation(u, leaky, 10);
  const auto at = [&](int lag) { return cross.values[static_cast<size_t>(lag + 10)]; };
  CHECK(at(2) == Approx(0.3 / std::sqrt(1.09)).margin(4.0 / std::sqrt(kN)));
  CHECK(std::abs(at(-2)) < cross.bound);
  CHECK(cross.outside >= 1);
}

TEST_CASE("compare and resid on an OE fit: the right order passes, too low an order is flagged",
          "[identification][validation]") {
  OeModel truth;
  truth.orders = {2, 2, 1};
  truth.b = {1.0, 0.5};
  truth.f = {-1.5, 0.7};
  truth.sample_time = 1.0;
  const std::vector<double> u = RandomSigns(3000, 8);
  std::vector<double> y = SimulateModel(truth, u);
  const std::vector<double> noise = GaussianNoise(y.size(), 0.3, 9);
  for (size_t t = 0; t < y.size(); ++t) y[t] += noise[t];
  const auto residual = [&](const OeModel& m) {
    const std::vector<double> yhat = SimulateModel(m, u);
    std::vector<double> e(y.size());
    for (size_t t = 0; t < e.size(); ++t) e[t] = y[t] - yhat[t];
    return e;
  };
  const OeFitResult right = FitOe(truth.orders, {{u, y}}, 1.0);
  const std::vector<double> e_right = residual(right.model);
  INFO("fit % of OE(2,2,1): " << FitPercent(y, SimulateModel(right.model, u)));
  CHECK(ResidualAutocorrelation(e_right).outside <= 2);
  CHECK(InputResidualCrossCorrelation(u, e_right).outside <= 2);
  const OeFitResult low = FitOe({1, 1, 1}, {{u, y}}, 1.0);
  const std::vector<double> e_low = residual(low.model);
  CHECK(FitPercent(y, SimulateModel(low.model, u)) < FitPercent(y, SimulateModel(right.model, u)) - 10.0);
  CHECK(InputResidualCrossCorrelation(u, e_low).outside >= 5);
}

TEST_CASE("Correlation tests reject what they cannot normalise", "[identification][validation][errors]") {
  CHECK_THROWS_AS(ResidualAutocorrelation(std::vector<double>(50, 0.0)), InputError);
  CHECK_THROWS_AS(ResidualAutocorrelation({1.0, -1.0, 1.0}, 3), InputError);  // max_lag ≥ N
  CHECK_THROWS_AS(ResidualAutocorrelation({1.0, -1.0, 1.0}, 0), InputError);
  CHECK_THROWS_AS(InputResidualCrossCorrelation({1.0, 2.0}, {1.0, 2.0, 3.0}, 1), InputError);
  CHECK_THROWS_AS(InputResidualCrossCorrelation(std::vector<double>(30, 0.0), std::vector<double>(30, 1.0), 5),
                  InputError);
}

}  // namespace
}  // namespace derrick::identification
