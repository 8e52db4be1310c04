// derrick::lti Bode data and stability margins: 1/(s + 1) at known points, phase unwrapping, and
// the margins of textbook loops with analytic crossovers.

#include <cmath>
#include <complex>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/lti/discretization.h"
#include "derrick/lti/frequency_response.h"
#include "derrick/lti/margins.h"
#include "derrick/lti/transfer_function.h"

namespace derrick::lti {
namespace {

constexpr double kDeg = 180.0 / M_PI;

TEST_CASE("Bode of 1/(s + 1): -3.01 dB and -45 deg at 1 rad/s, asymptotes a decade away", "[lti]") {
  const TransferFunction g(Coefficients({1.0}), Coefficients({1.0, 1.0}));
  const FrequencyResponse r = Bode(g, {0.1, 1.0, 10.0});
  // Analytic: |G| = 1/sqrt(1 + ω²), ∠G = −atan ω. Rounding-level agreement.
  for (size_t i = 0; i < 3; ++i) {
    const double w = r.omega[i];
    CHECK(r.magnitude_db[i] == Approx(-10.0 * std::log10(1.0 + w * w)).epsilon(1e-12));
    CHECK(r.phase_deg[i] == Approx(-std::atan(w) * kDeg).epsilon(1e-12));
  }
  CHECK(r.magnitude_db[1] == Approx(-3.0103).epsilon(1e-4));
  CHECK(r.phase_deg[1] == Approx(-45.0).epsilon(1e-12));
}

TEST_CASE("Bode unwraps the phase of 1/(s (s + 1)^3) down to -360 deg and starts 1/s^3 at -270 deg", "[lti]") {
  const TransferFunction g(Coefficients({1.0}), Coefficients({1.0, 3.0, 3.0, 1.0, 0.0}));
  const FrequencyResponse r = Bode(g, LogSpace(1e-3, 1e3, 601));
  CHECK(r.phase_deg.front() == Approx(-90.0 - 3 * std::atan(1e-3) * kDeg).epsilon(1e-9));
  CHECK(r.phase_deg.back() == Approx(-90.0 - 3 * std::atan(1e3) * kDeg).epsilon(1e-9));
  bool decreasing = true;
  for (size_t i = 1; i < r.phase_deg.size(); ++i) decreasing = decreasing && r.phase_deg[i] < r.phase_deg[i - 1];
  CHECK(decreasing);
  const TransferFunction triple(Coefficients({1.0}), Coefficients({1.0, 0.0, 0.0, 0.0}));
  CHECK(Bode(triple, {1.0}).phase_deg[0] == Approx(-270.0));
  // Discrete: the response is G(e^{jωh}), and frequencies beyond Nyquist are refused.
  const TransferFunction gd = C2dTustin(g, 0.1);
  CHECK_THROWS_AS(Bode(gd, {40.0}), InputError);
  CHECK_THROWS_AS(Bode(g, {1.0, 0.5}), InputError);
  CHECK_THROWS_AS(LogSpace(1.0, 0.1, 10), InputError);
}

TEST_CASE("margins of 1/(s (s+1) (s+2)): GM = 20 log10 6 at sqrt 2, PM 53.4 deg at 0.446 rad/s", "[lti]") {
  const TransferFunction g(Coefficients({1.0}), Coefficients({1.0, 3.0, 2.0, 0.0}));
  const StabilityMargins m = Margins(g);
  // Phase crossover: Im(jω (jω+1)(jω+2)) = 2ω − ω³ = 0 → ω = √2, where |den| = 3ω² = 6.
  CHECK(m.phase_crossover == Approx(std::sqrt(2.0)).epsilon(1e-9));
  CHECK(m.gain_margin_db == Approx(20.0 * std::log10(6.0)).epsilon(1e-9));
  // Gain crossover: x = ω² solves x³ + 5x² + 4x − 1 = 0; solved here by Newton from x = 0.2, which
  // converges quadratically to the single positive root.
  double x = 0.2;
  for (int i = 0; i < 50; ++i) x -= (((x + 5) * x + 4) * x - 1) / ((3 * x + 10) * x + 4);
  const double wgc = std::sqrt(x);
  CHECK(m.gain_crossover == Approx(wgc).epsilon(1e-9));
  CHECK(m.phase_margin_deg == Approx(90.0 - (std::atan(wgc) + std::atan(wgc / 2)) * kDeg).epsilon(1e-8));
  CHECK(m.phase_margin_deg == Approx(53.41).margin(0.01));
  CHECK(m.gain_crossover == Approx(0.446).margin(0.001));
}

TEST_CASE("margins: infinite GM without a phase crossover, infinite PM without a gain crossover", "[lti]") {
  // 2/(s + 1): |L| crosses 1 at ω = √3, phase never reaches −180°.
  const StabilityMargins a = Margins(TransferFunction(Coefficients({2.0}), Coefficients({1.0, 1.0})));
  CHECK(std::isinf(a.gain_margin_db));
  CHECK(std::isnan(a.phase_crossover));
  CHECK(a.gain_crossover == Approx(std::sqrt(3.0)).epsilon(1e-9));
  CHECK(a.phase_margin_deg == Approx(180.0 - std::atan(std::sqrt(3.0)) * kDeg).epsilon(1e-9));
  // 0.5/(s + 1)^3: |L| < 1 everywhere; phase crossover at √3 where |L| = 0.5/8.
  const StabilityMargins b = Margins(TransferFunction(Coefficients({0.5}), Coefficients({1.0, 3.0, 3.0, 1.0})));
  CHECK(std::isinf(b.phase_margin_deg));
  CHECK(b.phase_crossover == Approx(std::sqrt(3.0)).epsilon(1e-9));
  CHECK(b.gain_margin_db == Approx(20.0 * std::log10(16.0)).epsilon(1e-9));
}

TEST_CASE("margins: with two phase crossovers the one nearest 0 dB is reported", "[lti]") {
  // A conditionally stable loop L = 30 (s+1)² / (s³ (s/100 + 1)²): the phase starts at −270°, rises
  // above −180° and falls back below it.
  const TransferFunction l(Coefficients({30.0, 60.0, 30.0}), Coefficients({1e-4, 2e-2, 1.0, 0.0, 0.0, 0.0}));
  const StabilityMargins m = Margins(l);
  // ∠L = −270° + 2 atan ω − 2 atan(ω/100) = −180° ⇔ atan ω − atan(ω/100) = 45°
  // ⇔ (ω − ω/100)/(1 + ω²/100) = 1 ⇔ ω² − 99ω + 100 = 0, ω = (99 ∓ √9401)/2.
  const double w_lo = (99.0 - std::sqrt(9401.0)) / 2, w_hi = (99.0 + std::sqrt(9401.0)) / 2;
  const auto gm_at = [&](double w) { return -20.0 * std::log10(std::abs(l.FrequencyResponseAt(w))); };
  // About −35 dB at the lower crossing (the loop goes unstable if its gain falls by 35 dB) and +16 dB
  // at the upper one (or rises by 16 dB); `margin` reports the one nearer 0 dB.
  REQUIRE(std::abs(gm_at(w_hi)) < std::abs(gm_at(w_lo)));
  CHECK(m.phase_crossover == Approx(w_hi).epsilon(1e-9));
  CHECK(m.gain_margin_db == Approx(gm_at(w_hi)).epsilon(1e-9));
  CHECK(m.gain_margin_db == Approx(16.13).margin(0.01));
}

TEST_CASE("margins of the discrete integrator k h/(z - 1): Nyquist phase crossover, analytic PM", "[lti]") {
  const double h = 0.01, k = 20.0;
  const TransferFunction l(Coefficients({k * h}), Coefficients({1.0, -1.0}), h);
  const StabilityMargins m = Margins(l);
  // L(−1) = −kh/2: the phase crossover sits at Nyquist with GM = −20 log10(kh/2).
  CHECK(m.phase_crossover == Approx(M_PI / h).epsilon(1e-12));
  CHECK(m.gain_margin_db == Approx(-20.0 * std::log10(k * h / 2)).epsilon(1e-12));
  // |e^{jθ} − 1| = 2 sin(θ/2) = kh; ∠L = −(90° + θ/2), PM = 90° − θ/2.
  const double theta = 2.0 * std::asin(k * h / 2);
  CHECK(m.gain_crossover == Approx(theta / h).epsilon(1e-9));
  CHECK(m.phase_margin_deg == Approx(90.0 - theta / 2 * kDeg).epsilon(1e-9));
}

}  // namespace
}  // namespace derrick::lti
