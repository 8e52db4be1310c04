#pragma once

// Checks that the derivatives a model produces with ceres::Jet agree with central differences of
// the same code evaluated in double. One helper serves every model test (DESIGN.md §7).

#include <cmath>
#include <vector>

#include <ceres/jet.h>
#include <catch2/catch.hpp>

namespace derrick::testing {

/// f: a generic callable (auto-typed scalar) mapping std::vector<S> inputs to std::vector<S> outputs.
/// Compares the Jacobian from Jets at x0 with central differences (step h·max(1,|x|)). The
/// tolerance is relative to the column scale: central differences are accurate to O(h²) in the
/// smooth region, so rel_tol = 1e-6 leaves a wide margin for h = 1e-6 in double.
template <int N, class F>
void CheckJetAgainstCentralDifferences(F f, const std::vector<double>& x0, double rel_tol = 1e-6, double h = 1e-6) {
  using Jet = ceres::Jet<double, N>;
  REQUIRE(static_cast<int>(x0.size()) == N);
  std::vector<Jet> xj(N);
  for (int i = 0; i < N; ++i) xj[i] = Jet(x0[i], i);
  const std::vector<Jet> yj = f(xj);
  for (int i = 0; i < N; ++i) {
    const double step = h * std::max(1.0, std::abs(x0[i]));
    std::vector<double> xp = x0, xm = x0;
    xp[i] += step;
    xm[i] -= step;
    const std::vector<double> yp = f(xp), ym = f(xm);
    REQUIRE(yp.size() == yj.size());
    for (size_t o = 0; o < yj.size(); ++o) {
      const double numeric = (yp[o] - ym[o]) / (2.0 * step);
      const double analytic = yj[o].v[i];
      const double scale = std::max({1.0, std::abs(numeric), std::abs(analytic)});
      INFO("output " << o << " wrt input " << i << ": jet " << analytic << " vs central " << numeric);
      CHECK(std::abs(numeric - analytic) <= rel_tol * scale + 1e-9 * std::abs(yj[o].a));
    }
  }
}

}  // namespace derrick::testing
