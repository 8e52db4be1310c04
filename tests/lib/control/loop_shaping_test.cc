// Loop-shaping controller, thesis 5.1.3 (5.30)–(5.37) and 10.4.4.3 (10.7)–(10.10): the design
// formula, its margins against an independent frequency-response computation, the thesis's reported
// margins, and the sampled controller in closed loop (double and Jet).

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/loop_shaping.h"
#include "derrick/input_error.h"
#include "derrick/lti/discrete_filter.h"
#include "derrick/lti/discretization.h"
#include "derrick/lti/state_space.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

using C = std::complex<double>;
constexpr double kDeg = 180.0 / M_PI;

// Design plants used throughout: (5.43) M at 0 pipes with Kf = 20 N·s/m; (5.56) the smallest Ir
// and C with k = 0.473; and the prototype's identified STF1-C2 (10.6).
lti::TransferFunction FieldVerticalPlant() { return VerticalDesignPlant(9.328e4, 20.0); }
lti::TransferFunction FieldRotationalPlant() { return RotationalDesignPlant(134.8, 2.593e3, 0.473); }

// The thesis's W written factor by factor, as printed in (5.32), (5.36) and (10.9).
C ThesisTarget(const LoopShapingParams<double>& p, C s) {
  const double w1 = p.wc / p.k1, w2 = p.k2 * p.wc;
  return std::pow((s + w1) / s, p.m) / (s / w1 + 1.0) / std::pow(s / w2 + 1.0, p.n);
}

C Horner(const Eigen::VectorXd& p, C x) {
  C acc = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) acc = acc * x + p(i);
  return acc;
}

struct GridMargins {
  double gain_crossover = NAN, phase_margin_deg = INFINITY;
  double phase_crossover = NAN, gain_margin_db = INFINITY;
  double closest_phase_to_minus_180 = INFINITY;  // min over the grid of |∠L + 180°| (mod 360°)
};

// An independent margin computation: L on a fine log grid, unwrapped phase, crossings located by
// linear interpolation in log ω between grid points (no bisection, no shared code with lti::Margins).
template <class F>
GridMargins MarginsOnGrid(F loop_at, double lo, double hi, int points_per_decade) {
  const int n = static_cast<int>(std::log10(hi / lo) * points_per_decade) + 1;
  std::vector<double> lw(n), lmag(n), ph(n);
  for (int i = 0; i < n; ++i) {
    lw[i] = std::log10(lo) + (std::log10(hi) - std::log10(lo)) * i / (n - 1);
    const C l = loop_at(std::pow(10.0, lw[i]));
    lmag[i] = 20.0 * std::log10(std::abs(l));
    ph[i] = std::arg(l) * kDeg;
    if (i > 0) ph[i] -= 360.0 * std::round((ph[i] - ph[i - 1]) / 360.0);
  }
  GridMargins g;
  for (int i = 0; i + 1 < n; ++i) {
    const double wrapped = std::remainder(ph[i] + 180.0, 360.0);
    g.closest_phase_to_minus_180 = std::min(g.closest_phase_to_minus_180, std::abs(wrapped));
    if ((lmag[i] < 0.0) != (lmag[i + 1] < 0.0)) {
      const double t = lmag[i] / (lmag[i] - lmag[i + 1]);
      const double pm = std::remainder(ph[i] + t * (ph[i + 1] - ph[i]) + 180.0, 360.0);
      if (std::abs(pm) < std::abs(g.phase_margin_deg)) {
        g.phase_margin_deg = pm;
        g.gain_crossover = std::pow(10.0, lw[i] + t * (lw[i + 1] - lw[i]));
      }
    }
    // Crossing of −180° + k·360° by the unwrapped phase.
    const double k = std::floor((ph[i] + 180.0) / 360.0), line = -180.0 + 360.0 * k;
    for (double target : {line, line + 360.0}) {
      if ((ph[i] - target) * (ph[i + 1] - target) < 0.0) {
        const double t = (ph[i] - target) / (ph[i] - ph[i + 1]);
        const double gm = -(lmag[i] + t * (lmag[i + 1] - lmag[i]));
        if (std::abs(gm) < std::abs(g.gain_margin_db)) {
          g.gain_margin_db = gm;
          g.phase_crossover = std::pow(10.0, lw[i] + t * (lw[i + 1] - lw[i]));
        }
      }
    }
  }
  return g;
}

