// 5.1.1 cascade PID and the anti-windup of 10.4.4.1 (FilteredPid, Cpid, presets of Appendices B, C).

#include "derrick/control/cpid.h"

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

using model::BitContact;
using model::FieldRig;
using testing::RunSpeedLoop;
using testing::ShapedReference;
using testing::StepReference;
using testing::Trace;

TEST_CASE("10.4.4.1 back-calculation gain Kt = 1/sqrt(Ti*Td), 1/Ti for PI", "[control][cpid]") {
  // Appendix B outer loop: Ti·Td = D/I = 1074/85473222 s², so Kt = 282.10 /s.
  const CpidGains<double> b = FieldVerticalCpid<double>(TuningColumn::kInitial);
  CHECK(DefaultTrackingGain(b.outer) == Approx(1.0 / std::sqrt(1074.0 / 85473222.0)).epsilon(1e-12));
  CHECK(DefaultTrackingGain(b.outer) == Approx(282.10).epsilon(1e-4));
  // Appendix B inner loop: Di < 0 < Ii makes Ti·Td negative, so the PI rule 1/Ti = Ii/Pi applies.
  CHECK(DefaultTrackingGain(b.inner) == Approx(641860.0 / 107.0).epsilon(1e-12));
  // Zero D (Appendix C inner loop): PI rule. Zero I: nothing to discharge.
  CHECK(DefaultTrackingGain(PidGains<double>{2.0, 8.0, 0.0, 100.0}) == Approx(4.0));
  CHECK(DefaultTrackingGain(PidGains<double>{2.0, 0.0, 1.0, 100.0}) == 0.0);
  CHECK(DefaultTrackingGain(PidGains<double>{0.0, 5.0, 0.0, 100.0}) == Approx(5.0));
}

TEST_CASE("FilteredPid: backward-Euler derivative D*N*s/(s+N), kick area = D per unit step", "[control][cpid]") {
  const double h = 1e-3, d = 0.5, n = 40.0;
  FilteredPid<double> pid(PidGains<double>{0.0, 0.0, d, n}, h, 1e9);
  pid.Update(0.0);  // primes e[−1] = 0
  // A unit step in e: d[k] = D·N/(1 + N·h)^k (k ≥ 1) for backward Euler. Its area Σh·d[k] = D exactly,
  // as the continuous kick D·N·e^(−N·t) has area D.
  double area = 0.0;
  for (int k = 1; k <= 4000; ++k) {
    const double out = pid.Update(1.0);
    CHECK(out == Approx(d * n / std::pow(1.0 + n * h, k)).epsilon(1e-12));
    area += h * out;
  }
  CHECK(area == Approx(d).epsilon(1e-9));
}

TEST_CASE("FilteredPid: no derivative kick at start, clamping freezes the integrator", "[control][cpid]") {
  FilteredPid<double> pid(PidGains<double>{1.0, 10.0, 0.0, 50.0}, 0.01, 5.0, {AntiWindupMode::kClamping, {}});
  // First sample: only P acts, 1·3 + 0 = 3 (the no-kick start is checked in the Initialize test).
  CHECK(pid.Update(3.0) == Approx(3.0));
  CHECK(pid.integral() == Approx(0.3));  // forward Euler: h·I·e after the sample
  // A large error saturates: the integral stops once the output is beyond the limit and I·e pushes out.
  for (int k = 0; k < 100; ++k) pid.Update(10.0);
  const double frozen = pid.integral();
  for (int k = 0; k < 100; ++k) CHECK(pid.Update(10.0) == 5.0);
  CHECK(pid.integral() == frozen);
  // An error of the other sign integrates again at once.
  pid.Update(-1.0);
  CHECK(pid.integral() == Approx(frozen - 0.1));
}

TEST_CASE("FilteredPid back-calculation: plain integral unsaturated, steady excess I*e*(1+h*Kt)/Kt", "[control][cpid]") {
  const PidGains<double> g{2.0, 30.0, 0.1, 80.0};
  const double h = 1e-2, kt = 50.0;  // h·Kt = 0.5: forward Euler would be marginal at 2
  FilteredPid<double> back(g, h, 100.0, {AntiWindupMode::kBackCalculation, kt});
  FilteredPid<double> plain(g, h, 100.0, {AntiWindupMode::kNone, {}});
  // Unsaturated: the tracking term is exactly zero, so both integrate alike.
  for (int k = 0; k < 50; ++k) {
    const double e = std::sin(0.3 * k);
    CHECK(back.Update(e) == Approx(plain.Update(e)).epsilon(1e-14));
  }
  // Saturated with a constant error: xI[k+1] − xI[k] = h·I·e + γ·(sat(u) − u) → 0, so the excess
  // u − sat(u) settles where h·I·e = γ·excess, excess = I·e·(1 + h·Kt)/Kt (continuous: I·e/Kt).
  for (int k = 0; k < 400; ++k) back.Update(20.0);
  CHECK(back.unsaturated_output() - 100.0 == Approx(30.0 * 20.0 * (1.0 + h * kt) / kt).epsilon(1e-9));
}

