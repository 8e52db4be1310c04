// Discrete ↔ continuous conversion of OE models against analytic references: ZOH of a first-order
// lag and its pole map p → e^{p·Ts}, the Tustin pole map p → (α + p)/(α − p), round trips through
// both methods on the thesis's prototype models (10.5)–(10.6), and the delay bookkeeping.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "derrick/identification/continuous_model.h"
#include "derrick/identification/denominator.h"
#include "derrick/identification/validation.h"
#include "derrick/input_error.h"
#include "derrick/lti/transfer_function.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

lti::TransferFunction Stf1C1() {  // (10.5)
  return lti::TransferFunction(lti::Coefficients({2.657e-7, 6.697e-13}), lti::Coefficients({1.0, 1.582e-3, 1.918e-7}));
}
lti::TransferFunction Stf1C2() {  // (10.6)
  return lti::TransferFunction(lti::Coefficients({-2.935e-6, 1.834e-8}), lti::Coefficients({1.0, 3.974e-2, 9.968e-5}));
}
// A well-scaled third-order plant with a resonance and a zero, biproper variant below.
lti::TransferFunction Resonant() {
  return lti::TransferFunction(lti::Coefficients({2.0, 3.0}), lti::Coefficients({1.0, 1.2, 4.5, 2.0}));
}

// Every coefficient equal to within `rel` of its own magnitude (not of the vector's norm, so the
// 6.7e-13 constant of STF1-C1's numerator is checked as strictly as its 2.7e-7 lead).
void CheckSameCoefficients(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double rel) {
  REQUIRE(a.size() == b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    INFO("coefficient " << i << ": " << a(i) << " vs " << b(i) << ", relative error " << std::abs(a(i) / b(i) - 1.0));
    CHECK(std::abs(a(i) - b(i)) <= rel * std::abs(b(i)));
  }
}

TEST_CASE("ZOH of a first-order lag is the analytic (1 - e^-aT)/(z - e^-aT), and back", "[identification][d2c]") {
  const double a = 0.7, ts = 0.5, e = std::exp(-a * ts);
  const lti::TransferFunction lag(lti::Coefficients({a}), lti::Coefficients({1.0, a}));
  const OeModel d = ToDiscrete(lag, ts, Method::kZoh, 1);
  REQUIRE(d.orders.nb == 1);
  REQUIRE(d.orders.nf == 1);
  CHECK(d.orders.nk == 1);
  CHECK(d.b[0] == Approx(1.0 - e).epsilon(1e-14));
  CHECK(d.f[0] == Approx(-e).epsilon(1e-14));
  const lti::TransferFunction back = ToContinuous(d, Method::kZoh);
  CheckSameCoefficients(back.numerator(), lag.numerator(), 1e-13);
  CheckSameCoefficients(back.denominator(), lag.denominator(), 1e-13);
  CHECK(ContinuousDeadTime(d, Method::kZoh) == 0.0);
}

TEST_CASE("ZOH maps poles p to exp(p Ts) and Tustin to (alpha + p)/(alpha - p), both keep the DC gain",
          "[identification][d2c]") {
  for (const lti::TransferFunction& g : {Stf1C1(), Stf1C2(), Resonant()}) {
    for (double ts : {0.1, 1.0, 10.0}) {
      const double alpha = 2.0 / ts;
      for (Method method : {Method::kZoh, Method::kTustin}) {
        const OeModel d = ToDiscrete(g, ts, method, method == Method::kZoh ? 1 : 0);
        const Eigen::VectorXcd zp = OePoles(d.f), sp = g.Poles();
        REQUIRE(zp.size() == sp.size());
        for (Eigen::Index k = 0; k < sp.size(); ++k) {
          const std::complex<double> expected =
              method == Method::kZoh ? std::exp(sp(k) * ts) : (alpha + sp(k)) / (alpha - sp(k));
          double nearest = 1e300;
          for (Eigen::Index j = 0; j < zp.size(); ++j) nearest = std::min(nearest, std::abs(zp(j) - expected));
          INFO("Ts = " << ts << ", pole " << sp(k) << " -> " << expected);
          CHECK(nearest <= 1e-9 * std::max(1.0, std::abs(1.0 - expected)));
        }
        // B(1)/F(1) with F(1) = D(1): as resolved as D(1) is (see the round-trip test below).
        double d1 = 1.0;
        for (double f : d.f) d1 += f;
        const double tol = std::max(1e-9, 10.0 * std::numeric_limits<double>::epsilon() / std::abs(d1));
        CHECK(DiscreteTransferFunction(d).DcGain() == Approx(g.DcGain()).epsilon(tol));
      }
    }
  }
}

