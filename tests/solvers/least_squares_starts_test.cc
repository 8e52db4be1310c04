// Multi-start least squares (solvers/least_squares_starts.h) and its start points
// (solvers/start_points.h). The points are a Halton sequence, checked against its radical inverses
// written out by hand; the multi-start is checked on a double well whose two minima are known in
// closed form, from a start in the worse basin.

#include <cmath>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/least_squares_starts.h"
#include "derrick/solvers/residual_model.h"
#include "derrick/solvers/start_points.h"

#include <catch2/catch.hpp>

namespace derrick::solvers {
namespace {

TEST_CASE("Spread start points are the Halton sequence mapped onto each parameter's bounds", "[solvers][starts]") {
  const std::vector<BoundedParameter> params = {{"a", 0.0, -1.0, 1.0, 1.0}, {"b", 5.0, 0.0, 9.0, 1.0}, {"c", 0.0, 0.0, 1.0, 1.0}};
  const std::vector<std::vector<double>> points = SpreadStartPoints(params, 4);
  REQUIRE(points.size() == 4);
  // Radical inverses of 1 … 4: base 2 → 1/2, 1/4, 3/4, 1/8; base 3 → 1/3, 2/3, 1/9, 4/9; base 5 → 1/5 … 4/5.
  const double base2[] = {0.5, 0.25, 0.75, 0.125}, base3[] = {1.0 / 3, 2.0 / 3, 1.0 / 9, 4.0 / 9};
  for (int k = 0; k < 4; ++k) {
    CHECK(points[k][0] == Approx(-1.0 + 2.0 * base2[k]).epsilon(1e-15));
    CHECK(points[k][1] == Approx(9.0 * base3[k]).epsilon(1e-15));
    CHECK(points[k][2] == Approx((k + 1) / 5.0).epsilon(1e-15));
  }
  CHECK(SpreadStartPoints(params, 4) == points);  // the same every call
  CHECK_THROWS_AS(SpreadStartPoints({{"free", 0.0, -1e300, 1.0, 1.0}}, 2), InputError);
}

// r = [p² − 1, √0.05·(p + 2)]: Σr² = (p² − 1)² + 0.05·(p + 2)², two minima where
// 4p(p² − 1) + 0.1(p + 2) = 0: the deeper near p = −1.02 (Σr² ≈ 0.05), the other near p = 0.97
// (≈ 0.44), the maximum between them near p = 0.05.
// Past p = 2.4 the "simulation" fails, as a diverging loop does.
struct DoubleWell {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    if (ValueOf(p[0]) > 2.4) return false;
    r[0] = p[0] * p[0] - T(1.0);
    r[1] = T(std::sqrt(0.05)) * (p[0] + T(2.0));
    return true;
  }
};

double Stationary(double p0) {  // Newton on 4p(p² − 1) + 0.1(p + 2) = 0
  double p = p0;
  for (int i = 0; i < 50; ++i) p -= (4.0 * p * (p * p - 1.0) + 0.1 * (p + 2.0)) / (12.0 * p * p - 4.0 + 0.1);
  return p;
}

TEST_CASE("Multi-start: a start in the worse basin, a spread start finds the deeper minimum", "[solvers][starts]") {
  const ResidualModelOf<DoubleWell> model(DoubleWell{}, 1, 2);
  LeastSquaresProblem problem;
  problem.parameter_sets.push_back({"gains", {{"p", 1.5, -2.0, 2.6, 1.0}}});
  problem.blocks.push_back({"well", &model, 0, 1.0});
  LeastSquaresOptions o;
  o.max_iterations = 100;
  const LeastSquaresResult single = SolveLeastSquares(problem, o);
  REQUIRE(single.status == SolverStatus::kConverged);
  CHECK(single.parameters[0][0] == Approx(Stationary(1.0)).epsilon(1e-6));

  std::vector<int> announced;
  const MultiStartResult m = SolveLeastSquaresFromStarts(problem, o, 4, [&](int k) { announced.push_back(k); });
  CHECK(announced == std::vector<int>{0, 1, 2, 3});
  REQUIRE(m.starts.size() == 4);
  // Start 0 is the single solve, bit for bit.
  CHECK(m.starts[0].initial == std::vector<double>{1.5});
  CHECK(m.starts[0].result.final_cost == single.final_cost);
  // Halton base 2 over [−2, 2.6]: 0.3, −0.85, 1.45. From −0.85 the deeper well.
  CHECK(m.starts[1].initial[0] == Approx(0.3));
  CHECK(m.starts[2].initial[0] == Approx(-0.85));
  const double deep = Stationary(-1.0);
  const double deep_cost = std::pow(deep * deep - 1.0, 2) + 0.05 * std::pow(deep + 2.0, 2);
  CHECK(m.best.final_cost == Approx(deep_cost).epsilon(1e-10));
  CHECK(m.best.parameters[0][0] == Approx(deep).epsilon(1e-6));
  CHECK(m.best_start == 2);
  CHECK(m.best.final_cost == m.starts[m.best_start].result.final_cost);
  for (const StartOutcome& s : m.starts) {
    if (s.solved) CHECK(m.best.final_cost <= s.result.final_cost);
  }

  SECTION("a spread start that cannot be simulated is reported and skipped") {
    // Halton base 2, index 3 → 0.75 of [−2, 2.6]: 1.45; index 1 over [2.0, 2.6] → 2.3, then 2.15, 2.45 (> 2.4).
    LeastSquaresProblem narrow = problem;
    narrow.parameter_sets[0].parameters[0] = {"p", 2.2, 2.0, 2.6, 1.0};
    const MultiStartResult n = SolveLeastSquaresFromStarts(narrow, o, 4);
    REQUIRE(n.starts.size() == 4);
    CHECK(n.starts[3].initial[0] == Approx(2.45));
    CHECK_FALSE(n.starts[3].solved);
    CHECK_THAT(n.starts[3].note, Catch::Contains("cannot be simulated"));
    CHECK(n.starts[0].solved);
    CHECK(n.best.final_cost <= n.starts[0].result.final_cost);
  }
  SECTION("start 0 that cannot be simulated is an InputError, as a single solve") {
    LeastSquaresProblem bad = problem;
    bad.parameter_sets[0].parameters[0].initial = 2.5;
    CHECK_THROWS_AS(SolveLeastSquaresFromStarts(bad, o, 3), InputError);
  }
  SECTION("count below 1 and a parameter without bounds are refused") {
    CHECK_THROWS_AS(SolveLeastSquaresFromStarts(problem, o, 0), InputError);
    LeastSquaresProblem unbounded = problem;
    unbounded.parameter_sets[0].parameters[0] = {"p", 1.5, -1e300, 2.6, 1.0};
    CHECK_THROWS_AS(SolveLeastSquaresFromStarts(unbounded, o, 2), InputError);
    CHECK_NOTHROW(SolveLeastSquaresFromStarts(unbounded, o, 1));
  }
}

}  // namespace
}  // namespace derrick::solvers
