// NARX lag selection by the free-run BIC (narx_order_selection.h): on records of a simulated NARX
// of known lag, the true lag wins; a longer lag fits the estimation record no worse but pays its
// parameters; bad lag lists are refused.

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/narx_order_selection.h"
#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

// y(t) = 0.5 y(t−1) − 0.3 y(t−2) + 0.8 u(t−1) + 0.2 u(t−2) − 0.1 y(t−1)², from a seeded random
// input, with output noise: lag 2 is the truth.
void Simulate(unsigned seed, std::vector<double>& u, std::vector<double>& y) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> input(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const int n = 600;
  u.assign(n, 0.0);
  y.assign(n, 0.0);
  std::vector<double> clean(n, 0.0);
  for (int t = 0; t < n; ++t) u[t] = input(gen);
  for (int t = 2; t < n; ++t) {
    clean[t] = 0.5 * clean[t - 1] - 0.3 * clean[t - 2] + 0.8 * u[t - 1] + 0.2 * u[t - 2] - 0.1 * clean[t - 1] * clean[t - 1];
  }
  for (int t = 0; t < n; ++t) y[t] = clean[t] + noise(gen);
}

TEST_CASE("NARX lags by the free-run BIC: the true lag of a simulated NARX wins", "[identification][narx]") {
  std::vector<double> u, y;
  Simulate(3, u, y);
  NarxSpec spec;
  spec.orders.nk = 1;
  spec.degree = 2;
  spec.max_terms = 10;
  spec.sample_time = 1.0;
  NonlinearFitOptions o;
  o.max_iterations = 50;
  const NarxOrderSelection s = SelectNarxOrder(spec, {1, 2, 3, 4}, {u}, {y}, o);
  REQUIRE(s.candidates.size() == 4);
  CHECK(s.chosen_lag == 2);
  // Lag 1 cannot represent the second-order dynamics: a much larger free-run error.
  CHECK(s.candidates[0].cost > 10.0 * s.candidates[1].cost);
  // The chosen fit is lag 2's.
  CHECK(s.fit.model.orders.ny == 2);
  CHECK(s.fit.model.orders.nu == 2);
  for (const NarxOrderCandidate& c : s.candidates) {
    INFO("lag " << c.lag << ": " << c.terms << " terms, SSE " << c.cost << ", BIC " << c.bic);
    CHECK(c.bic >= s.candidates[1].bic);
    // The penalty: k = the terms (no initial states estimated here).
    CHECK(c.parameters == c.terms);
  }
}

TEST_CASE("NARX lags: an empty or non-positive lag list is refused", "[identification][narx]") {
  std::vector<double> u, y;
  Simulate(4, u, y);
  NarxSpec spec;
  spec.sample_time = 1.0;
  CHECK_THROWS_AS(SelectNarxOrder(spec, {}, {u}, {y}, {}), InputError);
  CHECK_THROWS_WITH(SelectNarxOrder(spec, {2, 0}, {u}, {y}, {}), Catch::Matchers::Contains(">= 1"));
}

}  // namespace
}  // namespace derrick::identification
