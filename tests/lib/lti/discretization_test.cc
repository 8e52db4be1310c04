// derrick::lti c2d: zero-order hold against its analytic results (pole e^{−ah}, DC gain, the
// discretised integrator and double integrator), Tustin against the bilinear formula.

#include <cmath>
#include <complex>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/lti/discretization.h"
#include "derrick/lti/state_space.h"
#include "derrick/lti/transfer_function.h"

namespace derrick::lti {
namespace {

using C = std::complex<double>;

TEST_CASE("ZOH of b/(s + a): pole exp(-a h), DC gain b/a, the analytic (1 - e^{-ah}) numerator", "[lti]") {
  const double a = 3.0, b = 6.0, h = 0.05;
  const TransferFunction g(Coefficients({b}), Coefficients({1.0, a}));
  const TransferFunction gd = C2dZoh(g, h);
  CHECK(gd.sample_time() == h);
  const TransferFunction n = gd.Normalized();
  REQUIRE(n.denominator().size() == 2);
  REQUIRE(n.numerator().size() == 1);
  // Padé scaling and squaring is accurate to a few ulps for this 2x2 exponential.
  CHECK(n.denominator()(1) == Approx(-std::exp(-a * h)).epsilon(1e-13));
  CHECK(n.numerator()(0) == Approx(b / a * (1.0 - std::exp(-a * h))).epsilon(1e-12));
  CHECK(gd.DcGain() == Approx(b / a).epsilon(1e-12));
  const Eigen::VectorXcd p = gd.Poles();
  REQUIRE(p.size() == 1);
  CHECK(std::abs(p(0) - std::exp(-a * h)) < 1e-14);

  // The state-space route gives the same Ad, Bd.
  const StateSpace<double> sd = C2dZoh(Realize(g), h);
  CHECK(sd.a(0, 0) == Approx(std::exp(-a * h)).epsilon(1e-14));
  CHECK(sd.b(0) == Approx((1.0 - std::exp(-a * h)) / a).epsilon(1e-13));
  CHECK(DcGain(sd) == Approx(b / a).epsilon(1e-12));
}

TEST_CASE("ZOH of 1/s is h/(z - 1) and of 1/s^2 is h^2 (z + 1) / (2 (z - 1)^2)", "[lti]") {
  const double h = 0.01;
  const TransferFunction i1 = C2dZoh(TransferFunction(Coefficients({1.0}), Coefficients({1.0, 0.0})), h).Normalized();
  REQUIRE(i1.numerator().size() == 1);
  CHECK(i1.numerator()(0) == Approx(h).epsilon(1e-13));
  CHECK(i1.denominator()(1) == Approx(-1.0).epsilon(1e-15));
  const TransferFunction i2 =
      C2dZoh(TransferFunction(Coefficients({1.0}), Coefficients({1.0, 0.0, 0.0})), h).Normalized();
  REQUIRE(i2.numerator().size() == 2);
  CHECK(i2.numerator()(0) == Approx(h * h / 2).epsilon(1e-12));
  CHECK(i2.numerator()(1) == Approx(h * h / 2).epsilon(1e-12));
  CHECK(i2.denominator()(1) == Approx(-2.0).epsilon(1e-15));
  CHECK(i2.denominator()(2) == Approx(1.0).epsilon(1e-15));
}

TEST_CASE("Tustin of a/(s + a) is the bilinear formula a h (z + 1) / ((2 + a h) z - (2 - a h))", "[lti]") {
  const double a = 4.0, h = 0.02;
  const TransferFunction gd = C2dTustin(TransferFunction(Coefficients({a}), Coefficients({1.0, a})), h).Normalized();
  const double lead = 2.0 + a * h;
  REQUIRE(gd.numerator().size() == 2);
  CHECK(gd.numerator()(0) == Approx(a * h / lead).epsilon(1e-14));
  CHECK(gd.numerator()(1) == Approx(a * h / lead).epsilon(1e-14));
  CHECK(gd.denominator()(1) == Approx(-(2.0 - a * h) / lead).epsilon(1e-14));
  // Pole (α + p)/(α − p) with α = 2/h, p = −a; DC gain preserved.
  CHECK(std::abs(gd.Poles()(0) - (2.0 / h - a) / (2.0 / h + a)) < 1e-14);
  CHECK(gd.DcGain() == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("Tustin with prewarping matches the continuous response exactly at the prewarp frequency", "[lti]") {
  // A lightly damped resonance at 40 rad/s sampled at 20 Hz: without prewarping its peak moves.
  const double wn = 40.0, h = 0.05, zeta = 0.05;
  const TransferFunction g(Coefficients({wn * wn}), Coefficients({1.0, 2 * zeta * wn, wn * wn}));
  const TransferFunction warped = C2dTustin(g, h, wn);
  CHECK(std::abs(warped.FrequencyResponseAt(wn) - g.FrequencyResponseAt(wn)) < 1e-10 * std::abs(g.FrequencyResponseAt(wn)));
  const TransferFunction plain = C2dTustin(g, h);
  CHECK(std::abs(plain.FrequencyResponseAt(wn) - g.FrequencyResponseAt(wn)) > 0.1 * std::abs(g.FrequencyResponseAt(wn)));
  // Every z: G(α (z − 1)/(z + 1)) = Gd(z), the defining identity.
  const double alpha = TustinScale(h, wn);
  for (const C z : {C(0.3, 0.4), C(-0.7, 0.1), C(1.5, -2.0)}) {
    CHECK(std::abs(warped.Evaluate(z) - g.Evaluate(alpha * (z - 1.0) / (z + 1.0))) < 1e-12 * std::abs(warped.Evaluate(z)));
  }
}

TEST_CASE("Tustin on the state space has the transfer function of Tustin on the polynomials", "[lti]") {
  // A third-order controller with an integrator, like the loop-shaping compensators.
  const TransferFunction k(Coefficients({5.0, 2.0, 0.3}), Coefficients({1.0, 12.0, 20.0, 0.0}));
  const double h = 1e-2;
  const TransferFunction poly = C2dTustin(k, h);
  const StateSpace<double> ss = C2dTustin(Realize(k), h);
  CHECK(ss.sample_time == h);
  for (const C z : {C(0.9, 0.2), C(-0.5, 0.5), C(0.0, 1.0), C(2.0, 0.1)}) {
    CHECK(std::abs(Evaluate(ss, z) - poly.Evaluate(z)) < 1e-11 * std::abs(poly.Evaluate(z)));
  }
}

TEST_CASE("c2d rejects a discrete system, a bad sample time and a prewarp above Nyquist", "[lti]") {
  const TransferFunction g(Coefficients({1.0}), Coefficients({1.0, 1.0}));
  CHECK_THROWS_AS(C2dZoh(g, 0.0), InputError);
  CHECK_THROWS_AS(C2dTustin(g, -1.0), InputError);
  CHECK_THROWS_AS(C2dZoh(C2dZoh(g, 0.1), 0.1), InputError);
  CHECK_THROWS_AS(C2dTustin(g, 0.1, M_PI / 0.1), InputError);
  CHECK_THROWS_AS(C2dTustin(Realize(g), 0.1, -2.0), InputError);
  // A pole exactly at s = α = 2/h maps to z = ∞.
  CHECK_THROWS_AS(C2dTustin(TransferFunction(Coefficients({1.0}), Coefficients({1.0, -20.0})), 0.1), InputError);
}

}  // namespace
}  // namespace derrick::lti