LoopShapingParams<double> WithFactors(LoopShapingParams<double> p, double k1, double k2) {
  p.k1 = k1;
  p.k2 = k2;
  return p;
}

TEST_CASE("(5.32) (5.36) (10.7) K G equals the thesis's target W for m, n = 0..3", "[control][lsc]") {
  for (int m = 0; m <= 3; ++m) {
    for (int n = 0; n <= 3; ++n) {
      LoopShapingParams<double> p = FieldVerticalLoopShaping();
      p.m = m;
      p.n = n;
      p.k1 = 3.0;
      p.k2 = 5.0;
      // A plant of relative degree 1 keeps K proper for every n ≥ 0.
      const LoopShapingController<double> c(p, FieldVerticalPlant(), 1e-4);
      for (const C s : {C(0.0, 30.0), C(-50.0, 400.0), C(0.0, 2500.0), C(300.0, -7000.0)}) {
        const C expected = ThesisTarget(p, s);
        const C l = c.compensator().Evaluate(s) * c.plant().Evaluate(s);
        INFO("m = " << m << ", n = " << n << ", s = " << s);
        CHECK(std::abs(l - expected) < 1e-10 * std::abs(expected));
        CHECK(std::abs(LoopShapeTarget(p).Evaluate(s) - expected) < 1e-12 * std::abs(expected));
      }
    }
  }
}

TEST_CASE("(10.10) the prototype compensator equals the thesis's expanded CTF for k = 2/2 and 50/40", "[control][lsc]") {
  for (const auto& [k1, k2] : {std::pair{2.0, 2.0}, std::pair{50.0, 40.0}}) {
    const LoopShapingParams<double> p = WithFactors(PrototypeLoopShaping(), k1, k2);
    const double wc = p.wc;
    const lti::TransferFunction k = LoopShapingCompensator(p, PrototypeStf1C2());
    for (const C s : {C(0.0, 1e-3), C(0.0, 0.05), C(-0.01, 0.3), C(0.0, 20.0)}) {
      // (10.10) as printed, term by term.
      const C ctf = ((k2 / k1 * wc * wc) * s * s + (2 * k2 / (k1 * k1) * std::pow(wc, 3)) * s +
                     k2 / std::pow(k1, 3) * std::pow(wc, 4)) /
                    (std::pow(s, 4) + (1 / k1 + k2) * wc * std::pow(s, 3) + (k2 / k1 * wc * wc) * s * s) *
                    (s * s + 3.974e-2 * s + 9.968e-5) / (-2.935e-6 * s + 1.834e-8);
      INFO("k1 = " << k1 << ", k2 = " << k2 << ", s = " << s);
      CHECK(std::abs(k.Evaluate(s) - ctf) < 1e-10 * std::abs(ctf));
    }
  }
}

TEST_CASE("LSC margins agree with an independent fine-grid frequency response of K(jw) G(jw)", "[control][lsc]") {
  struct Case {
    const char* name;
    LoopShapingParams<double> p;
    lti::TransferFunction g;
  };
  const std::vector<Case> cases = {
      {"(5.33) field vertical", FieldVerticalLoopShaping(), FieldVerticalPlant()},
      {"(5.37) field rotational", FieldRotationalLoopShaping(), FieldRotationalPlant()},
      {"Table 10.3 prototype 50/40", PrototypeLoopShaping(), PrototypeStf1C2()},
      {"10.4.4.3 prototype 2/2", WithFactors(PrototypeLoopShaping(), 2.0, 2.0), PrototypeStf1C2()},
      // (10.8) with Kf = 0; M = 150 kg stands in for the prototype's equivalent mass, which the
      // margins do not depend on (the plant is inverted exactly).
      {"Table 10.2 prototype simulated", PrototypeSimulatedLoopShaping(500.0), VerticalDesignPlant(150.0, 0.0)},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const LoopShapingController<double> lsc(c.p, c.g, 1e-4);
    const lti::StabilityMargins m = lsc.Margins();
    const Eigen::VectorXd kn = lsc.compensator().numerator(), kd = lsc.compensator().denominator();
    const Eigen::VectorXd gn = c.g.numerator(), gd = c.g.denominator();
    const auto loop_at = [&](double w) {
      const C s(0.0, w);
      return Horner(kn, s) / Horner(kd, s) * Horner(gn, s) / Horner(gd, s);
    };
    // Four decades either side of the corners ω1, ω2; 2000 points per decade puts linear
    // interpolation errors near 1e-6 relative in ω and 1e-4° in phase.
    const double w1 = c.p.wc / c.p.k1, w2 = c.p.k2 * c.p.wc;
    const GridMargins g = MarginsOnGrid(loop_at, 1e-4 * w1, 1e4 * w2, 2000);
    CHECK(m.gain_crossover == Approx(g.gain_crossover).epsilon(1e-5));
    CHECK(m.phase_margin_deg == Approx(g.phase_margin_deg).margin(1e-3));
    // The continuous W never reaches −180° (its phase only tends to it at both ends), so the grid
    // must find no phase crossover either, and GM is infinite.
    CHECK(std::isinf(m.gain_margin_db));
    CHECK(std::isinf(g.gain_margin_db));
    CHECK(g.closest_phase_to_minus_180 > 0.0);
    // And L evaluated through K and G is W: the plant inverse cancels to rounding.
    for (double w : {g.gain_crossover, 10.0 * w2, 0.1 * w1}) {
      CHECK(std::abs(loop_at(w) - ThesisTarget(c.p, C(0.0, w))) < 1e-9 * std::abs(ThesisTarget(c.p, C(0.0, w))));
    }
  }
}

