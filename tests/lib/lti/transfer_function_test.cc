// derrick::lti transfer-function algebra, poles and zeros, realisation. Reference values are
// hand-expanded polynomials and analytic roots; tolerances are rounding-level unless stated.

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/lti/polynomial.h"
#include "derrick/lti/state_space.h"
#include "derrick/lti/transfer_function.h"

namespace derrick::lti {
namespace {

using C = std::complex<double>;

void CheckCoefficients(const Eigen::VectorXd& actual, const std::vector<double>& expected, double tol = 1e-12) {
  REQUIRE(actual.size() == static_cast<Eigen::Index>(expected.size()));
  for (size_t i = 0; i < expected.size(); ++i) {
    INFO("coefficient " << i);
    CHECK(actual(static_cast<Eigen::Index>(i)) == Approx(expected[i]).margin(tol));
  }
}

// Roots sorted by real then imaginary part, for comparison with a hand list.
std::vector<C> Sorted(const Eigen::VectorXcd& r) {
  std::vector<C> v(r.data(), r.data() + r.size());
  std::sort(v.begin(), v.end(), [](C a, C b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return v;
}

TEST_CASE("product, sum, difference and feedback against hand-expanded polynomials", "[lti]") {
  const TransferFunction a(Coefficients({1.0}), Coefficients({1.0, 1.0}));       // 1/(s+1)
  const TransferFunction b(Coefficients({2.0, 0.0}), Coefficients({1.0, 2.0}));  // 2s/(s+2)

  const TransferFunction p = a * b;  // 2s / (s² + 3s + 2)
  CheckCoefficients(p.numerator(), {2.0, 0.0});
  CheckCoefficients(p.denominator(), {1.0, 3.0, 2.0});

  const TransferFunction s = a + b;  // ((s+2) + 2s(s+1)) / ((s+1)(s+2)) = (2s² + 3s + 2)/(s² + 3s + 2)
  CheckCoefficients(s.numerator(), {2.0, 3.0, 2.0});
  CheckCoefficients(s.denominator(), {1.0, 3.0, 2.0});

  const TransferFunction d = a - b;  // ((s+2) − 2s(s+1)) / ... = (−2s² − s + 2)/(s² + 3s + 2)
  CheckCoefficients(d.numerator(), {-2.0, -1.0, 2.0});

  // Unity negative feedback of 1/(s(s+1)): 1/(s² + s + 1).
  const TransferFunction g(Coefficients({1.0}), Coefficients({1.0, 1.0, 0.0}));
  const TransferFunction t = Feedback(g);
  CheckCoefficients(t.numerator(), {1.0});
  CheckCoefficients(t.denominator(), {1.0, 1.0, 1.0});
  // Positive feedback through H = 2: G/(1 − 2G) = 1/(s² + s − 2).
  const TransferFunction tp = Feedback(g, TransferFunction::Gain(2.0), +1);
  CheckCoefficients(tp.denominator(), {1.0, 1.0, -2.0});

  // The evaluation of a product is the product of the evaluations, anywhere off the poles.
  const C x(0.3, 1.7);
  CHECK(std::abs(p.Evaluate(x) - a.Evaluate(x) * b.Evaluate(x)) < 1e-14);
  CHECK(std::abs(t.Evaluate(x) - g.Evaluate(x) / (1.0 + g.Evaluate(x))) < 1e-14);

  // The inverse swaps the polynomials; G·G⁻¹ evaluates to 1.
  const TransferFunction bi = b.Inverse();
  CheckCoefficients(bi.numerator(), {1.0, 2.0});
  CheckCoefficients(bi.denominator(), {2.0, 0.0});
  CHECK(std::abs((b * bi).Evaluate(x) - 1.0) < 1e-14);
  CHECK(bi.relative_degree() == 0);
  CHECK_FALSE(a.Inverse().is_proper());  // s + 1
  CHECK(a.Inverse().relative_degree() == -1);
}

TEST_CASE("poles and zeros of known polynomials (companion-matrix eigenvalues)", "[lti]") {
  // (s+1)(s+2)(s+3) = s³ + 6s² + 11s + 6 over s(s² + 2s + 5) = s³ + 2s² + 5s, poles 0 and −1 ± 2j.
  const TransferFunction g(Coefficients({1.0, 6.0, 11.0, 6.0}), Coefficients({1.0, 2.0, 5.0, 0.0}));
  const std::vector<C> zeros = Sorted(g.Zeros());
  REQUIRE(zeros.size() == 3);
  CHECK(std::abs(zeros[0] - C(-3.0)) < 1e-12);
  CHECK(std::abs(zeros[1] - C(-2.0)) < 1e-12);
  CHECK(std::abs(zeros[2] - C(-1.0)) < 1e-12);
  const std::vector<C> poles = Sorted(g.Poles());
  REQUIRE(poles.size() == 3);
  CHECK(std::abs(poles[0] - C(-1.0, -2.0)) < 1e-12);
  CHECK(std::abs(poles[1] - C(-1.0, 2.0)) < 1e-12);
  CHECK(poles[2] == C(0.0));  // trailing zero coefficient: exactly at the origin

  // PolyFromRoots inverts PolyRoots.
  CheckCoefficients(PolyFromRoots(g.Poles()), {1.0, 2.0, 5.0, 0.0}, 1e-12);
  // Leading zeros are trimmed before the companion matrix is formed: 0·s² + 2s − 4 has one root, 2.
  const Eigen::VectorXcd r = PolyRoots(Coefficients({0.0, 2.0, -4.0}));
  REQUIRE(r.size() == 1);
  CHECK(std::abs(r(0) - C(2.0)) < 1e-14);
  CHECK(PolyRoots(Coefficients({3.0})).size() == 0);
}

TEST_CASE("DC gain, static gains and sample-time rules", "[lti]") {
  const TransferFunction g(Coefficients({3.0, 6.0}), Coefficients({1.0, 4.0, 2.0}));
  CHECK(g.DcGain() == Approx(3.0));
  const TransferFunction integrator(Coefficients({1.0}), Coefficients({1.0, 0.0}));
  CHECK(integrator.DcGain() == std::numeric_limits<double>::infinity());
  // Discrete: G(1). 0.5/(z − 0.5) has DC gain 1.
  const TransferFunction gd(Coefficients({0.5}), Coefficients({1.0, -0.5}), 0.1);
  CHECK(gd.DcGain() == Approx(1.0));
  // A continuous static gain combines with a discrete function; two different sample times do not.
  CHECK((gd * TransferFunction::Gain(2.0)).sample_time() == 0.1);
  const TransferFunction gd2(Coefficients({0.5}), Coefficients({1.0, -0.5}), 0.2);
  CHECK_THROWS_AS(gd * gd2, InputError);
  CHECK_THROWS_AS(gd + g, InputError);
}

TEST_CASE("bad input: zero leading denominator, empty or non-finite coefficients, bad sample time", "[lti]") {
  CHECK_THROWS_AS(TransferFunction(Coefficients({1.0}), Coefficients({0.0, 1.0})), InputError);
  CHECK_THROWS_AS(TransferFunction(Eigen::VectorXd(0), Coefficients({1.0})), InputError);
  CHECK_THROWS_AS(TransferFunction(Coefficients({NAN}), Coefficients({1.0})), InputError);
  CHECK_THROWS_AS(TransferFunction(Coefficients({1.0}), Coefficients({1.0}), -1.0), InputError);
  CHECK_THROWS_AS(TransferFunction(Coefficients({0.0}), Coefficients({1.0, 1.0})).Inverse(), InputError);
  CHECK_THROWS_AS(Feedback(TransferFunction::Gain(1.0), TransferFunction::Gain(1.0), 0), InputError);
  // G = −1 in unity feedback: 1 + G ≡ 0.
  CHECK_THROWS_AS(Feedback(TransferFunction::Gain(-1.0)), InputError);
  // Leading numerator zeros are dropped, not rejected.
  CHECK(TransferFunction(Coefficients({0.0, 0.0, 1.0}), Coefficients({1.0, 1.0})).numerator().size() == 1);
}

TEST_CASE("controllable canonical realisation has the transfer function it came from", "[lti]") {
  // (2s² + 3s + 1)/(4s² + 2s + 8): biproper, so D = 0.5 and C = b − a·b0 after normalisation.
  const TransferFunction g(Coefficients({2.0, 3.0, 1.0}), Coefficients({4.0, 2.0, 8.0}));
  const StateSpace<double> ss = Realize(g);
  REQUIRE(ss.num_states() == 2);
  CHECK(ss.d == Approx(0.5));
  CHECK(ss.a(0, 0) == Approx(-0.5));
  CHECK(ss.a(0, 1) == Approx(-2.0));
  CHECK(ss.a(1, 0) == 1.0);
  CHECK(ss.c(0) == Approx(0.75 - 0.5 * 0.5));
  CHECK(ss.c(1) == Approx(0.25 - 2.0 * 0.5));
  for (const C x : {C(0.1, 0.5), C(-2.0, 3.0), C(0.0, 10.0)}) {
    CHECK(std::abs(Evaluate(ss, x) - g.Evaluate(x)) < 1e-13 * std::max(1.0, std::abs(g.Evaluate(x))));
  }
  // And back: same function, normalised. Eigenvalue-based, so 1e-10 relative.
  const TransferFunction back = ToTransferFunction(ss);
  CheckCoefficients(back.numerator(), {0.5, 0.75, 0.25}, 1e-10);
  CheckCoefficients(back.denominator(), {1.0, 0.5, 2.0}, 1e-10);
  // Relative degree 2: the rounding residue of the leading numerator terms is trimmed.
  const TransferFunction g3(Coefficients({5.0}), Coefficients({1.0, 3.0, 3.0, 1.0}));
  const TransferFunction back3 = ToTransferFunction(Realize(g3));
  CheckCoefficients(back3.numerator(), {5.0}, 1e-10);
  // Improper functions have no realisation.
  CHECK_THROWS_AS(Realize(TransferFunction(Coefficients({1.0, 0.0}), Coefficients({1.0}))), InputError);
  // A static gain is a system with no states.
  CHECK(Realize(TransferFunction::Gain(3.0)).num_states() == 0);
  CHECK(DcGain(Realize(TransferFunction::Gain(3.0))) == 3.0);
  CHECK(DcGain(Realize(g)) == Approx(g.DcGain()));
}

}  // namespace
}  // namespace derrick::lti
