// 5.1.5 sliding mode controller (5.41)–(5.65): f̂ and F from the parameter ranges, the reaching
// condition, tracking on the field hoist and string.

#include "derrick/control/smc.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/controller_presets.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "support/jet_check.h"
#include "support/speed_loop.h"

namespace derrick::control {
namespace {

using model::FieldRig;

TEST_CASE("(5.43)-(5.47) vertical f_hat and F from the thesis's M range", "[control][smc]") {
  // (5.43) 9.328e4 ≤ M ≤ 3.933e5 with Kf = 20 (Appendix A). The thesis prints 4–5 significant
  // digits, so the tolerances are half a unit in the last printed digit.
  const SmcUncertainty<double> u = VerticalSmcUncertainty({9.328e4, 3.933e5}, 20.0);
  const double alpha1 = 20.0 / 3.933e5, alpha2 = 20.0 / 9.328e4;
  CHECK(alpha1 == Approx(5.0852e-5).margin(0.00005e-5));  // (5.44)
  CHECK(alpha2 == Approx(2.144e-4).margin(0.0005e-4));
  CHECK(u.rate_coefficient == Approx(1.3263e-4).margin(0.00005e-4));  // (5.45)
  CHECK(u.rate_bound == Approx(8.178e-5).margin(0.0005e-5));          // (5.47)
  CHECK(u.position_coefficient == 0.0);
  // The same from the α range as (5.44) prints it; α2 = 2.144e-4 has 4 digits (±5e-8), which moves
  // the half-width by ±2.5e-8, so that is the tolerance here.
  const SmcUncertainty<double> ua = VerticalSmcUncertaintyFromAlpha({5.0852e-5, 2.144e-4});
  CHECK(ua.rate_coefficient == Approx(1.3263e-4).margin(2.5e-8));
  CHECK(ua.rate_bound == Approx(8.178e-5).margin(2.5e-8));
  CHECK_THROWS_AS(VerticalSmcUncertainty({3e5, 1e5}, 20.0), InputError);
}

TEST_CASE("(5.56)-(5.59) rotational f_hat and F from the thesis's a, b and Ir, C ranges", "[control][smc]") {
  const SmcUncertainty<double> u = RotationalSmcUncertainty({19.2359, 494.4692}, {3.007e-4, 3.5e-3});
  CHECK(u.rate_coefficient == Approx(256.8526).margin(0.00005));  // (5.57)
  CHECK(u.position_coefficient == Approx(0.0019).margin(0.00005));
  // (5.59) prints 237.6161; (494.4692 − 19.2359)/2 = 237.61665. The difference, 5.5e-4, is a
  // rounding slip in the thesis (2.3e-6 relative), so the check allows 1e-5 relative.
  CHECK(u.rate_bound == Approx(237.6161).epsilon(1e-5));
  CHECK(u.position_bound == Approx(0.0016).margin(0.00005));
  // (5.56) from 134.8 ≤ Ir ≤ 1573, 2.593e3 ≤ C ≤ 7.778e5 and k = 0.473, paired as the thesis does.
  const RotationalSmcRanges r = RotationalRangesFrom({134.8, 1573.0}, {2.593e3, 7.778e5}, 0.473, RangePairing::kThesis);
  CHECK(r.a.lower == Approx(19.2359).epsilon(1e-4));
  CHECK(r.a.upper == Approx(494.4692).epsilon(1e-4));
  CHECK(r.b.lower == Approx(3.007e-4).epsilon(1e-3));
  CHECK(r.b.upper == Approx(3.5e-3).epsilon(3e-3));  // 0.473/134.8 = 3.509e-3, printed to 2 digits
  // Interval arithmetic gives the true bounds of C/Ir, much wider than the thesis's pairing.
  const RotationalSmcRanges ri = RotationalRangesFrom({134.8, 1573.0}, {2.593e3, 7.778e5}, 0.473, RangePairing::kInterval);
  CHECK(ri.a.lower == Approx(2.593e3 / 1573.0));
  CHECK(ri.a.upper == Approx(7.778e5 / 134.8));
}

TEST_CASE("(5.43), (5.56) from derrick's field model: within the known offsets of D19-D20", "[control][smc]") {
  const model::RigParams rig = FieldRig();
  // docs/models.md D19: derrick's M is 9.3445e4 … 3.9344e5 kg, +0.18 % and +0.04 % from (5.43).
  const ParameterRange m = EquivalentMassRange(rig, 0, 300);
  CHECK(m.lower == Approx(9.328e4).epsilon(0.002));
  CHECK(m.upper == Approx(3.933e5).epsilon(0.0005));
  const SmcUncertainty<double> u = VerticalSmcUncertainty(m, rig.mud_friction);
  CHECK(u.rate_coefficient == Approx(1.3263e-4).epsilon(0.002));
  CHECK(u.rate_bound == Approx(8.178e-5).epsilon(0.003));
  // D20: C is 4.0 % below, Ir(1) 0.16 % above and Ir(300) 3.8 % above the thesis's, so a1 = C(300)/Ir(1)
  // is 4.2 % below and a2 = C(1)/Ir(300) 7.5 % below; b1 = k/Ir(300) is 3.7 % below.
  const RotationalSmcRanges r = RotationalRangesFromRig(rig, 1, 300, model::StringConvention::kThesis, RangePairing::kThesis);
  CHECK(r.a.lower == Approx(19.2359).epsilon(0.05));
  CHECK(r.a.upper == Approx(494.4692).epsilon(0.08));
  CHECK(r.b.lower == Approx(3.007e-4).epsilon(0.04));
  CHECK(r.b.upper == Approx(3.5e-3).epsilon(0.005));
}

TEST_CASE("(5.52), (5.53): one Update reproduces the control law term by term", "[control][smc]") {
  SmcParams<double> p;
  p.lambda = 2220.0;
  p.eta = 2.5;
  p.inertia = 1.9e5;
  p.plant_sign = -1.0;
  p.torque_per_input = 0.581 / 60.0;
  p.uncertainty = VerticalSmcUncertaintyFromAlpha({5.0852e-5, 2.144e-4});
  const double h = 1e-3, y0 = 0.2, y1 = 0.25, r = 0.3, rate = 0.4;
  for (SmcSwitching sw : {SmcSwitching::kReachingCondition, SmcSwitching::kAsPrinted}) {
    INFO("switching " << static_cast<int>(sw));
    p.switching = sw;
    Smc<double> smc(p, h, 1e9);
    smc.Update(LoopInput<double>{r, y0, rate, 0.0});
    const double tau = smc.Update(LoopInput<double>{r, y1, rate, 0.0});
    // By hand: e = ∫(y − r) by the trapezoid over one sample, ė = y − r, s = ė + λ·e.
    const double e = 0.5 * h * ((y0 - r) + (y1 - r)), e_dot = y1 - r, s = e_dot + 2220.0 * e;
    const double f_hat = -1.3263e-4 * y1, k = 8.178e-5 * std::abs(y1) + 2.5;
    const double first = 1.9e5 * (f_hat - rate + 2220.0 * e_dot);  // M·(f̂ − ẍref + λ·ė) of (5.53)
    // (5.53) as printed subtracts K·sgn(s); the reaching-condition form adds M·K·sgn(s) (σ = −1).
    const double switching = sw == SmcSwitching::kReachingCondition ? 1.9e5 * k : -k;
    const double u = first + switching * (s > 0 ? 1.0 : -1.0);
    CHECK(smc.surface() == Approx(s).epsilon(1e-12));
    CHECK(smc.switching_gain() == Approx(k).epsilon(1e-4));
    CHECK(smc.input() == Approx(u).epsilon(1e-4));
    CHECK(tau == Approx(u * 0.581 / 60.0).epsilon(1e-4));  // τM = u·r/(n·RG)
  }
}

// The hoist with the SMC; the weight term duv of (5.42) is fed as d̂ = Ws/M (see SmcUncertainty),
// so that |f − f̂| ≤ F holds and the reaching condition applies. The hook starts at x0 = −5 m, in
// the middle of the drum layer that spans −12.2 m < x ≤ 0, so that r and M stay those the SMC was
// built with (at x = 0 the next move down changes layer and r by 3.4 %).
constexpr double kStart = -5.0;
struct HoistRun {
  double s0 = 0.0, reach_time = -1.0, max_s_after = 0.0, final_speed = 0.0, max_torque = 0.0;
};

HoistRun RunHoistSmc(double step, double boundary_layer, double h, bool weight_estimate, double duration) {
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(kStart, 0.0);
  SmcUncertainty<double> unc = VerticalSmcUncertainty(EquivalentMassRange(FieldRig(), 0, 300), 20.0);
  if (weight_estimate) {
    const model::HookLoad<double> load = plant.motion().LoadAt(kStart);
    unc.disturbance = load.submerged_weight / load.equivalent_mass;
    unc.disturbance_bound = 0.01 * unc.disturbance;  // 1 %: the weight is known from the hook load
  }
  Smc<double> smc(VerticalSmcParams<double>(plant, FieldVerticalSmc<double>(), unc, boundary_layer, kStart), h, 1e5);
  struct Loop {
    Smc<double>* smc;
    double step, layer;
    HoistRun run;
    bool first = true;
    void Exogenous(int64_t, double, P::Input&) {}
    void Sample(int64_t, double t, const P::State& x, P::Input& u) {
      u.motor_command = smc->Update(LoopInput<double>{step, x[3], 0.0, 0.0});
      const double s = smc->surface();
      if (first) run.s0 = s;
      first = false;
      if (run.reach_time < 0 && std::abs(s) <= layer) run.reach_time = t;
      if (run.reach_time >= 0) run.max_s_after = std::max(run.max_s_after, std::abs(s));
      run.max_torque = std::max(run.max_torque, std::abs(u.motor_command));
    }
    void Log(int64_t, double, const P::State&, const P::Input&) {}
  } loop{&smc, step, boundary_layer, {}};
  P::State x = x0;
  P::Input u{x0[0], 0.0, 0.0};
  sim::Simulate(plant, sim::MakeClock(std::min(h, 1e-5), duration, h, h, "test"), loop, x, u, 1e9);
  loop.run.final_speed = x[3];
  return loop.run;
}

TEST_CASE("(5.48)-(5.53) reaching: |s| enters the layer within (|s(0)| - Phi)/eta", "[control][smc]") {
  // Speed steps from rest on the field hoist (100 pipes, ideal actuator), λv = 2220, ηv = 2.5. At
  // t = 0, e = 0 and ė = −step, so s(0) = −step. The reaching condition ½·d(s²)/dt ≤ −η·|s| bounds
  // the time to reach |s| ≤ Φ by (|s(0)| − Φ)/η; sampling adds at most one sample.
  struct Case {
    double step, layer, h;
  };
  const Case c = GENERATE(Case{0.01, 1e-3, 1e-4}, Case{-0.01, 1e-3, 1e-4}, Case{0.02, 2e-3, 1e-4},
                          Case{0.01, 1e-4, 1e-5});
  INFO("step " << c.step << " m/s, layer " << c.layer << ", h " << c.h);
  const HoistRun r = RunHoistSmc(c.step, c.layer, c.h, true, 0.05);
  REQUIRE(r.max_torque < 1e5);  // unsaturated, as the bound assumes
  CHECK(r.s0 == Approx(-c.step));
  const double bound = (std::abs(r.s0) - c.layer) / 2.5 + c.h;
  INFO("reaching time " << r.reach_time << " s, bound " << bound << " s");
  REQUIRE(r.reach_time >= 0.0);
  CHECK(r.reach_time <= bound);
  // It slides: s stays in the layer afterwards (|ṡ| ≤ F + η + |f − f̂| can overshoot it by a sample).
  CHECK(r.max_s_after <= c.layer * 1.05);
  CHECK(r.final_speed == Approx(c.step).epsilon(1e-3));
}

TEST_CASE("(5.53) without the weight term: the speed error settles at (duv - K)/lambda", "[control][smc]") {
  // The thesis's f̂ (5.45) has no weight term, and duv ≈ 6.0 m/s² > ηv: s drifts, never slides, and
  // the equivalent control λ·ė balances the rest: ė = (duv − K + (ā − α)·v)/λ, K = Δa·|v| + η.
  const double step = 0.1;
  const HoistRun r = RunHoistSmc(step, 1e-3, 1e-4, false, 0.3);
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  // The hook moves 3 cm, within its drum layer: M and Ws are those at x0.
  const model::HookLoad<double> load = plant.motion().LoadAt(kStart);
  const SmcUncertainty<double> unc = VerticalSmcUncertainty(EquivalentMassRange(FieldRig(), 0, 300), 20.0);
  const double v = r.final_speed, alpha = 20.0 / load.equivalent_mass;
  const double k = unc.rate_bound * v + 2.5;
  const double predicted = (load.submerged_weight / load.equivalent_mass - k + (unc.rate_coefficient - alpha) * v) / 2220.0;
  CHECK(v - step == Approx(predicted).epsilon(1e-3));
  CHECK(predicted > 1e-3);  // 1.6 % of the reference: why d̂ matters
}

TEST_CASE("(5.60)-(5.65) rotational SMC: 60 rpm on the torsional plant off bottom", "[control][smc]") {
  const auto plant = testing::FieldTorsionalTestPlant();
  using P = std::decay_t<decltype(plant)>;
  const SmcUncertainty<double> unc = RotationalSmcUncertainty({19.2359, 494.4692}, {3.007e-4, 3.5e-3});
  const double h = 1e-5, omega = 2.0 * M_PI, ramp = 0.2;  // λr·h = 0.3
  Smc<double> smc(RotationalSmcParams<double>(plant.string(), FieldRotationalSmc<double>(), unc, 0.01), h, 1e5);
  struct Loop {
    Smc<double>* smc;
    double omega, ramp, overshoot = 0.0, settle = 0.0;
    void Exogenous(int64_t, double, P::Input&) {}
    void Sample(int64_t, double t, const P::State& x, P::Input& u) {
      const double r = std::min(t / ramp, 1.0) * omega, rate = t < ramp ? omega / ramp : 0.0;
      u.motor_command = smc->Update(LoopInput<double>{r, x[3], rate, 0.0});
      overshoot = std::max(overshoot, x[3] - omega);
      if (std::abs(x[3] - omega) > 0.02 * omega) settle = t;
    }
    void Log(int64_t, double, const P::State&, const P::Input&) {}
  } loop{&smc, omega, ramp};
  P::State x = P::State::Zero(plant.num_states());
  P::Input u{0.0, 0.0, 0.0, 0.0, model::BitContact::kOffBottom};
  sim::Simulate(plant, sim::MakeClock(h, 0.6, h, 1e-3, "test"), loop, x, u, 1e9);
  // The thesis's f̂ = −256.85·φ̇ models damping to ground, which the string (damping between the
  // lumps) does not have, so |f − f̂| ≈ 257·ω exceeds F ≈ 238·ω: no sliding, and λ·ė balances the
  // excess, ė ≈ (ā − Δa)·ω/λ = 4e-3 rad/s (0.06 %). Overshoot and settling as section 5.2 asks.
  const double expected_error = (unc.rate_coefficient - unc.rate_bound) * omega / 30000.0;
  CHECK(loop.overshoot < 0.01 * omega);
  CHECK(loop.settle < 0.6);
  CHECK(x[3] - omega == Approx(expected_error).epsilon(0.05));
}

TEST_CASE("Smc with Jet: d(closed loop)/d(lambda, eta, M, Phi) agrees with central differences", "[control][smc][jet]") {
  // 5 ms on the hoist with a boundary layer wide enough that s stays inside it (smooth sat branch).
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const auto plant = model::MakeHoistPlant<S>(FieldRig(), 100, true);
    using P = model::HoistPlant<S>;
    const model::HookLoad<S> load = plant.motion().LoadAt(S(0.0));
    SmcUncertainty<S> unc = CastUncertainty<S>(VerticalSmcUncertainty({9.328e4, 3.933e5}, 20.0));
    unc.disturbance = load.submerged_weight / load.equivalent_mass;
    SmcTuning<S> tuning = FieldVerticalSmc<S>();
    tuning.lambda *= in[0];
    tuning.eta *= in[1];
    SmcParams<S> p = VerticalSmcParams<S>(plant, tuning, unc, S(0.05) * in[3]);
    p.inertia *= in[2];
    const double h = 1e-4;
    Smc<S> smc(p, h, S(1e5));
    typename P::State x = plant.RestingState(S(0.0), S(0.0));
    sim::Rk4<P> rk4(4);
    typename P::Input u{x[0], S(0.0), S(0.0)};
    for (int k = 0; k < 50; ++k) {
      u.motor_command = smc.Update(LoopInput<S>{S(0.01), x[3], S(0.0), S(0.0)});
      for (int j = 0; j < 10; ++j) rk4.Step(plant, u, 1e-5, x);
    }
    return std::vector<S>{x[3] * S(1e3), u.motor_command * S(1e-4), smc.surface() * S(1e3)};
  };
  testing::CheckJetAgainstCentralDifferences<4>(f, {1.0, 1.0, 1.0, 1.0}, 1e-5);
}

}  // namespace
}  // namespace derrick::control