TEST_CASE("5.1.3 and 10.4.4.3 margins against the thesis's reported values", "[control][lsc]") {
  // (5.37) rotational: L = W = ω1ω2/(s (s + ω2)), ω1 = 100, ω2 = 1e4, so ωgc² = (−ω2² + √(ω2⁴ + 4ω1²ω2²))/2
  // and PM = 90° − atan(ωgc/ω2) = 89.43°. The thesis reads PM ≈ 88° off Fig. 5.7a: within 2°.
  const LoopShapingController<double> rot(FieldRotationalLoopShaping(), FieldRotationalPlant(), 1e-4);
  const double w1 = 100.0, w2 = 1e4;
  const double wgc = std::sqrt((-w2 * w2 + std::sqrt(std::pow(w2, 4) + 4 * w1 * w1 * w2 * w2)) / 2);
  CHECK(rot.Margins().gain_crossover == Approx(wgc).epsilon(1e-9));
  CHECK(rot.Margins().phase_margin_deg == Approx(90.0 - std::atan(wgc / w2) * kDeg).epsilon(1e-9));
  CHECK(rot.Margins().phase_margin_deg == Approx(88.0).margin(2.0));

  // 10.4.4.3 first prototype attempt, k1 = k2 = 2 on STF1-C2: thesis PM ≈ 35° (Fig. 10.34); 33.8° here.
  const LoopShapingController<double> p22(WithFactors(PrototypeLoopShaping(), 2.0, 2.0), PrototypeStf1C2(), 1e-3);
  CHECK(p22.Margins().phase_margin_deg == Approx(35.0).margin(2.0));
  // Table 10.3, k1 = 50, k2 = 40: thesis PM ≈ 45° (Fig. 10.35). With ω1 ≪ ω2 the crossover is
  // ω1·√φ (φ the golden ratio: x⁴ = x² + 1 for x = ω/ω1) and PM = atan √φ − atan(ωgc/ω2) = 51.8°.
  // The 7° gap is the thesis's reading of its plot; the formula (10.10) is what is implemented.
  const LoopShapingController<double> p5040(PrototypeLoopShaping(), PrototypeStf1C2(), 1e-3);
  const double phi = (1.0 + std::sqrt(5.0)) / 2, w1p = 0.1 / 50, w2p = 4.0;
  CHECK(p5040.Margins().gain_crossover == Approx(w1p * std::sqrt(phi)).epsilon(1e-3));
  CHECK(p5040.Margins().phase_margin_deg ==
        Approx((std::atan(std::sqrt(phi)) - std::atan(w1p * std::sqrt(phi) / w2p)) * kDeg).margin(0.1));

  // (5.33) vertical, m = 2, k1 = k2 = 2: W has the same shape as the prototype's 2/2 design scaled
  // by 8000, so PM = 33.8° at 492.5 rad/s. The thesis reads PM ≈ 85° and GM ≈ 70 dB off Fig. 5.6a,
  // which no m = 2 target with ω1 = ωc/2 can give; see loop_shaping.h.
  const LoopShapingController<double> vert(FieldVerticalLoopShaping(), FieldVerticalPlant(), 1e-4);
  CHECK(vert.Margins().phase_margin_deg == Approx(p22.Margins().phase_margin_deg).margin(1e-6));
  CHECK(vert.Margins().gain_crossover == Approx(8000.0 * p22.Margins().gain_crossover).epsilon(1e-6));
  // The plant is inverted exactly, so the margins do not depend on the pipe count (M).
  const LoopShapingController<double> vert300(FieldVerticalLoopShaping(), VerticalDesignPlant(3.933e5, 20.0), 1e-4);
  CHECK(vert300.Margins().phase_margin_deg == Approx(vert.Margins().phase_margin_deg).margin(1e-6));

  // STF1-C2 has a right-half-plane zero at s = 1.834e-8/2.935e-6 = 6.25e-3 rad/s, which K cancels
  // with an unstable pole; the first-principles plants do not.
  CHECK(p5040.UnstableCompensatorPoles() == 1);
  CHECK(vert.UnstableCompensatorPoles() == 0);
  CHECK(rot.UnstableCompensatorPoles() == 0);
}