// The round trip is exact to 1e-9 wherever the sampled polynomial resolves the model. Where it
// does not, the loss is the OE representation's, not the conversion's: the continuous constant
// terms live in D(1) = 1 + Σf = Π(1 − p_i), a difference of O(1) coefficients that a double holds
// to ε absolute, hence to ε/|D(1)| relative. STF1-C1 at Ts = 0.01 s has D(1) ≈ 1.9e-11 (its poles
// within 1.5e-5 of z = 1), so no representation by f coefficients can give it back to better than
// about 1e-5; the bound max(1e-9, 10ε/|D(1)|) is asserted, which is 1e-9 for every case with
// D(1) ≥ 2e-6 (STF1-C1 at 10 s, STF1-C2 at 1 s and 10 s, the resonant plant at all three).
TEST_CASE("ToContinuous inverts ToDiscrete to 1e-9 for Tustin and ZOH, on (10.5), (10.6) and a resonant plant",
          "[identification][d2c]") {
  for (const lti::TransferFunction& g : {Stf1C1(), Stf1C2(), Resonant()}) {
    const lti::TransferFunction monic = g.Normalized();
    for (double ts : {0.01, 1.0, 10.0}) {
      for (Method method : {Method::kZoh, Method::kTustin}) {
        // Above Nyquist the principal logarithm returns the aliased pole, as it should: the ZOH
        // inverse is unique only for |Im p|·Ts < π (the resonant plant's 2 rad/s at Ts = 10 s is not).
        if (method == Method::kZoh && g.Poles().imag().cwiseAbs().maxCoeff() * ts >= M_PI) continue;
        const OeModel d = ToDiscrete(g, ts, method, method == Method::kZoh ? 1 : 0);
        double d1 = 1.0;
        for (double f : d.f) d1 += f;
        const double tol = std::max(1e-9, 10.0 * std::numeric_limits<double>::epsilon() / std::abs(d1));
        INFO("Ts = " << ts << (method == Method::kZoh ? ", ZOH" : ", Tustin") << ", D(1) = " << d1 << ", tolerance "
                     << tol);
        const lti::TransferFunction back = ToContinuous(d, method);
        CheckSameCoefficients(back.numerator(), monic.numerator(), tol);
        CheckSameCoefficients(back.denominator(), monic.denominator(), tol);
        CHECK(ContinuousDeadTime(d, method) == 0.0);
      }
    }
  }
}

TEST_CASE("ToDiscrete inverts ToContinuous on an identified-looking OE(2,2,1) model", "[identification][d2c]") {
  OeModel m;
  m.orders = {2, 2, 1};
  m.b = {1.0, 0.5};
  m.f = {-1.5, 0.7};
  m.sample_time = 0.2;
  const OeModel back = ToDiscrete(ToContinuous(m, Method::kZoh), m.sample_time, Method::kZoh, 1);
  REQUIRE(back.orders.nb == 2);
  REQUIRE(back.orders.nf == 2);
  for (size_t i = 0; i < 2; ++i) {
    CHECK(back.b[i] == Approx(m.b[i]).epsilon(1e-10));
    CHECK(back.f[i] == Approx(m.f[i]).epsilon(1e-10));
  }
  // Tustin needs nb = nf + 1 for the round trip (B/F is biproper under the bilinear map).
  OeModel t = m;
  t.orders = {3, 2, 0};
  t.b = {0.2, 0.5, -0.1};
  const OeModel tb = ToDiscrete(ToContinuous(t, Method::kTustin), t.sample_time, Method::kTustin, 0);
  REQUIRE(tb.orders.nb == 3);
  for (size_t i = 0; i < 3; ++i) CHECK(tb.b[i] == Approx(t.b[i]).epsilon(1e-10));
  for (size_t i = 0; i < 2; ++i) CHECK(tb.f[i] == Approx(t.f[i]).epsilon(1e-10));
}

TEST_CASE("The delay: ZOH absorbs one sample of a strictly proper model, Tustin none", "[identification][d2c]") {
  const lti::TransferFunction g = Stf1C2();
  const OeModel d = ToDiscrete(g, 1.0, Method::kZoh, 3);
  CHECK(d.orders.nk == 3);
  CHECK(ContinuousDeadTime(d, Method::kZoh) == 2.0);
  CheckSameCoefficients(ToContinuous(d, Method::kZoh).denominator(), g.denominator(), 1e-9);
  CheckSameCoefficients(ToContinuous(d, Method::kZoh).numerator(), g.numerator(), 1e-9);
  const OeModel t = ToDiscrete(g, 1.0, Method::kTustin, 3);
  CHECK(t.orders.nb == 3);
  CHECK(ContinuousDeadTime(t, Method::kTustin) == 3.0);
  // A biproper plant has no hold sample to absorb: nb = nf + 1, dead time nk·Ts under ZOH too.
  const lti::TransferFunction biproper(lti::Coefficients({0.5, 2.0}), lti::Coefficients({1.0, 4.0}));
  const OeModel bz = ToDiscrete(biproper, 0.1, Method::kZoh, 2);
  CHECK(bz.orders.nb == 2);
  CHECK(ContinuousDeadTime(bz, Method::kZoh) == Approx(0.2));
  CheckSameCoefficients(ToContinuous(bz, Method::kZoh).numerator(), biproper.numerator(), 1e-9);
}

