// The static nonlinearities of the block-oriented models: the text form, values against hand
// computations, Jet derivatives against central differences of the same code, the identity starts,
// and the exact affine maps that the Hammerstein–Wiener and Wiener–Hammerstein gauges rely on.

#include <cmath>
#include <type_traits>
#include <vector>

// Ceres's headers bring glog, whose CHECK macro Catch's must replace: include Ceres first.
#include <ceres/jet.h>

#include "derrick/identification/nonlinearity.h"
#include "derrick/input_error.h"
#include "support/jet_check.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

using Catch::Matchers::Contains;

// The reference values below are sums and products of a few decimals: exact to round-off.
constexpr double kExact = 1e-12;

NonlinearityStart Make(const Nonlinearity& n, std::vector<double> params) { return {n, std::move(params)}; }

double At(const NonlinearityStart& s, double x) { return s.nonlinearity.Evaluate(s.parameters.data(), x); }

// [params…, x] → [N(x)], for CheckJetAgainstCentralDifferences.
auto AsFunction(const Nonlinearity& n) {
  return [n](const auto& z) {
    using S = typename std::decay_t<decltype(z)>::value_type;
    return std::vector<S>{n.Evaluate(z.data(), z.back())};
  };
}

std::vector<double> With(std::vector<double> params, double x) {
  params.push_back(x);
  return params;
}

TEST_CASE("nonlinearity text form: round trip, aliases, and InputError for unknown names or bad sizes",
          "[identification][nonlinearity]") {
  for (const NonlinearitySpec& spec : {NonlinearitySpec{NonlinearityKind::kPiecewiseLinear, 10},
                                       NonlinearitySpec{NonlinearityKind::kSigmoidNetwork, 8},
                                       NonlinearitySpec{NonlinearityKind::kSaturation, 0},
                                       NonlinearitySpec{NonlinearityKind::kDeadZone, 0},
                                       NonlinearitySpec{NonlinearityKind::kPolynomial, 3},
                                       NonlinearitySpec{NonlinearityKind::kUnitGain, 0}}) {
    INFO(ToString(spec));
    CHECK(ParseNonlinearity(ToString(spec)) == spec);
  }
  CHECK(ToString({NonlinearityKind::kPiecewiseLinear, 10}) == "pwlinear(10)");
  CHECK(ToString({NonlinearityKind::kSigmoidNetwork, 8}) == "sigmoid(8)");
  CHECK(ToString({NonlinearityKind::kPolynomial, 3}) == "poly(3)");
  CHECK(ToString({NonlinearityKind::kUnitGain, 0}) == "unitgain");
  CHECK(ParseNonlinearity("  PWLinear( 12 ) ") == NonlinearitySpec{NonlinearityKind::kPiecewiseLinear, 12});
  CHECK(ParseNonlinearity("sigmoidnet(4)") == NonlinearitySpec{NonlinearityKind::kSigmoidNetwork, 4});
  CHECK(ParseNonlinearity("poly1d(2)") == NonlinearitySpec{NonlinearityKind::kPolynomial, 2});

  for (const char* bad : {"spline(3)", "", "pwlinear", "pwlinear()", "pwlinear(1)", "pwlinear(1001)", "pwlinear(3.5)",
                          "pwlinear(-2)", "pwlinear(10", "pwlinear(x)", "sigmoid(0)", "poly(0)", "poly(21)",
                          "saturation(2)", "unitgain(1)"}) {
    INFO("'" << bad << "'");
    CHECK_THROWS_AS(ParseNonlinearity(bad, "job.toml: output_nonlinearity"), InputError);
    CHECK_THROWS_WITH(ParseNonlinearity(bad, "job.toml: output_nonlinearity"), Contains("job.toml: output_nonlinearity"));
  }
  // Each says what is wrong: text after the parenthesis is not a missing one, and a size beyond
  // int is too large, not "not a whole number".
  CHECK_THROWS_WITH(ParseNonlinearity("pwlinear(5)x"), Contains("text after its closing parenthesis"));
  CHECK_THROWS_WITH(ParseNonlinearity("pwlinear(4294967297)"), Contains("is too large"));
  CHECK_THROWS_WITH(ParseNonlinearity("pwlinear(10"), Contains("lacks the closing parenthesis"));
  CHECK(NumParameters({NonlinearityKind::kSigmoidNetwork, 8}) == 26);
  CHECK(NumParameters({NonlinearityKind::kPolynomial, 3}) == 4);
  CHECK(NumParameters({NonlinearityKind::kSaturation, 0}) == 2);
}

