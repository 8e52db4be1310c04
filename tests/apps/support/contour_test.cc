// Marching squares (support/contour.h) against fields whose level lines are known.

#include "support/contour.h"

#include <cmath>

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

TEST_CASE("the contour of a plane z = x + 2y lies on x + 2y = level, across the grid", "[app][plot]") {
  std::vector<double> x, y;
  for (int i = 0; i <= 10; ++i) x.push_back(0.1 * i), y.push_back(0.1 * i);
  std::vector<std::vector<double>> z(x.size(), std::vector<double>(y.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    for (size_t j = 0; j < y.size(); ++j) z[i][j] = x[i] + 2.0 * y[j];
  }
  const PlotSeries c = ContourLine(x, y, z, 1.3, "z = 1.3");
  REQUIRE(c.x.size() == c.y.size());
  int points = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (size_t k = 0; k < c.x.size(); ++k) {
    if (std::isnan(c.x[k])) continue;  // a break between segments
    CHECK(c.x[k] + 2.0 * c.y[k] == Approx(1.3).epsilon(1e-12));  // linear interpolation is exact on a plane
    lo = std::min(lo, c.x[k]), hi = std::max(hi, c.x[k]);
    ++points;
  }
  CHECK(points > 10);
  CHECK(lo == Approx(0.0).margin(1e-12));  // from the left edge (y = 0.65) ...
  CHECK(hi == Approx(1.0).margin(1e-12));  // ... to the right edge (y = 0.15)
  CHECK(ContourLine(x, y, z, 5.0, "outside").x.empty());
}

TEST_CASE("round contour levels are 1, 2 or 5 times a power of ten apart, inside the field's range", "[app][plot]") {
  const std::vector<std::vector<double>> z = {{3.0, 47.0}, {12.0, 28.0}};
  // A range of 44 in about 4 steps: 11 rounds up to 20, so the levels inside (3, 47) are 20 and 40.
  CHECK(RoundLevels(z, 4) == std::vector<double>{20.0, 40.0});
  // In about 10 steps: 4.4 rounds up to 5.
  CHECK(RoundLevels(z, 10) == std::vector<double>{5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0});
}

}  // namespace
}  // namespace derrick::app
