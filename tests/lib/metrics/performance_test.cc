// (5.83)–(5.87) performance measures against analytic integrals.

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/metrics/performance.h"

namespace derrick::metrics {
namespace {

TEST_CASE("(5.83)-(5.87) for e = exp(-t) and tau = 2 over [0, 5]", "[metrics]") {
  const double h = 1e-4;
  std::vector<double> t, e, u;
  for (int k = 0; k < 50000; ++k) {
    t.push_back(k * h);
    e.push_back(std::exp(-k * h));
    u.push_back(2.0);
  }
  const Performance p = ComputePerformance(t, e, u);
  const double T = 5.0, q = std::exp(-T);
  // Analytic integrals over [0, T]; the rectangle rule with h = 1e-4 is accurate to ≈ h/2·|e(0)|.
  CHECK(p.ise == Approx(0.5 * (1 - q * q)).margin(1e-4));
  CHECK(p.iae == Approx(1 - q).margin(1e-4));
  CHECK(p.itae == Approx(1 - (1 + T) * q).margin(1e-4));
  CHECK(p.rmse == Approx(std::sqrt(0.5 * (1 - q * q) / T)).margin(1e-4));
  CHECK(p.rms_effort == Approx(2.0).epsilon(1e-12));
  CHECK(p.duration == Approx(T));
}

TEST_CASE("metrics refuse mismatched or non-uniform samples", "[metrics][errors]") {
  CHECK_THROWS_AS(ComputePerformance({0, 1}, {0}, {}), InputError);
  CHECK_THROWS_AS(ComputePerformance({0, 1, 3}, {0, 0, 0}, {}), InputError);
  CHECK_THROWS_AS(ComputePerformance({0}, {0}, {}), InputError);
}

}  // namespace
}  // namespace derrick::metrics