TEST_CASE("MarginsWith: the field designs against the (3.1) actuator and against 300 pipes", "[control][lsc]") {
  // (3.1) second-order actuator, ωn = 200 rad/s, ζ = 1 (Appendix A), in series with the plant.
  const lti::TransferFunction actuator(lti::Coefficients({4e4}), lti::Coefficients({1.0, 400.0, 4e4}));
  const LoopShapingController<double> vert(FieldVerticalLoopShaping(), FieldVerticalPlant(), 1e-4);
  const LoopShapingController<double> rot(FieldRotationalLoopShaping(), FieldRotationalPlant(), 1e-4);
  CHECK(vert.MarginsWith(vert.plant()).phase_margin_deg == vert.Margins().phase_margin_deg);
  for (const auto* c : {&vert, &rot}) {
    const lti::TransferFunction p = c->plant() * actuator;
    const lti::StabilityMargins m = c->MarginsWith(p);
    const auto loop_at = [&](double w) { return c->compensator().FrequencyResponseAt(w) * p.FrequencyResponseAt(w); };
    const GridMargins g = MarginsOnGrid(loop_at, 1e-2, 1e7, 2000);
    CHECK(m.gain_crossover == Approx(g.gain_crossover).epsilon(1e-5));
    CHECK(m.phase_margin_deg == Approx(g.phase_margin_deg).margin(1e-3));
    if (std::isfinite(g.gain_margin_db)) CHECK(m.gain_margin_db == Approx(g.gain_margin_db).margin(1e-3));
  }
  // The numbers loop_shaping.h quotes: the vertical loop is unstable with the actuator, the
  // rotational one keeps a moderate margin.
  CHECK(vert.MarginsWith(vert.plant() * actuator).phase_margin_deg == Approx(-81.5).margin(0.1));
  CHECK(rot.MarginsWith(rot.plant() * actuator).phase_margin_deg == Approx(43.6).margin(0.1));
  CHECK(rot.MarginsWith(rot.plant() * actuator).gain_margin_db == Approx(11.7).margin(0.1));
  // Designed at 0 pipes, run at 300 ((5.43): M = 3.933e5 kg): the loop gain falls 4.2 times.
  CHECK(vert.MarginsWith(VerticalDesignPlant(3.933e5, 20.0)).phase_margin_deg == Approx(19.9).margin(0.1));
  CHECK_THROWS_AS(vert.MarginsWith(lti::C2dZoh(vert.plant(), 1e-3)), InputError);
}

TEST_CASE("LSC sampled margins agree with Tustin K and the analytic ZOH plant on a fine grid", "[control][lsc]") {
  // Vertical plant −1/(Ms + Kf): ZOH gives −(1/Kf)(1 − e^{−ah})/(z − e^{−ah}), a = Kf/M. The Tustin
  // controller is K(s) at s = α (z − 1)/(z + 1). Both evaluated here without lti's discretisation.
  const double mass = 9.328e4, kf = 20.0;
  for (double h : {1e-4, 1e-3}) {
    INFO("h = " << h);
    const LoopShapingController<double> c(FieldVerticalLoopShaping(), VerticalDesignPlant(mass, kf), h);
    const double a = kf / mass, e = std::exp(-a * h), alpha = 2.0 / h;
    const auto loop_at = [&](double w) {
      const C z = std::polar(1.0, w * h);
      const C s = alpha * (z - 1.0) / (z + 1.0);
      return c.compensator().Evaluate(s) * (-(1.0 - e) / kf / (z - e));
    };
    const lti::StabilityMargins m = c.SampledMargins();
    const GridMargins g = MarginsOnGrid(loop_at, 1.0, M_PI / h * (1.0 - 1e-9), 4000);
    CHECK(m.gain_crossover == Approx(g.gain_crossover).epsilon(1e-5));
    CHECK(m.phase_margin_deg == Approx(g.phase_margin_deg).margin(1e-3));
    CHECK(m.phase_crossover == Approx(g.phase_crossover).epsilon(1e-5));
    CHECK(m.gain_margin_db == Approx(g.gain_margin_db).margin(1e-3));
  }
  // Sampling costs phase: at 1 kHz the field vertical design keeps only ≈ 20° and ≈ 11 dB.
  const LoopShapingController<double> slow(FieldVerticalLoopShaping(), VerticalDesignPlant(mass, kf), 1e-3);
  CHECK(slow.SampledMargins().phase_margin_deg == Approx(19.9).margin(0.1));
  CHECK(slow.SampledMargins().gain_margin_db == Approx(10.7).margin(0.1));
}