TEST_CASE("piecewise-linear: interpolation, linear extrapolation, uniform and non-uniform breakpoints",
          "[identification][nonlinearity]") {
  // Uniform breakpoints (segment by arithmetic): 0, 1, 2, 3 with y = 0, 2, 1, 5.
  const NonlinearityStart uniform = Make(Nonlinearity::PiecewiseLinear({0, 1, 2, 3}), {0, 2, 1, 5});
  CHECK(At(uniform, 0.5) == Approx(1.0).margin(kExact));
  CHECK(At(uniform, 1.25) == Approx(1.75).margin(kExact));
  CHECK(At(uniform, 2.0) == Approx(1.0).margin(kExact));
  CHECK(At(uniform, -1.0) == Approx(-2.0).margin(kExact));  // first segment's slope 2
  CHECK(At(uniform, 4.0) == Approx(9.0).margin(kExact));    // last segment's slope 4
  // Non-uniform (binary search): −1, 0, 0.5, 3 with y = 1, 0, 1, 2.
  const NonlinearityStart ragged = Make(Nonlinearity::PiecewiseLinear({-1, 0, 0.5, 3}), {1, 0, 1, 2});
  CHECK(At(ragged, 0.25) == Approx(0.5).margin(kExact));
  CHECK(At(ragged, 1.75) == Approx(1.5).margin(kExact));
  CHECK(At(ragged, -2.0) == Approx(2.0).margin(kExact));
  CHECK(At(ragged, 5.0) == Approx(2.8).margin(kExact));
  CHECK(std::isfinite(At(ragged, NAN)) == false);  // NaN in, NaN out: never an out-of-range read

  CHECK_THROWS_AS(Nonlinearity::PiecewiseLinear({0.0}), InputError);
  CHECK_THROWS_AS(Nonlinearity::PiecewiseLinear({0.0, 1.0, 1.0}), InputError);
  CHECK_THROWS_AS(uniform.nonlinearity.ValidateParameters({1, 2, 3}, "test"), InputError);
}

TEST_CASE("sigmoid network, saturation, dead zone, polynomial and unit gain against hand computations",
          "[identification][nonlinearity]") {
  const NonlinearityStart sigmoid = Make(Nonlinearity::SigmoidNetwork(2, -1, 1), {0.5, -1, 2, 3, -1, -1, -0.5, 0.2});
  const auto logistic = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  const double x = 0.4;
  CHECK(At(sigmoid, x) == Approx(0.5 - x + 2 * logistic(3 * x - 1) - logistic(-0.5 * x + 0.2)).margin(kExact));
  // Far out, σ saturates at 0 or 1 and stays finite (the overflow-safe branch).
  CHECK(At(sigmoid, 400.0) == Approx(0.5 - 400 + 2 * 1 - 0).margin(1e-9));
  CHECK(At(sigmoid, -400.0) == Approx(0.5 + 400 + 0 - 1).margin(1e-9));

  const NonlinearityStart saturation = Make(Nonlinearity::Saturation(), {-0.7, 0.5});
  CHECK(At(saturation, -1.0) == -0.7);
  CHECK(At(saturation, 0.2) == 0.2);
  CHECK(At(saturation, 0.9) == 0.5);
  // Limits crossed (lo > hi) by an optimiser: min(max(x, lo), hi) = hi, continuous, no NaN.
  CHECK(At(Make(Nonlinearity::Saturation(), {0.5, -0.5}), 0.0) == -0.5);

  const NonlinearityStart dead = Make(Nonlinearity::DeadZone(), {-0.2, 0.3});
  CHECK(At(dead, 0.1) == 0.0);
  CHECK(At(dead, 1.0) == Approx(0.7).margin(kExact));
  CHECK(At(dead, -1.0) == Approx(-0.8).margin(kExact));
  // Crossed limits (lo = 0.3 > hi = −0.2): (x + 0.2) + (x − 0.3) between them, continuous at both.
  const NonlinearityStart crossed = Make(Nonlinearity::DeadZone(), {0.3, -0.2});
  CHECK(At(crossed, 0.0) == Approx(-0.1).margin(kExact));
  CHECK(At(crossed, 0.3) == Approx(0.5).margin(kExact));
  CHECK(At(crossed, -0.2) == Approx(-0.5).margin(kExact));

  const NonlinearityStart poly = Make(Nonlinearity::Polynomial(3), {1, -2, 0.5, 0.25});
  CHECK(At(poly, 2.0) == Approx(1.0).margin(kExact));
  CHECK(At(poly, -1.0) == Approx(3.25).margin(kExact));

  CHECK(At(Make(Nonlinearity::UnitGain(), {}), -3.5) == -3.5);
}

