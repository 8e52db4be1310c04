// derrick::lti::DiscreteFilter: step responses against the continuous analytic ones, state handling,
// and the Jet instantiation's derivatives against central differences (DESIGN.md §3, §7).

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/lti/discrete_filter.h"
#include "derrick/lti/discretization.h"
#include "derrick/lti/state_space.h"
#include "derrick/lti/transfer_function.h"
#include "support/jet_check.h"

namespace derrick::lti {
namespace {

// Unit-step response of ωn²/(s² + 2ζωn s + ωn²) for ζ < 1.
double SecondOrderStep(double wn, double zeta, double t) {
  if (t <= 0.0) return 0.0;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  return 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta * wn / wd * std::sin(wd * t));
}

TEST_CASE("ZOH filter step response equals b/a (1 - exp(-a t)) at every sample", "[lti]") {
  const double a = 5.0, b = 2.0, h = 1e-2;
  DiscreteFilter<double> f(C2dZoh(Realize(TransferFunction(Coefficients({b}), Coefficients({1.0, a}))), h));
  // The hold makes ZOH exact for a step: agreement to rounding over 200 samples.
  for (int k = 0; k <= 200; ++k) {
    const double y = f.Update(1.0);
    CHECK(y == Approx(b / a * (1.0 - std::exp(-a * k * h))).margin(1e-13));
  }
}

TEST_CASE("Tustin filter step response converges to the continuous one as h -> 0", "[lti]") {
  const double wn = 10.0, zeta = 0.3;
  const TransferFunction g(Coefficients({wn * wn}), Coefficients({1.0, 2 * zeta * wn, wn * wn}));
  const auto max_error = [&](double h, double shift) {
    DiscreteFilter<double> f(C2dTustin(Realize(g), h));
    double worst = 0.0;
    for (int k = 0; k * h <= 1.0; ++k) worst = std::max(worst, std::abs(f.Update(1.0) - SecondOrderStep(wn, zeta, k * h + shift)));
    return worst;
  };
  // The trapezoidal rule sees the step as a ramp over the sample before it, which is a step half a
  // sample early to O(h²): against y(t + h/2) the error is second order, against y(t) first order.
  const double e1 = max_error(1e-3, 0.5e-3), e2 = max_error(0.5e-3, 0.25e-3);
  CHECK(e1 < 1e-4);
  CHECK(e2 < 0.3 * e1);  // ≈ e1/4 for O(h²)
  CHECK(max_error(1e-4, 0.0) < 1e-3);  // ≈ (h/2)·max|ẏ| = 5e-5·≈7
}

TEST_CASE("Peek does not advance, Reset restores, misuse throws", "[lti]") {
  const double h = 0.1;
  DiscreteFilter<double> f(C2dZoh(Realize(TransferFunction(Coefficients({1.0}), Coefficients({1.0, 0.0}))), h));
  REQUIRE(f.num_states() == 1);
  CHECK(f.Update(1.0) == Approx(0.0).margin(1e-15));
  CHECK(f.Peek(1.0) == Approx(h));
  CHECK(f.Peek(1.0) == Approx(h));
  CHECK(f.Update(1.0) == Approx(h));
  CHECK(f.Update(1.0) == Approx(2 * h));
  f.Reset();
  CHECK(f.Update(1.0) == Approx(0.0).margin(1e-15));
  f.Reset(VectorX<double>::Constant(1, 3.0));
  CHECK(f.Peek(0.0) == Approx(3.0 * f.system().c(0)));
  CHECK_THROWS_AS(f.Reset(VectorX<double>::Zero(2)), InputError);
  CHECK_THROWS_AS(DiscreteFilter<double>(Realize(TransferFunction(Coefficients({1.0}), Coefficients({1.0, 1.0})))),
                  InputError);
  CHECK(DiscreteFilter<double>().Update(5.0) == 0.0);
}

TEST_CASE("DiscreteFilter<Jet>: derivatives of a Tustin-discretised response wrt wn, zeta, gain", "[lti]") {
  // Output samples of a second-order filter driven by a fixed input sequence, as a function of the
  // continuous design parameters. The whole chain (coefficients → realisation → Tustin → filter)
  // is templated, so the Jet derivatives must match central differences of the double code.
  const auto response = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::value_type;
    const S wn = x[0], zeta = x[1], gain = x[2];
    VectorX<S> num(1), den(3);
    num << gain * wn * wn;
    den << S(1.0), S(2.0) * zeta * wn, wn * wn;
    DiscreteFilter<S> f(C2dTustin(RealizeControllable<S>(num, den), 1e-2));
    std::vector<S> out;
    for (int k = 0; k < 120; ++k) {
      const S y = f.Update(S(std::sin(0.05 * k) + 1.0));
      if (k % 20 == 19) out.push_back(y);
    }
    return out;
  };
  testing::CheckJetAgainstCentralDifferences<3>(response, {8.0, 0.4, 1.5});
}

}  // namespace
}  // namespace derrick::lti
