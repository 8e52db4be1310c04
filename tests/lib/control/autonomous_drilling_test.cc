// Thesis chapter 8 (ROP mode 8.1, WOB mode 8.2 with both approaches (8.1) and (8.2), Delta-P mode
// 8.3, Torque mode 8.4) and the prototype laws (10.14)–(10.17) of 10.5, each driving its measured
// variable to its set-point on a static bit map.
//
// The plant: the hook speed follows the reference through a first-order speed loop,
// v[k+1] = v_ref + (v[k] − v_ref)·e^(−h/τ), and the bit is a static map of v: (3.33)
// W = 2π·Rb·ξ·ε·v/ω and (3.34) T = π·Rb²·ε·v/ω on the field rig, (10.18) W = k·v with
// k = 7025 N/(m/s) on the prototype (10.6.5). A lag is needed: applied without one, a static map in
// closed loop is a discrete iteration that several of the printed laws make oscillate (see the
// header), while every real speed loop has one.

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/autonomous_drilling.h"
#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRb = 0.3;   // Appendix A, bit radius, m
constexpr double kXi = 0.6;   // Appendix A, ξ
constexpr double kH = 1e-3;   // supervisor sample, s
constexpr double kTau = 0.1;  // closed speed loop, s (the 9.x vertical loop settles in < 1 s)

double Wob333(double v, double w, double eps) { return 2.0 * kPi * kRb * kXi * eps * std::max(v, 0.0) / w; }
double Tob334(double v, double w, double eps) { return kPi * kRb * kRb * eps * std::max(v, 0.0) / w; }