TEST_CASE("DiscreteTransferFunction writes z^-nk B/F in positive powers", "[identification][d2c]") {
  OeModel m;
  m.orders = {2, 1, 2};
  m.b = {3.0, 4.0};
  m.f = {-0.5};
  m.sample_time = 0.1;
  // q^-2 (3 + 4 q^-1)/(1 − 0.5 q^-1) = (3z + 4)/(z³ − 0.5 z²)
  const lti::TransferFunction g = DiscreteTransferFunction(m);
  CheckSameCoefficients(g.numerator(), lti::Coefficients({3.0, 4.0}), 0.0);
  CheckSameCoefficients(g.denominator(), lti::Coefficients({1.0, -0.5, 0.0, 0.0}), 0.0);
  CHECK(g.sample_time() == 0.1);
}

TEST_CASE("Models without a continuous equivalent, and bad arguments, throw InputError",
          "[identification][d2c][errors]") {
  OeModel m;
  m.orders = {1, 1, 1};
  m.b = {1.0};
  m.f = {0.5};  // pole at z = −0.5: the augmented real form (tested below)
  m.sample_time = 1.0;
  CHECK_NOTHROW(ToContinuous(m, Method::kZoh));
  CHECK_NOTHROW(ToContinuous(m, Method::kTustin));
  OeModel two_negative = m;
  two_negative.orders = {1, 2, 1};
  two_negative.f = {0.9, 0.2};  // poles at −0.4 and −0.5
  CHECK_THROWS_WITH(ToContinuous(two_negative, Method::kZoh), Catch::Contains("2 negative real poles") && Catch::Contains("Tustin"));
  m.f = {1.0};  // pole at z = −1: s = ∞ under Tustin
  CHECK_THROWS_AS(ToContinuous(m, Method::kTustin), InputError);
  OeModel fir;
  fir.orders = {3, 1, 1};  // nb > nf + 1: poles at z = 0
  fir.b = {1.0, 0.5, 0.25};
  fir.f = {-0.5};
  fir.sample_time = 1.0;
  CHECK_THROWS_AS(ToContinuous(fir, Method::kZoh), InputError);
  fir.b = {1.0};  // counts that do not match the orders
  CHECK_THROWS_AS(ToContinuous(fir, Method::kTustin), InputError);
  CHECK_THROWS_AS(ToDiscrete(Stf1C2(), 1.0, Method::kZoh, 0), InputError);  // the hold's sample is missing
  CHECK_THROWS_AS(ToDiscrete(Stf1C2(), 0.0, Method::kZoh, 1), InputError);
  CHECK_THROWS_AS(ToDiscrete(lti::TransferFunction(lti::Coefficients({1.0}), lti::Coefficients({1.0, 0.5}), 1.0), 1.0,
                             Method::kZoh, 1),
                  InputError);  // already discrete
  CHECK_THROWS_AS(ToDiscrete(lti::TransferFunction(lti::Coefficients({1.0, 0.0}), lti::Coefficients({1.0})), 1.0,
                             Method::kTustin, 0),
                  InputError);  // improper
}


// Issue 18, item 5: a negative real pole has no real continuous equivalent of the same order; the
// augmented form is one order higher, with a complex pair (ln a ± iπ)/Ts, and its ZOH
// discretisation is the model again: the same response, sample by sample.
TEST_CASE("ZOH d2c of a model with a negative real pole: a complex pair one order higher, exact under c2d",
          "[identification][d2c]") {
  for (const auto& [b, f] : {std::pair{std::vector<double>{0.3}, std::vector<double>{0.5}},            // pole −0.5
                             std::pair{std::vector<double>{0.2, 0.1}, std::vector<double>{-0.3, -0.4}}}) {  // 0.8 and −0.5
    OeModel m;
    m.orders = {static_cast<int>(b.size()), static_cast<int>(f.size()), 1};
    m.b = b;
    m.f = f;
    m.sample_time = 0.1;
    const lti::TransferFunction g = ToContinuous(m, Method::kZoh);
    CHECK(g.denominator().size() == f.size() + 2);  // one order more
    // The continuous poles: a complex pair with imaginary part ±π/Ts and real part ln(0.5)/Ts.
    const Eigen::VectorXcd poles = OePoles(std::vector<double>(g.denominator().data() + 1, g.denominator().data() + g.denominator().size()));
    bool pair = false;
    for (Eigen::Index k = 0; k < poles.size(); ++k) {
      pair = pair || (std::abs(std::abs(poles(k).imag()) - M_PI / 0.1) < 1e-6 && std::abs(poles(k).real() - std::log(0.5) / 0.1) < 1e-6);
    }
    CHECK(pair);
    // Back to discrete (one order higher, with the twin cancelled): the same step response.
    const OeModel back = ToDiscrete(g, 0.1, Method::kZoh, 1);
    const std::vector<double> u(60, 1.0);
    const std::vector<double> y0 = SimulateModel(m, u), y1 = SimulateModel(back, u);
    for (size_t k = 0; k < u.size(); ++k) CHECK(y1[k] == Approx(y0[k]).margin(1e-9));
  }
}

}  // namespace
}  // namespace derrick::identification