TEST_CASE("Jet derivatives of every nonlinearity, w.r.t. parameters and input, agree with central differences",
          "[identification][nonlinearity][jet]") {
  using testing::CheckJetAgainstCentralDifferences;
  // Points away from kinks (breakpoints, limits): there the derivative is one-sided by definition.
  SECTION("pwlinear, uniform and non-uniform, inside and extrapolating") {
    const Nonlinearity uniform = Nonlinearity::PiecewiseLinear({0, 1, 2, 3});
    CheckJetAgainstCentralDifferences<5>(AsFunction(uniform), With({0, 2, 1, 5}, 1.3));
    CheckJetAgainstCentralDifferences<5>(AsFunction(uniform), With({0, 2, 1, 5}, -0.6));
    CheckJetAgainstCentralDifferences<5>(AsFunction(uniform), With({0, 2, 1, 5}, 3.7));
    const Nonlinearity ragged = Nonlinearity::PiecewiseLinear({-1, 0, 0.5, 3});
    CheckJetAgainstCentralDifferences<5>(AsFunction(ragged), With({1, 0, 1, 2}, 0.2));
    CheckJetAgainstCentralDifferences<5>(AsFunction(ragged), With({1, 0, 1, 2}, 4.0));
  }
  SECTION("sigmoid network") {
    CheckJetAgainstCentralDifferences<9>(AsFunction(Nonlinearity::SigmoidNetwork(2, -1, 1)),
                                         With({0.5, -1, 2, 3, -1, -1, -0.5, 0.2}, 0.4));
    CheckJetAgainstCentralDifferences<9>(AsFunction(Nonlinearity::SigmoidNetwork(2, -1, 1)),
                                         With({0.5, -1, 2, 3, -1, -1, -0.5, 0.2}, -2.5));
  }
  SECTION("saturation: linear part and both clipped sides") {
    for (double x : {0.1, -0.9, 0.8}) {
      CheckJetAgainstCentralDifferences<3>(AsFunction(Nonlinearity::Saturation()), With({-0.7, 0.5}, x));
    }
  }
  SECTION("dead zone: inside and both sides") {
    for (double x : {0.05, -0.9, 0.8}) {
      CheckJetAgainstCentralDifferences<3>(AsFunction(Nonlinearity::DeadZone()), With({-0.2, 0.3}, x));
    }
  }
  SECTION("polynomial") {
    CheckJetAgainstCentralDifferences<5>(AsFunction(Nonlinearity::Polynomial(3)), With({1, -2, 0.5, 0.25}, 1.7));
  }
  SECTION("data input (X = double) with Jet parameters, as the input block of a model sees it") {
    const Nonlinearity n = Nonlinearity::PiecewiseLinear({-1, 0, 0.5, 3});
    CheckJetAgainstCentralDifferences<4>(
        [&n](const auto& p) {
          using S = typename std::decay_t<decltype(p)>::value_type;
          return std::vector<S>{n.Evaluate(p.data(), 1.1)};
        },
        {1, 0, 1, 2});
  }
}