TEST_CASE("FilteredPid and Cpid: Initialize makes the switch bumpless", "[control][cpid]") {
  SECTION("FilteredPid") {
    FilteredPid<double> pid(PidGains<double>{3.0, 7.0, 0.2, 30.0}, 1e-3, 100.0);
    pid.Initialize(0.4, 42.0);
    CHECK(pid.Update(0.4) == Approx(42.0).epsilon(1e-14));
  }
  SECTION("Cpid, both inner loops") {
    for (CpidInnerLoop inner : {CpidInnerLoop::kAcceleration, CpidInnerLoop::kActuatorTorque}) {
      CpidOptions<double> o = VerticalCpidOptions(model::MakeHoistPlant<double>(FieldRig(), 100));
      o.inner_loop = inner;
      Cpid<double> c(FieldVerticalCpid<double>(), 1e-5, 1e5, o);
      // Manual → automatic while hoisting at 0.2 m/s with 11 kN·m on the motor, reference 0.25 m/s.
      const LoopInput<double> in{0.25, 0.2, 0.0, 11000.0};
      c.Initialize(in, 11000.0);
      CHECK(c.Update(in) == Approx(11000.0).epsilon(1e-12));
    }
  }
}

// The thesis's step requirements for the vertical loop: rise < 0.3 s, settling < 1 s,
// overshoot < 1 % (section 5.2). Settling criterion here: within ±2 % of the final value. The step
// is shaped as in 9.5 (ωn = 100): an unshaped step makes the derivative kick saturate the drawworks
// and overshoots 6 %.
TEST_CASE("5.1.1 CPID, Appendix B: shaped speed step on the field hoist, 100 and 300 pipes", "[control][cpid]") {
  const TuningColumn column = GENERATE(TuningColumn::kInitial, TuningColumn::kOptimised);
  const double pipes = GENERATE(100.0, 300.0);
  INFO("pipes " << pipes << ", column " << static_cast<int>(column));
  // The thesis's gains need a fast actuator and h ≤ 1e-4 s (see Cpid, controller_presets.h). They
  // are in hook-force units; VerticalCpidOptions(plant) converts to motor torque.
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), pipes, /*ideal_actuator=*/true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(0.0, 0.0);
  const double h = 1e-4, step = 0.1;  // lowering at 0.1 m/s
  Cpid<double> c(FieldVerticalCpid<double>(column), h, 1e5, VerticalCpidOptions(plant));
  c.Initialize(LoopInput<double>{0.0, 0.0, 0.0, x0[0]}, x0[0]);  // from holding the load
  const Trace tr = RunSpeedLoop(plant, c, ShapedReference(step), x0, P::Input{x0[0], 0.0, 0.0}, 0.4, h);
  CHECK(tr.Overshoot(step) < 0.01 * step);
  CHECK(tr.SettlingTime(step, 0.02) < 0.3);
  CHECK(tr.RiseTime(step) < 0.3);
  CHECK(std::abs(tr.y.back() - step) < 1e-4 * step);
}

TEST_CASE("5.1.1 CPID, Appendix B read in N.m (103 times stiffer) tracks only at h = 1e-5", "[control][cpid]") {
  // The alternative unit reading that Cpid's documentation mentions: torque_per_output = 1.
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(0.0, 0.0);
  const double step = 0.1;
  for (double h : {1e-5, 2e-5}) {
    Cpid<double> c(FieldVerticalCpid<double>(), h, 1e5, VerticalCpidOptions<double>());
    c.Initialize(LoopInput<double>{0.0, 0.0, 0.0, x0[0]}, x0[0]);
    const Trace tr = RunSpeedLoop(plant, c, ShapedReference(step), x0, P::Input{x0[0], 0.0, 0.0}, 0.3, h);
    int at_limit = 0;
    for (double u : tr.u) at_limit += std::abs(u) >= 1e5 ? 1 : 0;
    INFO("h " << h << ": overshoot " << tr.Overshoot(step) << ", samples at the torque limit " << at_limit);
    if (h == 1e-5) {
      CHECK(tr.Overshoot(step) < 0.01 * step);
      CHECK(at_limit == 0);
    } else {
      CHECK(at_limit > 100);  // chatters between the limits
    }
  }
}

