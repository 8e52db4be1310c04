// The denominator helpers every fit shares (denominator.h): the Schur–Cohn test against the unit
// circle, reflection, the stabilised start, and the order bound that is a programmer's error.

#include "derrick/identification/denominator.h"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "derrick/check.h"
#include "derrick/input_error.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

double MaxPoleRadius(const std::vector<double>& f) { return OePoles(f).cwiseAbs().maxCoeff(); }

TEST_CASE("Reflection z -> 1/conj(z) stabilises F and the Schur-Cohn test sees the unit circle exactly",
          "[identification][stability]") {
  // (z − 2)(z − 0.5) → (z − 0.5)²
  const std::vector<double> reflected = ReflectUnstablePoles({-2.5, 1.0});
  REQUIRE(reflected.size() == 2);
  CHECK(reflected[0] == Approx(-1.0).margin(1e-12));
  CHECK(reflected[1] == Approx(0.25).margin(1e-12));
  // A pair 1.25·e^{±iπ/3} → 0.8·e^{±iπ/3}: z² − 2·0.8·cos(π/3)·z + 0.64.
  const double r = 1.25, c = std::cos(M_PI / 3.0);
  const std::vector<double> pair = ReflectUnstablePoles({-2.0 * r * c, r * r});
  CHECK(pair[0] == Approx(-2.0 * 0.8 * c).margin(1e-12));
  CHECK(pair[1] == Approx(0.64).margin(1e-12));
  CHECK(IsStableDenominator(pair));
  // Stable input comes back unchanged, bit for bit.
  CHECK(ReflectUnstablePoles({-1.5, 0.7}) == std::vector<double>{-1.5, 0.7});
  CHECK(IsStableDenominator({}));
  CHECK(IsStableDenominator({-0.999999}));
  CHECK_FALSE(IsStableDenominator({-1.0}));                 // z = 1, an integrator
  CHECK_FALSE(IsStableDenominator({-2.0, 1.0}));            // a double pole at z = 1
  CHECK(IsStableDenominator({-1.984285450, 0.984304479}));  // STF1-C1 at Ts = 10 s, poles at 0.9987 and 0.9856
  CHECK_FALSE(IsStableDenominator({-1.984285450, 0.9843044790 + 0.0157}));  // pushed just outside
}

TEST_CASE("A stabilised start reflects the poles on or outside the circle, no farther out than its radius",
          "[identification][stability]") {
  // (z − 2)(z − 0.998): the unstable pole reflects to 0.5, the stable 0.998 stays although it is
  // beyond 0.995 (the block-oriented fits' radius): only a pole that has to move is capped.
  const std::vector<double> f = {-2.998, 2.0 * 0.998};
  const std::vector<double> g = StabilizeDenominator(f, 0.995);
  REQUIRE(g.size() == 2);
  CHECK(g[0] == Approx(-(0.5 + 0.998)).margin(1e-12));
  CHECK(g[1] == Approx(0.5 * 0.998).margin(1e-12));
  // (z − 1.001): its reflection 1/1.001 lies beyond the radius, so it lands on it.
  const std::vector<double> near = StabilizeDenominator({-1.001}, 0.995);
  CHECK(near[0] == Approx(-0.995).margin(1e-12));
  // A pole exactly on the circle (an integrator) is moved to the radius as well.
  CHECK(StabilizeDenominator({-1.0}, 1.0 - 1e-9)[0] == Approx(-(1.0 - 1e-9)).margin(1e-15));
  CHECK(IsStableDenominator(StabilizeDenominator({-1.0}, 1.0 - 1e-9)));
  // A complex pair 1.25·e^{±iπ/3} keeps its angle; stable input comes back bit for bit.
  const double c = std::cos(M_PI / 3.0);
  const std::vector<double> pair = StabilizeDenominator({-2.0 * 1.25 * c, 1.25 * 1.25}, 0.995);
  CHECK(MaxPoleRadius(pair) == Approx(0.8).margin(1e-12));
  CHECK(std::abs(std::arg(OePoles(pair)(0))) == Approx(M_PI / 3.0).margin(1e-12));
  CHECK(StabilizeDenominator({-1.5, 0.7}, 0.995) == std::vector<double>{-1.5, 0.7});
  CHECK(StabilizeDenominator({}, 0.995).empty());
  // With a max_radius (the OE fit's), a stable pole beyond it is pulled in too; without, it stays.
  const double r = 1.0 - 1e-9;
  CHECK(StabilizeDenominator({-(1.0 - 1e-12)}, r, r)[0] == Approx(-r).margin(1e-15));
  CHECK(StabilizeDenominator({-(1.0 - 1e-12)}, r) == std::vector<double>{-(1.0 - 1e-12)});
}

TEST_CASE("An order beyond ValidateOeOrders' bound is an internal error, not bad input", "[identification][stability]") {
  // Every front door validates nf <= 50 first; a longer F reaching the test is derrick's bug, which
  // no handler of bad input may take for the user's.
  static_assert(std::is_base_of_v<std::logic_error, InternalError>);
  static_assert(!std::is_base_of_v<InputError, InternalError>);
  const std::vector<double> f(51, 0.0);
  CHECK_THROWS_AS(IsStableDenominator(f), InternalError);
  CHECK_THROWS_WITH(IsStableDenominator(f), Catch::Contains("denominator.cc:") && Catch::Contains("nf = 51"));
  CHECK(IsStableDenominator(std::vector<double>(50, 0.0)));  // 50 poles at 0: the largest order admitted
}

}  // namespace
}  // namespace derrick::identification