TEST_CASE("InitialParameters: the identity on the data range, and InputError for bad sizes or data",
          "[identification][nonlinearity]") {
  std::vector<double> samples;
  for (int i = 0; i <= 200; ++i) samples.push_back(-2.0 + 5.0 * ((i * 37) % 201) / 200.0);  // −2 … 3, shuffled

  for (const NonlinearitySpec& spec : {NonlinearitySpec{NonlinearityKind::kPiecewiseLinear, 6},
                                       NonlinearitySpec{NonlinearityKind::kSigmoidNetwork, 4},
                                       NonlinearitySpec{NonlinearityKind::kPolynomial, 3},
                                       NonlinearitySpec{NonlinearityKind::kDeadZone, 0},
                                       NonlinearitySpec{NonlinearityKind::kUnitGain, 0}}) {
    const NonlinearityStart s = InitialParameters(spec, samples);
    INFO(ToString(spec));
    REQUIRE(static_cast<int>(s.parameters.size()) == NumParameters(spec));
    for (double x : {-3.0, -2.0, -0.3, 0.0, 1.1, 3.0, 4.5}) CHECK(At(s, x) == Approx(x).margin(1e-12));
  }
  const NonlinearityStart pwl = InitialParameters(NonlinearityKind::kPiecewiseLinear, 6, samples);
  CHECK(pwl.nonlinearity.breakpoints() == std::vector<double>{-2, -1, 0, 1, 2, 3});
  CHECK(pwl.nonlinearity.range_lo() == -2.0);
  CHECK(pwl.nonlinearity.range_hi() == 3.0);

  // Saturation: limits at the 5 % / 95 % quantiles, so that the fit sees samples beyond them; its
  // range (the limits' bounds) at 0.5 % / 99.5 %. Samples are −2 + 0.025·k, k = 0 … 200.
  const NonlinearityStart sat = InitialParameters(NonlinearityKind::kSaturation, 0, samples);
  CHECK(sat.parameters[0] == Approx(-2.0 + 0.025 * 10).margin(kExact));
  CHECK(sat.parameters[1] == Approx(-2.0 + 0.025 * 190).margin(kExact));
  CHECK(sat.nonlinearity.range_lo() == Approx(-2.0 + 0.025 * 1).margin(kExact));
  CHECK(sat.nonlinearity.range_hi() == Approx(-2.0 + 0.025 * 199).margin(kExact));
  CHECK(At(sat, 0.7) == 0.7);

  CHECK_THROWS_AS(InitialParameters(NonlinearityKind::kPiecewiseLinear, 5, std::vector<double>(10, 1.0)), InputError);
  CHECK_THROWS_AS(InitialParameters(NonlinearityKind::kSaturation, 0, {}), InputError);
  CHECK_THROWS_AS(InitialParameters(NonlinearityKind::kPiecewiseLinear, 1, samples), InputError);
  CHECK_THROWS_AS(InitialParameters(NonlinearityKind::kSaturation, 3, samples), InputError);
  CHECK_THROWS_AS(InitialParameters(NonlinearityKind::kPolynomial, 2, {0.0, NAN}), InputError);
  CHECK_NOTHROW(InitialParameters(NonlinearityKind::kPolynomial, 2, {}));
}

TEST_CASE("affine maps of input and output are exact for the kinds that absorb them", "[identification][nonlinearity]") {
  const std::vector<double> xs{-4.0, -1.3, -0.2, 0.0, 0.45, 1.7, 5.0};
  const std::vector<NonlinearityStart> blocks{
      Make(Nonlinearity::PiecewiseLinear({-1, 0, 0.5, 3}), {1, 0, 1, 2}),
      Make(Nonlinearity::Polynomial(3, -1, 2), {1, -2, 0.5, 0.25}),
      Make(Nonlinearity::SigmoidNetwork(2, -1, 1), {0.5, -1, 2, 3, -1, -1, -0.5, 0.2}),
  };
  for (const NonlinearityStart& original : blocks) {
    INFO(ToString(original.nonlinearity.spec()));
    CHECK(AbsorbsAffine(original.nonlinearity.kind()));
    NonlinearityStart out = original;
    REQUIRE(MapOutputAffine(out.nonlinearity, -1.5, 0.4, out.parameters));
    for (double x : xs) CHECK(At(out, x) == Approx(-1.5 * At(original, x) + 0.4).margin(1e-12));
    for (double a : {2.5, -0.8}) {  // a < 0 reverses pwlinear's breakpoints
      NonlinearityStart in = original;
      REQUIRE(MapInputAffine(a, 0.3, in.nonlinearity, in.parameters));
      for (double x : xs) CHECK(At(in, x) == Approx(At(original, a * x + 0.3)).margin(1e-9));
    }
  }
  // A dead zone takes a shift of its input; a saturation takes nothing and is left alone.
  NonlinearityStart dead = Make(Nonlinearity::DeadZone(), {-0.2, 0.3});
  const NonlinearityStart dead0 = dead;
  REQUIRE(MapInputAffine(1.0, 0.25, dead.nonlinearity, dead.parameters));
  for (double x : xs) CHECK(At(dead, x) == Approx(At(dead0, x + 0.25)).margin(kExact));
  NonlinearityStart sat = Make(Nonlinearity::Saturation(), {-0.7, 0.5});
  CHECK_FALSE(MapOutputAffine(sat.nonlinearity, 2.0, 0.0, sat.parameters));
  CHECK_FALSE(MapInputAffine(2.0, 0.0, sat.nonlinearity, sat.parameters));
  CHECK(sat.parameters == std::vector<double>{-0.7, 0.5});
  CHECK_THROWS_AS(MapInputAffine(0.0, 0.0, sat.nonlinearity, sat.parameters), InputError);
}

}  // namespace
}  // namespace derrick::identification