TEST_CASE("5.1.1 CPID, Appendix C: 60 rpm on the torsional plant off bottom", "[control][cpid]") {
  const auto plant = testing::FieldTorsionalTestPlant();
  using P = std::decay_t<decltype(plant)>;
  const double h = 1e-4, omega = 2.0 * M_PI;  // 60 rpm
  Cpid<double> c(FieldRotationalCpid<double>(), h, 1e5, RotationalCpidOptions<double>());
  // The rotational requirements of section 5.2: rise < 0.2 s, settling < 0.6 s, overshoot < 1 %. A 0.2 s ramp
  // brings the top drive up without a torque step beyond the 1e5 N·m limit.
  auto ramp = [=](double t, double& r, double& rate) {
    r = std::min(t / 0.2, 1.0) * omega;
    rate = t < 0.2 ? omega / 0.2 : 0.0;
  };
  const Trace tr = RunSpeedLoop(plant, c, ramp, P::State::Zero(plant.num_states()),
                           P::Input{0.0, 0.0, 0.0, 0.0, BitContact::kOffBottom}, 1.5, h);
  CHECK(tr.Overshoot(omega) < 0.01 * omega);
  CHECK(tr.SettlingTime(omega, 0.02) < 0.6);
  CHECK(std::abs(tr.y.back() - omega) < 1e-3 * omega);
}

TEST_CASE("CPID with the torque inner loop on derrick's 200 rad/s actuator (derrick gains)", "[control][cpid]") {
  // The drive-style reading (CpidInnerLoop::kActuatorTorque) on the default field actuator, where
  // the thesis's gains are unstable. Gains chosen here, not from the thesis: outer PI crossing at
  // |Po|·n·RG/(r·M) ≈ 32 rad/s, inner PI on the measured motor torque; 1 ms sample.
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, /*ideal_actuator=*/false);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(-5.0, 0.0);
  CpidOptions<double> o = VerticalCpidOptions<double>();
  o.inner_loop = CpidInnerLoop::kActuatorTorque;
  o.setpoint_limit = 1e5;
  const double h = 1e-3, vsl = 0.3;
  Cpid<double> c(CpidGains<double>{{-6e4, -1.2e5, 0.0, 100.0}, {0.5, 300.0, 0.0, 100.0}}, h, 1e5, o);
  c.Initialize(LoopInput<double>{0.0, 0.0, 0.0, x0[0]}, x0[0]);
  const Trace tr = RunSpeedLoop(plant, c, ShapedReference(vsl, 10.0), x0, P::Input{x0[0], 0.0, 0.0}, 2.0, h);
  CHECK(tr.Overshoot(vsl) < 0.03 * vsl);  // measured 1.8 %
  CHECK(tr.SettlingTime(vsl, 0.02) < 1.0);
  CHECK(std::abs(tr.y.back() - vsl) < 5e-3 * vsl);
}

// 10.4.4.1: a step that saturates the drawworks. Without anti-windup the integral keeps growing
// while the torque is at its limit, and the stored surplus overshoots on recovery.
TEST_CASE("10.4.4.1 anti-windup: saturated PID integrator stays bounded, less overshoot", "[control][cpid]") {
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(0.0, 0.0);
  const double h = 1e-4, u_max = 1e5, step = -0.6;  // hoist at 120 ft/min, VSLmax of Appendix A
  // A stiff single speed PID: the outer gains of Appendix B read as N·m per m/s. Its derivative kick
  // and P·e saturate the 1e5 N·m drawworks for several milliseconds.
  struct Result {
    double overshoot, max_integral;
  };
  auto run = [&](AntiWindupMode mode) {
    FilteredPid<double> pid(FieldVerticalCpid<double>(TuningColumn::kInitial).outer, h, u_max, {mode, {}});
    pid.Initialize(0.0, x0[0]);
    struct Loop {
      FilteredPid<double>* pid;
      double step, max_integral = 0.0, saturated = 0.0;
      std::vector<double> y;
      void Exogenous(int64_t, double, P::Input&) {}
      void Sample(int64_t, double, const P::State& x, P::Input& u) {
        u.motor_command = pid->Update(step - x[3]);
        max_integral = std::max(max_integral, std::abs(pid->integral()));
        if (std::abs(u.motor_command) >= 1e5) saturated += 1;
        y.push_back(x[3]);
      }
      void Log(int64_t, double, const P::State&, const P::Input&) {}
    } loop{&pid, step, 0.0, 0.0, {}};
    P::State x = x0;
    P::Input u{x0[0], 0.0, 0.0};
    sim::Simulate(plant, sim::MakeClock(1e-5, 0.4, h, h, "test"), loop, x, u, 1e9);
    REQUIRE(loop.saturated >= 20);  // the scenario does saturate (≥ 2 ms at the limit)
    Trace tr;
    tr.y = loop.y;
    return Result{tr.Overshoot(step), loop.max_integral};
  };
  const Result none = run(AntiWindupMode::kNone);
  const Result clamp = run(AntiWindupMode::kClamping);
  const Result back = run(AntiWindupMode::kBackCalculation);
  INFO("overshoot none " << none.overshoot << ", clamping " << clamp.overshoot << ", back-calc " << back.overshoot);
  INFO("max |xI| none " << none.max_integral << ", clamping " << clamp.max_integral << ", back-calc "
                        << back.max_integral);
  // Bounded: both anti-windup integrators stay within 2·u_max (they need only the holding torque,
  // 1.13e4 N·m, at the end); the plain one leaves that band, which is what the check would catch.
  CHECK(clamp.max_integral < 2.0 * u_max);
  CHECK(back.max_integral < 2.0 * u_max);
  CHECK(none.max_integral > 2.0 * u_max);
  // Overshoot on recovery: at least 3× smaller than without anti-windup (measured ≈ 6.5×).
  CHECK(clamp.overshoot < none.overshoot / 3.0);
  CHECK(back.overshoot < none.overshoot / 3.0);
}