// Closed loop of the sampled controller with the ZOH plant, reference step r from rest; returns the
// measured speed at every sample and the commands.
template <typename S>
void RunVerticalStep(const LoopShapingParams<S>& p, double h, int steps, double r, std::vector<S>* y_out,
                     std::vector<S>* u_out) {
  const lti::TransferFunction g = FieldVerticalPlant();
  LoopShapingController<S> c(p, g, h);
  const lti::StateSpace<double> gd = lti::C2dZoh(lti::Realize(g), h);
  lti::StateSpace<S> gs;
  gs.a = gd.a.cast<S>();
  gs.b = gd.b.cast<S>();
  gs.c = gd.c.cast<S>();
  gs.d = S(gd.d);
  gs.sample_time = h;
  lti::DiscreteFilter<S> plant(gs);
  S y = S(0.0);
  for (int k = 0; k < steps; ++k) {
    const S u = c.Update(LoopInput<S>{S(r), y, S(0.0), S(0.0)});
    plant.Advance(u);
    y = plant.Peek(S(0.0));  // C x[k+1] (the plant has D = 0): the speed the next sample measures
    y_out->push_back(y);
    u_out->push_back(u);
  }
}

TEST_CASE("(5.31) vertical LSC in closed loop: negative torque for a downward step, zero error, clamp", "[control][lsc]") {
  LoopShapingParams<double> p = FieldVerticalLoopShaping();
  {
    p.u_max = 1e12;  // linear
    std::vector<double> y, u;
    RunVerticalStep(p, 1e-4, 3000, 0.1, &y, &u);
    // Plant gain is negative (5.31): a positive error (speed below a downward reference) asks for a
    // negative (lowering) torque.
    CHECK(u.front() < 0.0);
    // Two integrators in L: zero steady-state error to a step; after 0.3 s it is at rounding level.
    CHECK(y.back() == Approx(0.1).epsilon(1e-9));
    // The continuous T = W/(1 + W) has poles −1252 and −173.9 ± 417.4j and a zero at −400; its step
    // response peaks at +46.6 %. The loop sampled at 10 kHz has 1.4° less phase margin and peaks a
    // little higher; 46.6 % to 52 % bounds that.
    const double peak = *std::max_element(y.begin(), y.end());
    CHECK(peak > 0.1466);
    CHECK(peak < 0.152);
  }
  // With the preset's 1e5 N·m limit the Tustin controller's large direct gain saturates at once;
  // the output stays clamped, and conditional integration keeps the overshoot far below the wound-up one.
  p.u_max = 1e5;
  std::vector<double> ya, ua, yn, un;
  RunVerticalStep(p, 1e-4, 3000, 0.1, &ya, &ua);
  p.anti_windup = false;
  RunVerticalStep(p, 1e-4, 3000, 0.1, &yn, &un);
  const auto within = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::abs(x) <= 1e5; });
  };
  CHECK(within(ua));
  CHECK(within(un));
  CHECK(ua.front() == -1e5);
  const double peak_aw = *std::max_element(ya.begin(), ya.end()), peak_no = *std::max_element(yn.begin(), yn.end());
  INFO("peak with anti-windup " << peak_aw << ", without " << peak_no);
  CHECK(peak_aw < 0.102);
  CHECK(peak_aw < peak_no);
  CHECK(ya.back() == Approx(0.1).epsilon(1e-6));
}