// Runs the lagged hook for `seconds` with the reference from `law` (a function of the measured v)
// and returns the final speed.
double Settle(double v0, double seconds, const std::function<double(double)>& law, double tau = kTau,
              double h = kH) {
  const double a = std::exp(-h / tau);
  double v = v0;
  const int n = static_cast<int>(std::lround(seconds / h));
  for (int k = 0; k < n; ++k) {
    const double r = law(v);
    v = r + (v - r) * a;
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Field rig.

const double kRopField = 2.0 * units::kFeetPerMinute;  // 9.4.1
const double kRpm = 60.0 * units::kRpm;
const double kRpmMax = 220.0 * units::kRpm;             // Appendix A ωmax
const double kWobMax = 650.0 * units::kPoundForce;      // Appendix A WOBmax

TEST_CASE("8.1 ROP mode: the hook speed reference is the preset ROP whatever the WOB", "[control][autonomous]") {
  const RopMode<double> rop({kRopField, kRpm, kRpmMax, kWobMax});
  DrillingMeasurements<double> m;
  for (double w : {0.0, 0.5 * kWobMax, 3.0 * kWobMax}) {
    m.wob = w;
    CHECK(rop.HookSpeedReference(m) == kRopField);
  }
  // On a lagged hook the ROP reaches the preset (0.01 % after 10 τ: e^-10 = 4.5e-5).
  const double v = Settle(0.0, 10 * kTau, [&](double) { return rop.HookSpeedReference(m); });
  CHECK(v == Approx(kRopField).epsilon(1e-4));
}

TEST_CASE("8.1/(5.74)-(5.75) ROP mode: the rpm rises above Wmax up to ωmax, then the WOB rises",
          "[control][autonomous]") {
  const RopMode<double> rop({kRopField, kRpm, kRpmMax, kWobMax});
  DrillingMeasurements<double> m;
  m.wob = kWobMax;
  CHECK(rop.RotarySpeedReference(m) == kRpm);
  m.wob = 1.5 * kWobMax;
  CHECK(rop.RotarySpeedReference(m) == Approx(1.5 * kRpm));  // ωref + ωref·(W − Wmax)/Wmax
  m.wob = 10.0 * kWobMax;
  CHECK(rop.RotarySpeedReference(m) == kRpmMax);

  // Closed loop on (3.33) with the ROP held and a lagged top-drive loop (τ = 0.2 s).
  const auto settle_rpm = [&](double w0_over_wmax) {
    // ε such that the WOB at ωref is w0_over_wmax·Wmax.
    const double eps = w0_over_wmax * kWobMax * kRpm / (2.0 * kPi * kRb * kXi * kRopField);
    double w = kRpm;
    const double a = std::exp(-kH / 0.2);
    for (int k = 0; k < 20000; ++k) {
      m.wob = Wob333(kRopField, w, eps);
      const double r = rop.RotarySpeedReference(m);
      w = r + (w - r) * a;
    }
    m.wob = Wob333(kRopField, w, eps);
    return w;
  };
  // W0 = 2·Wmax: (5.74) as printed settles at W = √(W0·Wmax), ω = ωref·W/Wmax (an independent
  // solution of W = c/ω, ω = ωref·W/Wmax), below ωmax.
  const double w_mid = settle_rpm(2.0);
  CHECK(m.wob == Approx(std::sqrt(2.0) * kWobMax).epsilon(1e-6));
  CHECK(w_mid == Approx(std::sqrt(2.0) * kRpm).epsilon(1e-6));
  // W0 = 20·Wmax: ω would need 4.47·ωref = 268 rpm; it stops at ωmax and the WOB is
  // "compulsorily increased" to W0·ωref/ωmax.
  const double w_hard = settle_rpm(20.0);
  CHECK(w_hard == Approx(kRpmMax).epsilon(1e-9));
  CHECK(m.wob == Approx(20.0 * kWobMax * kRpm / kRpmMax).epsilon(1e-6));
}

TEST_CASE("8.2 WOB mode, first approach (8.1): Vref = Wd·ω/(2π·Rb·ξ·ε) holds Wd on (3.33)",
          "[control][autonomous]") {
  const double wd = 50.0 * units::kPoundForce;  // 9.4.2
  const WobMode<double> wob({wd, WobApproach::kBitModelInverse, kRb, kXi});
  DrillingMeasurements<double> m;
  m.rotary_speed = kRpm;
  // Rock stiffness changes (Fig. 9.1 style steps); the hook settles after each, W → Wd.
  double v = 0.0;
  for (double eps : {2.0e3, 8.0e3, 5.0e2}) {
    m.rock_stiffness = eps;
    v = Settle(v, 2.0, [&](double) { return wob.HookSpeedReference(m); });
    // 2 s = 20 τ: e^-20 = 2e-9 of the step remains.
    CHECK(Wob333(v, kRpm, eps) == Approx(wd).epsilon(1e-6));
  }
  // Open loop: an ε estimate 10 % high gives a WOB 10 % low.
  m.rock_stiffness = 1.1 * 2.0e3;
  v = Settle(v, 2.0, [&](double) { return wob.HookSpeedReference(m); });
  CHECK(Wob333(v, kRpm, 2.0e3) == Approx(wd / 1.1).epsilon(1e-6));
  // No rock estimate yet: any speed gives less than Wd, the ROP limit decides.
  m.rock_stiffness = 0.0;
  CHECK(std::isinf(wob.HookSpeedReference(m)));
}

TEST_CASE("8.2 WOB mode, second approach (8.2): Vref = v − v·(W − Wd)/Wd converges to Wd", "[control][autonomous]") {
  const double wd = 50.0 * units::kPoundForce;
  const WobMode<double> wob({.wob = wd, .approach = WobApproach::kDifferenceRate});
  DrillingMeasurements<double> m;
  double v = kRopField;  // started from ROP-mode drilling
  for (double eps : {2.0e3, 8.0e3, 5.0e2}) {
    v = Settle(v, 5.0, [&](double vm) {
      m.hook_speed = vm;
      m.wob = Wob333(vm, kRpm, eps);
      return wob.HookSpeedReference(m);
    });
    // The logistic equation τ·v̇ = v·(1 − W/Wd) settles exponentially at rate 1/τ near Wd; 5 s is
    // 50 τ, so the residual is far below the 1e-6 asserted.
    CHECK(Wob333(v, kRpm, eps) == Approx(wd).epsilon(1e-6));
  }
  // As printed it cannot start from rest: v = 0 gives v_ref = 0.
  m.hook_speed = 0.0;
  m.wob = 0.0;
  CHECK(wob.HookSpeedReference(m) == 0.0);
}

TEST_CASE("8.3 Delta-P mode and 8.4 Torque mode drive ΔP and the top-drive torque to their set-points",
          "[control][autonomous]") {
  // Torque on bit (3.34) at the top drive in steady rotation; a downhole motor's ΔP is
  // proportional to its torque (8.3: "an indication of the bit's reaction torque").
  const double eps = 4.0e3;
  const double pa_per_nm = 2.0e3;
  const double torque_set = 0.5;      // N·m, the scale of (3.34) with these numbers
  const double delta_p_set = 1.5e3;   // Pa
  const TorqueMode<double> torque(torque_set);
  const DeltaPMode<double> delta_p(delta_p_set);
  DrillingMeasurements<double> m;
  const double v_t = Settle(kRopField, 5.0, [&](double vm) {
    m.hook_speed = vm;
    m.topdrive_torque = Tob334(vm, kRpm, eps);
    return torque.HookSpeedReference(m);
  });
  CHECK(Tob334(v_t, kRpm, eps) == Approx(torque_set).epsilon(1e-6));
  const double v_p = Settle(kRopField, 5.0, [&](double vm) {
    m.hook_speed = vm;
    m.delta_p = pa_per_nm * Tob334(vm, kRpm, eps);
    return delta_p.HookSpeedReference(m);
  });
  CHECK(pa_per_nm * Tob334(v_p, kRpm, eps) == Approx(delta_p_set).epsilon(1e-6));
  CHECK_THROWS_AS(TorqueMode<double>(0.0), InputError);
  CHECK_THROWS_AS(DeltaPMode<double>(-1.0), InputError);
}

TEST_CASE("8 autonomous driller: ROP always bounds the rate, the most restrictive mode wins", "[control][autonomous]") {
  const double wd = 50.0 * units::kPoundForce;
  const AutonomousDriller<double> driller(RopMode<double>({kRopField, kRpm, kRpmMax, 1e9}),
                                          WobMode<double>({.wob = wd, .approach = WobApproach::kDifferenceRate}));
  DrillingMeasurements<double> m;
  m.rotary_speed = kRpm;
  // ε at which ROP gives exactly Wd; softer rock → ROP limits, harder → WOB limits.
  const double eps_match = wd * kRpm / (2.0 * kPi * kRb * kXi * kRopField);
  const auto run = [&](double eps) {
    AutonomousReferences<double> r{};
    const double v = Settle(0.5 * kRopField, 10.0, [&](double vm) {
      m.hook_speed = vm;
      m.wob = Wob333(vm, kRpm, eps);
      r = driller.Update(m);
      return r.hook_speed;
    });
    return std::make_pair(v, r);
  };
  const auto [v_soft, r_soft] = run(0.5 * eps_match);
  CHECK(r_soft.limiting == DrillingMode::kRop);
  CHECK(v_soft == Approx(kRopField).epsilon(1e-6));
  CHECK(Wob333(v_soft, kRpm, 0.5 * eps_match) == Approx(0.5 * wd).epsilon(1e-6));
  const auto [v_hard, r_hard] = run(4.0 * eps_match);
  CHECK(r_hard.limiting == DrillingMode::kWob);
  CHECK(Wob333(v_hard, kRpm, 4.0 * eps_match) == Approx(wd).epsilon(1e-6));
  CHECK(r_hard.rotary_speed == kRpm);
  // WOB far above 2·Wd: (8.2) asks to hoist; the driller feeds no less than zero.
  m.hook_speed = kRopField;
  m.wob = 3.0 * wd;
  CHECK(driller.Update(m).hook_speed == 0.0);

  // Torque mode added on top ("at any autonomous mode, the torque can be added").
  AutonomousDriller<double> with_torque(RopMode<double>({kRopField, kRpm, kRpmMax, 1e9}));
  with_torque.EnableTorque(TorqueMode<double>(0.1));
  m.wob = 0.0;
  m.topdrive_torque = 0.15;
  const AutonomousReferences<double> r = with_torque.Update(m);
  CHECK(r.limiting == DrillingMode::kTorque);
  CHECK(r.hook_speed == Approx(kRopField * 0.5));
}

// ---------------------------------------------------------------------------------------------
// Prototype, 10.5 and 10.6.6.

constexpr double kK = 7025.0;  // (10.18), 10.6.5: W ≈ 7025·v

TEST_CASE("(10.14)-(10.17) the printed branches", "[control][autonomous]") {
  const PrototypeRopMode<double> rop1(PrototypeDrilling1066<double>(PrototypeApproach::kDifferenceRate));
  CHECK(rop1.HookSpeedReference(0.0) == 0.005);
  CHECK(rop1.HookSpeedReference(29.9) == 0.005);
  CHECK(rop1.HookSpeedReference(30.0) == Approx(0.005));
  CHECK(rop1.HookSpeedReference(45.0) == Approx(0.0025));
  CHECK(rop1.HookSpeedReference(60.0) == Approx(0.0).margin(1e-15));
  CHECK(rop1.HookSpeedReference(61.0) == 0.0);
  const PrototypeWobMode<double> wob1(PrototypeDrilling1066<double>(PrototypeApproach::kDifferenceRate));
  CHECK(wob1.HookSpeedReference(0.0) == Approx(0.01));  // PROP·(1 + 1)
  CHECK(wob1.HookSpeedReference(30.0) == Approx(0.005));
  CHECK(wob1.HookSpeedReference(61.0) == 0.0);
  const PrototypeRopMode<double> rop2(PrototypeDrilling1066<double>(PrototypeApproach::kProportional));
  CHECK(rop2.HookSpeedReference(29.9) == 0.005);
  CHECK(rop2.HookSpeedReference(30.0) == 0.0);
  CHECK(rop2.HookSpeedReference(35.0) == Approx(-0.02 * 5.0));
  const PrototypeWobMode<double> wob2(PrototypeDrilling1066<double>(PrototypeApproach::kProportional));
  CHECK(wob2.HookSpeedReference(-1.0) == 0.005);
  CHECK(wob2.HookSpeedReference(0.0) == Approx(0.02 * 30.0));  // off bottom: KP·Wd, see the header
  CHECK(wob2.HookSpeedReference(25.0) == Approx(0.02 * 5.0));

  PrototypeDrillingParams<double> bad = PrototypeDrilling1066<double>(PrototypeApproach::kProportional);
  bad.kp = 0.0;
  CHECK_THROWS_AS(PrototypeWobMode<double>(bad), InputError);
}

TEST_CASE("10.6.6 first approach (10.14)/(10.15) on W = 7025·v settles at its static fixed point",
          "[control][autonomous]") {
  for (double prop : {0.005, 0.0025}) {
    PrototypeDrillingParams<double> p = PrototypeDrilling1066<double>(PrototypeApproach::kDifferenceRate);
    p.rop = prop;
    const PrototypeRopMode<double> rop(p);
    const PrototypeWobMode<double> wob(p);
    const double v_rop = Settle(0.0, 3.0, [&](double v) { return rop.HookSpeedReference(kK * std::max(v, 0.0)); });
    const double v_wob = Settle(0.0, 3.0, [&](double v) { return wob.HookSpeedReference(kK * std::max(v, 0.0)); });
    // Independent solution of v = PROP·(2 − k·v/W0): W* = 2·PROP·k·W0/(W0 + PROP·k).
    const double w_star = 2.0 * prop * kK * 30.0 / (30.0 + prop * kK);
    INFO("PROP = " << prop);
    if (prop * kK > 30.0) {
      // PROP = 0.005: PROP·k = 35.1 N > Wmax, so the ROP mode limits at 32.4 N (< 2·Wmax).
      CHECK(kK * v_rop == Approx(w_star).epsilon(1e-6));
      CHECK(kK * v_rop < 60.0);
    } else {
      // PROP = 0.0025: 17.6 N < Wmax, so the ROP mode drills at PROP.
      CHECK(v_rop == Approx(prop).epsilon(1e-6));
    }
    // (10.15) always takes the middle branch here; it holds Wd only if PROP·k = Wd (thesis: "not so satisfied").
    CHECK(kK * v_wob == Approx(w_star).epsilon(1e-6));
  }
}

TEST_CASE("10.6.6 second approach (10.17) holds Wd within 1/(1 + KP·k), (10.16) chatters about Wmax",
          "[control][autonomous]") {
  PrototypeDrillingParams<double> p = PrototypeDrilling1066<double>(PrototypeApproach::kProportional);
  p.kp = 0.04;  // the second test of 10.6.6
  const PrototypeWobMode<double> wob(p);
  // KP·k = 281: stable in discrete time only if the loop is fast enough, (1 − e^(−h/τ))·(1 + KP·k) < 1 + e^(−h/τ),
  // i.e. h/τ < 0.0071. h = 0.1 ms, τ = 0.1 s gives 0.001.
  const double v = Settle(0.0, 2.0, [&](double vm) { return wob.HookSpeedReference(kK * std::max(vm, 0.0)); }, kTau,
                          1e-4);
  const double w_star = 30.0 * p.kp * kK / (1.0 + p.kp * kK);  // 29.894 N
  CHECK(kK * v == Approx(w_star).epsilon(1e-6));
  CHECK(std::abs(kK * v - 30.0) < 30.0 / (1.0 + p.kp * kK) + 1e-9);

  // (10.16): feeds at PROP below Wmax, stops or hoists at it; the WOB stays in a band about Wmax
  // whose width is what one sample of feed adds: k·(PROP + KP·ΔW)·h/τ.
  const PrototypeRopMode<double> rop(p);
  const double a = std::exp(-1e-4 / kTau);
  double vr = 0.0, w_lo = 1e9, w_hi = -1e9, w_sum = 0.0;
  int n = 0;
  for (int k = 0; k < 30000; ++k) {
    const double w = kK * std::max(vr, 0.0);
    if (k > 10000) {
      w_lo = std::min(w_lo, w);
      w_hi = std::max(w_hi, w);
      w_sum += w;
      ++n;
    }
    const double r = rop.HookSpeedReference(w);
    vr = r + (vr - r) * a;
  }
  CHECK(w_lo > 30.0 - 0.05);
  CHECK(w_hi < 30.0 + 0.05);
  CHECK(w_sum / n == Approx(30.0).margin(0.05));
}

TEST_CASE("8.2/10.5 autonomous laws differentiate like their central differences (ceres::Jet)",
          "[control][autonomous]") {
  // x = [W, v, Wd]: (8.2).
  testing::CheckJetAgainstCentralDifferences<3>(
      [](const auto& x) {
        using S = std::decay_t<decltype(x[0])>;
        const WobMode<S> mode({.wob = x[2], .approach = WobApproach::kDifferenceRate});
        DrillingMeasurements<S> m;
        m.wob = x[0];
        m.hook_speed = x[1];
        return std::vector<S>{mode.HookSpeedReference(m)};
      },
      {40.0, 0.01, 50.0});
  // x = [Wd, ω, ε]: (8.1).
  testing::CheckJetAgainstCentralDifferences<3>(
      [](const auto& x) {
        using S = std::decay_t<decltype(x[0])>;
        const WobMode<S> mode({x[0], WobApproach::kBitModelInverse, S(kRb), S(kXi)});
        DrillingMeasurements<S> m;
        m.rotary_speed = x[1];
        m.rock_stiffness = x[2];
        return std::vector<S>{mode.HookSpeedReference(m)};
      },
      {200.0, 6.0, 2.0e3});
  // x = [W, PROP, Wd, KP]: (10.15) and (10.17), inside their smooth branches.
  testing::CheckJetAgainstCentralDifferences<4>(
      [](const auto& x) {
        using S = std::decay_t<decltype(x[0])>;
        const PrototypeWobMode<S> first({x[1], S(30.0), x[2], x[3], PrototypeApproach::kDifferenceRate});
        const PrototypeWobMode<S> second({x[1], S(30.0), x[2], x[3], PrototypeApproach::kProportional});
        return std::vector<S>{first.HookSpeedReference(x[0]), second.HookSpeedReference(x[0])};
      },
      {25.0, 0.005, 30.0, 0.04});
}

}  // namespace
}  // namespace derrick::control