TEST_CASE("10.4.4.1 anti-windup in the cascade: the CPID recovers from a saturating step", "[control][cpid]") {
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(-5.0, 0.0);
  const double h = 1e-4, step = -0.6;
  auto run = [&](AntiWindupMode mode) {
    Cpid<double> c(FieldVerticalCpid<double>(TuningColumn::kInitial), h, 1e5, VerticalCpidOptions(plant, mode));
    c.Initialize(LoopInput<double>{0.0, 0.0, 0.0, x0[0]}, x0[0]);
    return RunSpeedLoop(plant, c, StepReference(step), x0, P::Input{x0[0], 0.0, 0.0}, 0.3, h);
  };
  const Trace none = run(AntiWindupMode::kNone);
  for (AntiWindupMode mode : {AntiWindupMode::kClamping, AntiWindupMode::kBackCalculation}) {
    const Trace tr = run(mode);
    INFO("mode " << static_cast<int>(mode) << ": overshoot " << tr.Overshoot(step) << " vs " << none.Overshoot(step));
    CHECK(tr.Overshoot(step) < 0.05 * std::abs(step));  // measured 2.6 % (clamping), 1.9 % (back-calc.)
    CHECK(std::abs(tr.y.back() - step) < 1e-3 * std::abs(step));
    CHECK(tr.Overshoot(step) < none.Overshoot(step) / 10.0);
  }
  // Without anti-windup the wound-up integrators throw the loop into a limit cycle at the limits.
  CHECK(std::abs(none.y.back() - step) > 0.1);
}

TEST_CASE("Cpid with Jet: d(closed-loop speed)/d(gains) agrees with central differences", "[control][cpid][jet]") {
  // 0.1 s of the Appendix B loop on the hoist (h = 1e-4 s, plant at 1e-5 s), following a gentle ramp
  // that never saturates; derivatives w.r.t. scale factors on Po, Io, Pi, Ii.
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const auto plant = model::MakeHoistPlant<S>(FieldRig(), 100, true);
    using P = model::HoistPlant<S>;
    CpidGains<S> g = FieldVerticalCpid<S>(TuningColumn::kInitial);
    g.outer.p *= in[0];
    g.outer.i *= in[1];
    g.inner.p *= in[2];
    g.inner.i *= in[3];
    const double h = 1e-4;
    Cpid<S> c(g, h, S(1e5), VerticalCpidOptions(plant, AntiWindupMode::kClamping, S(-5.0)));
    typename P::State x = plant.RestingState(S(-5.0), S(0.0));
    c.Initialize(LoopInput<S>{S(0.0), S(0.0), S(0.0), x[0]}, x[0]);
    sim::Rk4<P> rk4(4);
    typename P::Input u{x[0], S(0.0), S(0.0)};
    S ise(0.0);
    for (int k = 0; k < 1000; ++k) {
      const S r(0.5 * k * h);  // 0.5 m/s² ramp
      u.motor_command = c.Update(LoopInput<S>{r, x[3], S(0.5), S(0.0)});
      for (int j = 0; j < 10; ++j) rk4.Step(plant, u, 1e-5, x);
      ise += (r - x[3]) * (r - x[3]) * S(h);
    }
    return std::vector<S>{x[3] * S(1e3), u.motor_command * S(1e-4), ise * S(1e9)};
  };
  testing::CheckJetAgainstCentralDifferences<4>(f, {1.0, 1.0, 1.0, 1.0}, 1e-5);
}

}  // namespace
}  // namespace derrick::control