TEST_CASE("LSC Reset returns to the initial response", "[control][lsc]") {
  LoopShapingController<double> c(FieldRotationalLoopShaping(), FieldRotationalPlant(), 1e-4);
  const LoopInput<double> in{1.0, 0.0, 0.0, 0.0};
  const double first = c.Update(in);
  c.Update(in);
  c.Update(in);
  c.Reset();
  CHECK(c.Update(in) == first);
}

TEST_CASE("LSC with Jet wc, k1, k2: closed-loop derivatives against central differences", "[control][lsc]") {
  // Table 10.2 and Appendix B tune ωc; the design (W, K, Tustin, realisation) is templated, so the
  // simulated response is differentiable in it. No saturation here (the clamp is a kink).
  const auto response = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::value_type;
    LoopShapingParams<S> p;
    p.m = 2;
    p.n = 1;
    p.wc = x[0];
    p.k1 = x[1];
    p.k2 = x[2];
    p.u_max = S(1e12);
    std::vector<S> y, u, out;
    RunVerticalStep<S>(p, 1e-4, 400, 0.1, &y, &u);
    for (size_t k = 49; k < y.size(); k += 50) out.push_back(y[k]);
    return out;
  };
  testing::CheckJetAgainstCentralDifferences<3>(response, {800.0, 2.0, 2.0}, 1e-5);
}

TEST_CASE("LSC rejects bad parameters, improper designs and discrete plants", "[control][lsc]") {
  const lti::TransferFunction g = FieldVerticalPlant();
  LoopShapingParams<double> p = FieldVerticalLoopShaping();
  CHECK_NOTHROW(LoopShapingController<double>(p, g, 1e-4));
  auto bad = p;
  bad.wc = 0.0;
  CHECK_THROWS_AS(LoopShapingController<double>(bad, g, 1e-4), InputError);
  bad = p;
  bad.m = 5;
  CHECK_THROWS_AS(LoopShapingController<double>(bad, g, 1e-4), InputError);
  bad = p;
  bad.u_max = -1.0;
  CHECK_THROWS_AS(LoopShapingController<double>(bad, g, 1e-4), InputError);
  CHECK_THROWS_AS(LoopShapingController<double>(p, g, 0.0), InputError);
  // Relative degree 3 > n + 1 = 2: K = W/G would be improper.
  const lti::TransferFunction g3(lti::Coefficients({1.0}), lti::Coefficients({1.0, 3.0, 3.0, 1.0}));
  CHECK_THROWS_AS(LoopShapingController<double>(p, g3, 1e-4), InputError);
  p.n = 2;
  CHECK_NOTHROW(LoopShapingController<double>(p, g3, 1e-4));
  CHECK_THROWS_AS(LoopShapingController<double>(p, lti::C2dZoh(g, 1e-3), 1e-4), InputError);
  CHECK_THROWS_AS(VerticalDesignPlant(-1.0, 0.0), InputError);
  CHECK_THROWS_AS(RotationalDesignPlant(0.0, 1.0, 1.0), InputError);
}

TEST_CASE("presets carry the thesis values: (5.33), (5.37), Table 10.3, Table 10.2", "[control][lsc]") {
  const auto v = FieldVerticalLoopShaping();
  CHECK((v.m == 2 && v.n == 1 && v.wc == 800.0 && v.wc / v.k1 == 400.0 && v.k2 * v.wc == 1600.0));
  const auto r = FieldRotationalLoopShaping();
  CHECK((r.m == 1 && r.n == 1 && r.wc == 1000.0 && r.wc / r.k1 == 100.0 && r.k2 * r.wc == 1e4));
  const auto pr = PrototypeLoopShaping();
  CHECK((pr.m == 2 && pr.n == 1 && pr.wc == 0.1 && pr.k1 == 50.0 && pr.k2 == 40.0));
  CHECK(PrototypeSimulatedLoopShaping().wc == 500.0);
  CHECK(PrototypeSimulatedLoopShaping(280.0).wc == 280.0);
  // K has the thesis's counts before the (s + ω1) cancellation: 3 zeros and 4 poles for both field
  // controllers, so 2 and 3 after it.
  CHECK(LoopShapingCompensator(v, FieldVerticalPlant()).Zeros().size() == 2);
  CHECK(LoopShapingCompensator(v, FieldVerticalPlant()).Poles().size() == 3);
  CHECK(LoopShapingCompensator(r, FieldRotationalPlant()).Zeros().size() == 2);
  CHECK(LoopShapingCompensator(r, FieldRotationalPlant()).Poles().size() == 3);
}

}  // namespace
}  // namespace derrick::control