namespace derrick::control {
namespace {

// Issue 18, item 2: (8.2) from rest. As printed v = 0 is an equilibrium; with start_speed the law
// reads the hook speed as at least that below Wd, starts, and still settles at Wd exactly.
TEST_CASE("8.2 WOB mode starts from rest with start_speed and settles at Wd", "[control][autonomous]") {
  const double wd = 50.0 * units::kPoundForce, eps = 2.0e3;
  WobModeParams<double> p{.wob = wd, .approach = WobApproach::kDifferenceRate};
  DrillingMeasurements<double> m;
  auto run = [&](const WobMode<double>& wob) {
    return Settle(0.0, 5.0, [&](double vm) {
      m.hook_speed = vm;
      m.wob = Wob333(vm, kRpm, eps);
      return wob.HookSpeedReference(m);
    });
  };
  CHECK(run(WobMode<double>(p)) == 0.0);  // the printed law stays at rest
  p.start_speed = 0.1 * kRopField;
  const double v = run(WobMode<double>(p));
  CHECK(Wob333(v, kRpm, eps) == Approx(wd).epsilon(1e-6));
  // Above Wd the seed is not read: the printed law, unchanged.
  m.hook_speed = 0.01;
  m.wob = 1.5 * wd;
  CHECK(WobMode<double>(p).HookSpeedReference(m) == Approx(0.01 * 0.5));
  p.start_speed = -1.0;
  CHECK_THROWS_AS(WobMode<double>(p), InputError);
}

// The settling forms of (10.15) and (10.17): the printed forms settle where the tests above show
// (W* of the static map, Wd·KP·k/(1 + KP·k)); the corrected ones at Wd, from rest.
TEST_CASE("10.5 WOB mode: the settling forms of (10.15) and (10.17) hold Wd exactly", "[control][autonomous]") {
  for (PrototypeApproach approach : {PrototypeApproach::kDifferenceRateSettling, PrototypeApproach::kProportionalSettling}) {
    PrototypeDrillingParams<double> p = PrototypeDrilling1066<double>(approach);
    p.kp = 1e-4;  // the velocity form integrates: a small gain keeps the sampled loop stable
    const PrototypeWobMode<double> wob(p);
    const double v = Settle(0.0, 5.0, [&](double vm) {
      const double w = kK * std::max(vm, 0.0);
      return wob.HookSpeedReference(w, vm);
    });
    INFO(static_cast<int>(approach));
    CHECK(kK * v == Approx(30.0).epsilon(1e-6));
    CHECK_THROWS_AS(wob.HookSpeedReference(30.0), InputError);  // they need the hook speed
  }
}

}  // namespace
}  // namespace derrick::control
