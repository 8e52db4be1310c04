// Thesis 9.2.5 and 9.2.6 in closed loop: the WOB limiters (5.73)–(5.75) on the coupled drilling
// plant of 3.5, and the stick-slip mitigations of 5.8 — WOB manipulation (5.76)–(5.79), the shock
// sub (5.80)–(5.82) and the soft-torque top drive (5.8.4) — in the stick-slip scenario of 9.1.2.
//
// The stick-slip scenario is examples/stick_slip_open_loop.toml, rebuilt in code: the field rig,
// 100 pipes, the physical C/K convention (K = G·JP/L = 7468 N·m/rad, C = 0.473 N·m·s/rad), one
// element (2 lumps), rock stiffness 150 Pa, the (3.1) actuator with ωn = 200 rad/s, a top-drive PI
// (kp = 2e4, ki = 2e5) at 1 kHz holding 6 rpm from rest, and the hook speed 3 ft/min jumping to
// 1000 ft/min at the first sample with ωb > 3 rpm. dt = 1e-5 s, as the thesis and the example use:
// the stick band Dw = 0.1 rpm = 0.0105 rad/s must be resolved by the step. The stick phase is checked
// at every plant step (not only at the 1 ms samples), so a stick shorter than a sample is counted.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/pi_controller.h"
#include "derrick/control/soft_torque.h"
#include "derrick/control/stick_slip_mitigation.h"
#include "derrick/control/wob_limiter.h"
#include "derrick/model/drilling_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "derrick/units/units.h"

namespace derrick::control {
namespace {

constexpr double kH = 1e-3;  // controller sample time, s (1 kHz, 9.1.1)

// The field preset with the actuator pinned to the values the example runs with, so that the
// scenario does not move if the preset's default actuator changes.
model::RigParams ScenarioRig() {
  model::RigParams p = model::FieldRig();
  p.actuator_wn = 200;
  p.actuator_zeta = 1;
  return p;
}

model::StringOptions HundredPipes(model::StringConvention convention) {
  model::StringOptions o;
  o.pipes = 100;
  o.elements = 1;
  o.convention = convention;
  return o;
}

model::StringCoefficients PhysicalString() {
  return model::ComputeStringCoefficients(ScenarioRig(), 100, 1, model::StringConvention::kPhysical,
                                          model::InertiaSplit::kEqual);
}

// Tuning rule of soft_torque.h from ω0 = √(K/Ib) = 4.35 rad/s: ζ = 1, ωhp = ω0/10, kp/Ir = 10·ω0
// (kp = 2.2e4, 25/kt), ki = kp·ω0/10.
SoftTorqueGains<double> SoftTorqueTuning(double torque_gain_scale = 1.0) {
  const model::StringCoefficients c = PhysicalString();
  const double w0 = std::sqrt(c.stiffness / c.ib);
  const double kp = 10.0 * w0 * c.ir;
  return {kp, kp * w0 / 10.0, torque_gain_scale * SoftTorqueGain(c.stiffness, c.ib, 1.0), w0 / 10.0, c.ir,
          ScenarioRig().top_drive_torque_max};
}

// ---------------------------------------------------------------------------------------------
// 9.1.2 stick-slip scenario with a mitigation.

constexpr double kDtStickSlip = 1e-5;
constexpr double kStickSlipDuration = 12.0;
constexpr double kOmegaRef = 6.0 * units::kRpm;
constexpr double kHookSlow = 3.0 * units::kFeetPerMinute;
constexpr double kHookFast = 1000.0 * units::kFeetPerMinute;  // the driller's nominal ROP after the jump
constexpr double kSwitchSpeed = 3.0 * units::kRpm;
constexpr double kRock = 150.0;  // Pa

enum class TopDrive { kPi, kSoftTorque };

struct StickSlipCase {
  bool absorber = false;
  double ka = 0.0, ca = 0.0;  // (5.80), N·m/rad and N·m·s/rad
  double manipulation_p = 0.0;  // P of (5.77)–(5.78); 0: the hook speed is prescribed
  TopDrive top_drive = TopDrive::kPi;
  double torque_gain_scale = 1.0;  // soft torque kt relative to the tuning rule (0: its plain PI)
};

struct StickSlipRun {
  double switch_time = NAN;  // s, the hook-speed jump
  double stick_s = 0.0;      // time in FrictionPhase::kStick after the jump, s
  int stick_events = 0;      // entries into the stick phase after the jump
  std::vector<double> t, wb;  // 1 ms samples of the bit speed, rad/s

  std::vector<double> BitSpeed(double from, double to) const {
    std::vector<double> w;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= from && t[i] < to) w.push_back(wb[i]);
    }
    return w;
  }
  double Severity(double from, double to = INFINITY) const { return StickSlipSeverity(BitSpeed(from, to)); }
  double Min(double from, double to = INFINITY) const {
    const std::vector<double> w = BitSpeed(from, to);
    return *std::min_element(w.begin(), w.end());
  }
  double Max(double from, double to = INFINITY) const {
    const std::vector<double> w = BitSpeed(from, to);
    return *std::max_element(w.begin(), w.end());
  }
  double Mean(double from, double to = INFINITY) const {
    const std::vector<double> w = BitSpeed(from, to);
    double s = 0;
    for (double x : w) s += x;
    return s / static_cast<double>(w.size());
  }
};

StickSlipRun RunStickSlip(const StickSlipCase& c) {
  model::RigParams rig = ScenarioRig();
  rig.k_absorber = c.ka;
  rig.c_absorber = c.ca;
  model::BitEndOptions bit;
  bit.absorber = c.absorber;
  // Dynamic size: GCC's -Warray-bounds misfires on the fixed-size one-element plant (see
  // stick_slip_mitigation_test.cc).
  const auto plant = model::MakeTorsionalPlant<double>(rig, HundredPipes(model::StringConvention::kPhysical), bit);
  using P = std::decay_t<decltype(plant)>;
  // (5.77)–(5.78) with the scenario's values: vref = the jumped hook speed, ωref = 6 rpm, ε = 150 Pa.
  const WobManipulation<double> manipulation(
      {rig.bit_radius, kRock, rig.xi, kHookFast, kOmegaRef, std::max(1.0, c.manipulation_p)});
  struct Loop {
    const P& plant;
    const StickSlipCase& c;
    const WobManipulation<double>& manipulation;
    double omega_guard;
    PiController<double> pi;
    SoftTorqueController<double> soft;
    StickSlipRun run{};
    bool jumped = false;
    bool was_stuck = false;
    void Exogenous(int64_t, double, P::Input&) {}
    void Sample(int64_t, double t, const P::State& x, P::Input& u) {
      const double wb = x[x.size() - 1], wr = x[3];
      if (!jumped && wb > kSwitchSpeed) {
        jumped = true;
        run.switch_time = t;
      }
      if (!jumped) {
        u.hook_speed = kHookSlow;
      } else if (c.manipulation_p > 0.0) {
        // 5.8.1: the hook speed that makes the drag bit (3.33) carry Wman(ωb) (5.79).
        u.hook_speed = manipulation.HookSpeedFor(manipulation.Evaluate(wb), wb, omega_guard);
      } else {
        u.hook_speed = kHookFast;
      }
      if (c.top_drive == TopDrive::kPi) {
        u.motor_command = pi.Update(kOmegaRef - wr);
      } else {
        const double measured_torque = plant.actuator().Output(x[0], u.motor_command);
        u.motor_command = soft.Update(LoopInput<double>{kOmegaRef, wr, 0.0, measured_torque});
      }
      run.t.push_back(t);
      run.wb.push_back(wb);
    }
    // Every plant step (log_every = 1): the branch of (3.57) that the step integrates.
    void Log(int64_t, double, const P::State& x, const P::Input& u) {
      if (!jumped) return;
      const bool stuck = plant.BitEndAt(x, u).friction.phase == model::FrictionPhase::kStick;
      if (stuck) run.stick_s += kDtStickSlip;
      if (stuck && !was_stuck) ++run.stick_events;
      was_stuck = stuck;
    }
  } loop{plant,
         c,
         manipulation,
         rig.omega_guard,
         PiController<double>({2e4, 2e5, rig.top_drive_torque_max}, kH),
         SoftTorqueController<double>(SoftTorqueTuning(c.torque_gain_scale), kH)};
  loop.run.t.reserve(static_cast<size_t>(kStickSlipDuration / kH) + 2);
  loop.run.wb.reserve(loop.run.t.capacity());
  P::State x = P::State::Zero(plant.num_states());  // at rest, untwisted: the example's initial state
  P::Input u{0.0, kHookSlow, kRock, 0.0, model::BitContact::kOnBottom};
  sim::Simulate(plant, sim::MakeClock(kDtStickSlip, kStickSlipDuration, kH, kDtStickSlip, "9.1.2"), loop, x, u);
  return loop.run;
}

// The unmitigated scenario, shared by the tests below (deterministic, computed once).
const StickSlipRun& Baseline() {
  static const StickSlipRun run = RunStickSlip({});
  return run;
}

TEST_CASE("9.1.2 baseline: the unmitigated scenario sticks repeatedly after the hook-speed jump",
          "[control][closed_loop][stick_slip]") {
  const StickSlipRun& b = Baseline();
  WARN("9.1.2 baseline (PI, no mitigation), 12 s: jump at " << b.switch_time << " s, stick " << b.stick_s
       << " s in " << b.stick_events << " events, severity(2-12 s) " << b.Severity(2.0) << ", max bit speed "
       << b.Max(0.0) / kOmegaRef << " x ref");
  // Measured: jump at 0.252 s, stick 7.8 s in 4 events, severity 2.84, peak 5.7 x the reference.
  // The example reports ~10 events in 30 s; 3 s of stick and 3 events are conservative lower bounds.
  CHECK(b.switch_time == Approx(0.25).margin(0.01));
  CHECK(b.stick_s > 3.0);
  CHECK(b.stick_events >= 3);
  CHECK(b.Severity(2.0) > 2.0);  // a stick phase (ωb = 0) with slip peaks above 2·mean
}

TEST_CASE("9.2.6.1 WOB manipulation (5.76)-(5.79) with P = 2 leaves no stick phase", "[control][closed_loop][stick_slip]") {
  StickSlipCase c;
  c.manipulation_p = 2.0;
  const StickSlipRun m = RunStickSlip(c);
  // The control experiment: P = 1 is "no manipulation" in (5.79), a constant WOB command (the
  // nominal 1372 N) realised through the same hook-speed law. It isolates what the |ωb| term does.
  c.manipulation_p = 1.0;
  const StickSlipRun constant = RunStickSlip(c);
  const StickSlipRun& b = Baseline();
  WARN("9.2.6.1 WOB manipulation P = 2, 12 s: stick " << m.stick_s << " s (" << m.stick_events
       << " events) vs " << b.stick_s << " s unmitigated; severity 2-12 s " << m.Severity(2.0) << ", 6-12 s "
       << m.Severity(6.0) << " (unmitigated " << b.Severity(2.0) << "); min bit speed after 2 s "
       << m.Min(2.0) / kOmegaRef << " x ref; mean 2-12 s " << m.Mean(2.0) / kOmegaRef << " x ref; half range 3-6 s "
       << 0.5 * (m.Max(3, 6) - m.Min(3, 6)) / kOmegaRef << ", 9-12 s " << 0.5 * (m.Max(9, 12) - m.Min(9, 12)) / kOmegaRef
       << " x ref. P = 1 (constant W): stick " << constant.stick_s << " s (" << constant.stick_events
       << " events), severity 6-12 s " << constant.Severity(6.0) << ", min bit speed after 2 s "
       << constant.Min(2.0) / kOmegaRef << " x ref");
  // The thesis's claim: no stick phase at all after the jump (checked at every plant step).
  CHECK(b.stick_s > 3.0);
  CHECK(m.stick_s == 0.0);
  CHECK(m.stick_events == 0);
  // Most of the unmitigated stick comes from the guard ε0 of (3.32): a stopped bit sees
  // W = 2π·Rb·ξ·ε·v/ε0, 60 x the nominal W, whose static limit (3.59) holds it. Any WOB command
  // realised through the hook speed removes that, so even P = 1 nearly stops sticking (measured:
  // one stick of 12.5 ms), but its oscillation does not decay (severity ≈ 1.0 over 6–12 s) and the bit
  // touches 1.7 % of the reference. The |ωb| term of (5.76) is what keeps the bit turning: with
  // P = 2 the bit never falls below 17 % of the reference (measured 0.17 x).
  CHECK(constant.Min(2.0) < 0.05 * kOmegaRef);
  CHECK(m.Min(2.0) > 0.1 * kOmegaRef);
  CHECK(m.Severity(6.0) < 0.8 * constant.Severity(6.0));
  // It tracks the reference on average: the mean over 2–12 s (about 7 periods of the 1.44 s mode)
  // is within 5 % of 6 rpm (measured +0.7 %).
  CHECK(m.Mean(2.0) == Approx(kOmegaRef).epsilon(0.05));
  // But not tightly (Fig. 9.19a shows the bit on the reference): the physical convention leaves the
  // string's first torsional mode almost undamped (C = 0.473 N·m·s/rad), and at ωref (5.79) adds
  // only Rb·μb·KW ≈ +51 N·m·s/rad to the bit friction's slope while the Stribeck term (3.61) takes
  // off Rb·W·|μb'| ≈ 21, so the oscillation that the start-up and the jump excite decays slowly.
  // Measured severity 0.84 over 2–12 s and 0.63 over 6–12 s, against 2.84 unmitigated.
  CHECK(m.Severity(2.0) < 1.0);
  CHECK(m.Severity(2.0) < 0.4 * b.Severity(2.0));
  // ... and it does decay: the range of ωb over 9–12 s is below that of 3–6 s (measured 0.52 and
  // 0.80 x ref half ranges).
  CHECK(m.Max(9, 12) - m.Min(9, 12) < 0.9 * (m.Max(3, 6) - m.Min(3, 6)));
}

TEST_CASE("9.2.6.2 shock sub (5.80)-(5.82): the stick time falls as ka, ca grow (Fig. 9.22)",
          "[control][closed_loop][stick_slip]") {
  const StickSlipRun& b = Baseline();
  // Fig. 9.22's sweep, preceded by smaller values that show where the shock sub starts to act in
  // this scenario (see below).
  struct Setting {
    double ka, ca;
    bool thesis;
  };
  const std::vector<Setting> sweep = {{1, 4, false},      {10, 40, false},    {40, 160, false},  {60, 240, false},
                                      {1e2, 4e2, true},   {1e3, 4e3, true},   {1e4, 4e4, true},  {1e5, 4e5, true},
                                      {1e6, 4e6, true},   {5e6, 2e7, true}};
  std::vector<double> stick;
  for (const Setting& s : sweep) {
    StickSlipCase c;
    c.absorber = true;
    c.ka = s.ka;
    c.ca = s.ca;
    const StickSlipRun r = RunStickSlip(c);
    stick.push_back(r.stick_s);
    WARN("9.2.6.2 ka = " << s.ka << ", ca = " << s.ca << (s.thesis ? " (Fig. 9.22)" : "") << ": stick " << r.stick_s
         << " s in " << r.stick_events << " events (unmitigated " << b.stick_s << " s), severity 2-12 s "
         << r.Severity(2.0));
  }
  auto at = [&](double ka) -> double {
    for (size_t i = 0; i < sweep.size(); ++i) {
      if (sweep[i].ka == ka) return stick[i];
    }
    FAIL("no sweep entry for ka = " << ka);
    return NAN;
  };
  // ka = 1e5, ca = 4e5 shortens the stick time; ka = 1e6, ca = 4e6 removes it.
  CHECK(at(1e5) < b.stick_s);
  CHECK(at(1e6) == 0.0);
  CHECK(at(5e6) == 0.0);
  // Non-increasing as ka and ca grow. Slack: one controller sample (1 ms) of stick.
  for (size_t i = 1; i < stick.size(); ++i) {
    INFO("ka from " << sweep[i - 1].ka << " to " << sweep[i].ka);
    CHECK(stick[i] <= stick[i - 1] + 1e-3);
  }
  // The sweep is not flat: the smallest shock sub barely changes the unmitigated stick time, and
  // the stick time falls to 0 within it. Measured stick, s: 7.80 (ka = 1), 7.63 (10), 7.20 (40),
  // 6.56 (60), then 0 from 1e2 on; unmitigated 7.82.
  CHECK(stick.front() > 0.9 * b.stick_s);
  // Where the thesis and this scenario differ (not asserted; the numbers are in the warnings above):
  // in the thesis ka ≤ 1e4 (Fig. 9.22a–c) does not reduce the stick-slip and 1e5 only starts to;
  // here ka = 1e2, ca = 4e2 already removes the stick phase. In the physical convention the string's
  // own damping is C = 0.473 N·m·s/rad and the bit friction's slope at 6 rpm after the jump is
  // d(Rb·W·μb)/dωb ≈ −124 N·m·s/rad (W ∝ 1/ωb by (3.33), plus the Stribeck term (3.61)), so a ca of a
  // few hundred cancels it (the stick ends between ca = 240 and 400). The thesis's sweep values fit
  // its own convention, where C = G·JP/L = 7.5e3 and a ca of 400 is small; but in that convention
  // this scenario does not stick at all (examples/stick_slip_open_loop.toml).
}

TEST_CASE("5.8.4 soft torque on the top drive reduces the stick time and the severity against the PI",
          "[control][closed_loop][stick_slip]") {
  const StickSlipRun& pi = Baseline();
  StickSlipCase c;
  c.top_drive = TopDrive::kSoftTorque;
  const StickSlipRun soft = RunStickSlip(c);
  // The control experiment: the same controller with kt = 0 is its stiff speed PI (kp = 2.2e4,
  // ki = 9.6e3); it sticks, so the improvement comes from the torque feedback, not the gains.
  c.torque_gain_scale = 0.0;
  const StickSlipRun plain = RunStickSlip(c);
  const SoftTorqueGains<double> g = SoftTorqueTuning();
  WARN("5.8.4 soft torque (kp " << g.kp << ", ki " << g.ki << ", kt " << g.torque_gain << ", whp " << g.high_pass
       << "): stick " << soft.stick_s << " s, severity 2-12 s " << soft.Severity(2.0) << ", 6-12 s "
       << soft.Severity(6.0) << "; PI (2e4, 2e5): stick " << pi.stick_s << " s, severity " << pi.Severity(2.0)
       << "; kt = 0: stick " << plain.stick_s << " s, severity " << plain.Severity(2.0));
  // Measured: soft torque 0 s of stick, severity 0.039 over 2–12 s (0.0036 over 6–12 s); the
  // scenario's PI 7.82 s and 2.84; kt = 0 7.44 s and 2.46.
  CHECK(plain.stick_s > 3.0);
  CHECK(soft.stick_s < 0.1 * pi.stick_s);
  CHECK(soft.stick_s == 0.0);
  CHECK(soft.Severity(2.0) < 0.1 * pi.Severity(2.0));
  // The high-pass keeps the average speed: the bit settles at the reference (5.8.4, "the average
  // rotational speed will still be the same"); over 9–12 s within 1 %.
  CHECK(soft.Mean(9.0) == Approx(kOmegaRef).epsilon(0.01));
}

// ---------------------------------------------------------------------------------------------
// 9.2.5 WOB limiter on the coupled drilling plant (3.35)–(3.36) with the string (3.43).

constexpr double kWmax = 650.0 * units::kPoundForce;  // Appendix A, 2891 N
constexpr double kOmegaMax = 220.0 * units::kRpm;     // Appendix A
constexpr double kDrillRpm = 100.0 * units::kRpm;     // the driller's rotary speed reference
constexpr double kDrillRop = 30.0 * units::kFeetPerMinute;  // the driller's ROP, ramped in over 1 s
constexpr double kDtDrilling = 1e-4;  // no stick band to resolve; the fastest mode is the actuator's 200 rad/s
constexpr double kDrillingDuration = 12.0;

enum class Architecture { kNone, kRop, kRpm, kCombined };

struct DrillingCase {
  Architecture architecture = Architecture::kRop;
  double excess = 3.0;  // the driller's W (3.33) at ROP and 100 rpm, in units of Wmax
  double gain = 0.02;   // g of the incremental limiter
  model::StringConvention convention = model::StringConvention::kPhysical;
  TopDrive top_drive = TopDrive::kSoftTorque;
};

struct DrillingRun {
  std::vector<double> t, wob, hook_ref, rotary_ref, rop, top_speed;
  double rock = 0;
  // Largest W at or after `from`, in units of Wmax.
  double MaxWob(double from) const {
    double m = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= from) m = std::max(m, wob[i] / kWmax);
    }
    return m;
  }
};

DrillingRun RunDrilling(const DrillingCase& c) {
  const model::RigParams rig = ScenarioRig();
  // The BitEnd default (no cutting torque (3.34) on the string), as in 9.1.2: with it, T ∝ 1/ωb
  // adds a negative damping of −T/ωb ≈ −200 N·m·s/rad at 3·Wmax that makes the physical string's
  // first mode grow even without a limiter.
  const auto plant = model::MakeDrillingPlant<double>(rig, HundredPipes(c.convention), model::BitEndOptions{});
  using P = std::decay_t<decltype(plant)>;
  DrillingRun run;
  // (3.33) W = 2π·Rb·ξ·ε·v/ω: the rock stiffness that makes the driller's references give excess·Wmax.
  run.rock = c.excess * kWmax * kDrillRpm / (2.0 * M_PI * rig.bit_radius * rig.xi * kDrillRop);
  // Hook-speed PI: the plant is M·v̇ = −(n·RG/r)·τ + ... (5.31), so the gain is negative; a crossover
  // of 20 rad/s (10x below the actuator's ωn) needs kp = −20·M·r/(n·RG); ki = kp·20/4.
  const model::HookLoad<double> load = plant.hoist().motion().LoadAt(0.0);
  const double force_per_torque = rig.lines * rig.rg / load.drum.radius;
  const double wc = 20.0;
  const double kp_hoist = -wc * load.equivalent_mass / force_per_torque;
  WobLimiterOptions o;
  o.gain = c.gain;
  struct Loop {
    const P& plant;
    const DrillingCase& c;
    DrillingRun& run;
    PiController<double> hoist, top;
    SoftTorqueController<double> soft;
    RopWobLimiter<double> rop_limiter;
    RotarySpeedWobLimiter<double> rpm_limiter;
    CombinedWobLimiter<double> combined;
    std::array<double, P::kSignalNames.size()> signal{};
    void Exogenous(int64_t, double, P::Input&) {}
    void Sample(int64_t, double t, const P::State& x, P::Input& u) {
      plant.EvaluateSignals(x, u, signal.data());
      const double wob = signal[6];             // measured W (ideal sensor)
      const double top_drive_torque = signal[5];
      const DrillingReferences<double> driller{kDrillRop * std::min(1.0, t / 1.0), kDrillRpm};
      DrillingReferences<double> ref = driller;
      switch (c.architecture) {
        case Architecture::kNone: break;
        case Architecture::kRop: ref = rop_limiter.Update(wob, driller); break;
        case Architecture::kRpm: ref = rpm_limiter.Update(wob, driller); break;
        case Architecture::kCombined: ref = combined.Update(wob, driller); break;
      }
      // Drawworks: the static holding torque of (3.19) at W = 0 as feed-forward (as
      // lib/loop/case_loop.h does); the PI's integral takes up W.
      u.drawworks_command = plant.hoist().StaticMotorTorque(x[2], 0.0) + hoist.Update(ref.hook_speed - x[3]);
      u.top_drive_command = c.top_drive == TopDrive::kPi
                                ? top.Update(ref.rotary_speed - x[7])
                                : soft.Update(LoopInput<double>{ref.rotary_speed, x[7], 0.0, top_drive_torque});
      run.t.push_back(t);
      run.wob.push_back(wob);
      run.hook_ref.push_back(ref.hook_speed);
      run.rotary_ref.push_back(ref.rotary_speed);
      run.rop.push_back(driller.hook_speed);
      run.top_speed.push_back(x[7]);
    }
    void Log(int64_t, double, const P::State&, const P::Input&) {}
  } loop{plant,
         c,
         run,
         PiController<double>({kp_hoist, kp_hoist * wc / 4.0, rig.drawworks_torque_max}, kH),
         PiController<double>({2e4, 2e5, rig.top_drive_torque_max}, kH),
         SoftTorqueController<double>(SoftTorqueTuning(), kH),
         RopWobLimiter<double>(o),
         RotarySpeedWobLimiter<double>(o),
         CombinedWobLimiter<double>(o)};
  // The hook at rest at x = 0 holding its load, the bit on bottom, the string turning at 100 rpm untwisted.
  P::State x = P::State::Zero(plant.num_states());
  x.head<4>() = plant.hoist().RestingState(0.0, 0.0);
  x[7] = x[9] = kDrillRpm;
  P::Input u{x[0], 0.0, run.rock, 0.0, 0.0, model::BitContact::kOnBottom};
  sim::Simulate(plant, sim::MakeClock(kDtDrilling, kDrillingDuration, kH, kH, "9.2.5"), loop, x, u);
  return run;
}

// What the three architectures must do on the references, and how far W may exceed Wmax once the
// ROP ramp and the limiter's approach are over.
void CheckArchitecture(const DrillingCase& c, const DrillingRun& r, double settle_from, double tolerance) {
  const double tiny = 1e-9;  // relative: the combined law's v = ROP·σ·ω/ωref rounds to within an ulp of ROP
  bool rpm_untouched = true, rop_untouched = true, rop_never_above = true, rpm_never_below = true;
  bool rop_cut_only_at_max_rpm = true;
  double first_rpm_rise = NAN, first_rpm_max = NAN, first_rop_cut = NAN, first_speed_max = NAN;
  for (size_t i = 0; i < r.t.size(); ++i) {
    rpm_untouched = rpm_untouched && r.rotary_ref[i] == kDrillRpm;
    rop_untouched = rop_untouched && r.hook_ref[i] == r.rop[i];
    rop_never_above = rop_never_above && r.hook_ref[i] <= r.rop[i] * (1 + tiny);
    rpm_never_below = rpm_never_below && r.rotary_ref[i] >= kDrillRpm * (1 - tiny);
    const bool rop_cut = r.hook_ref[i] < r.rop[i] * (1 - tiny);
    const bool at_max = r.rotary_ref[i] >= kOmegaMax * (1 - tiny);
    if (rop_cut && std::isnan(first_rop_cut)) first_rop_cut = r.t[i];
    if (rop_cut && !at_max) rop_cut_only_at_max_rpm = false;
    if (r.rotary_ref[i] > kDrillRpm * (1 + tiny) && std::isnan(first_rpm_rise)) first_rpm_rise = r.t[i];
    if (at_max && std::isnan(first_rpm_max)) first_rpm_max = r.t[i];
    if (r.top_speed[i] >= kOmegaMax * (1 - 1e-3) && std::isnan(first_speed_max)) first_speed_max = r.t[i];
  }
  const double peak = r.MaxWob(0.0), settled = r.MaxWob(settle_from);
  const size_t end = r.t.size() - 1;
  WARN("9.2.5 architecture " << static_cast<int>(c.architecture) << " ("
       << (c.convention == model::StringConvention::kThesis ? "thesis" : "physical") << " convention, "
       << (c.top_drive == TopDrive::kPi ? "PI" : "soft-torque") << " top drive, g = " << c.gain << ", driller's W "
       << c.excess << " x Wmax, rock " << r.rock << " Pa): peak W " << peak << " x Wmax, max W after " << settle_from
       << " s " << settled << " x Wmax; at 12 s W " << r.wob[end] / kWmax << " x, v_ref/ROP " << r.hook_ref[end] / r.rop[end]
       << ", rpm_ref " << r.rotary_ref[end] / units::kRpm << "; first RPM rise " << first_rpm_rise
       << " s, RPM reference at 220 rpm " << first_rpm_max << " s, top drive at 220 rpm " << first_speed_max
       << " s, first ROP cut " << first_rop_cut << " s");
  // After the transient W ≤ Wmax within the tolerance.
  CHECK(settled <= 1.0 + tolerance);
  // At the end W sits at Wmax (it is not held far below it either): within 1 %.
  CHECK(r.wob[end] / kWmax == Approx(1.0).epsilon(0.01));
  switch (c.architecture) {
    case Architecture::kRop:
      // (5.73): only the hook speed is lowered, to ROP/excess by (3.33) (W ∝ v at fixed ω).
      CHECK(rpm_untouched);
      CHECK(rop_never_above);
      CHECK(r.hook_ref[end] / r.rop[end] == Approx(1.0 / c.excess).epsilon(0.01));
      break;
    case Architecture::kRpm:
      // (5.74): only the rotary speed is raised, to excess·ωref by (3.33) (W ∝ 1/ω at fixed v).
      CHECK(rop_untouched);
      CHECK(rpm_never_below);
      CHECK(r.rotary_ref[end] == Approx(c.excess * kDrillRpm).epsilon(0.01));
      break;
    case Architecture::kCombined:
      // (5.75): the RPM first, to 220 rpm; the ROP is cut only while the RPM reference is at 220 rpm,
      // so the RPM reference reaches 220 rpm no later than the first ROP cut (by the law they fall in
      // the same sample: σ passes ωref/ωmax in one update), and it starts rising before.
      REQUIRE(!std::isnan(first_rpm_max));
      REQUIRE(!std::isnan(first_rop_cut));
      CHECK(rpm_never_below);
      CHECK(rop_never_above);
      CHECK(rop_cut_only_at_max_rpm);
      CHECK(first_rpm_rise < first_rop_cut);
      CHECK(first_rpm_max <= first_rop_cut);
      // Steady state: 220 rpm and v = ROP·(ωmax/ωref)/excess, from W ∝ v/ω (3.33).
      CHECK(r.rotary_ref[end] == Approx(kOmegaMax).epsilon(1e-9));
      CHECK(r.hook_ref[end] / r.rop[end] == Approx(kOmegaMax / kDrillRpm / c.excess).epsilon(0.01));
      break;
    case Architecture::kNone: break;
  }
}

TEST_CASE("9.2.5 WOB limiter, thesis convention (3.47), PI loops: W held at 650 lb by each architecture",
          "[control][closed_loop][wob]") {
  // The thesis's own string: C = G·JP/L = 7468 N·m·s/rad couples the bit to the top drive with a lag
  // Ib/C = 0.05 s, and the hook-speed loop's lag is 1/wc = 0.05 s, so g = h/τ = 1e-3/0.05 = 0.02 for
  // all three (wob_limiter.h). With g = 1 the loop of limiter and lagging W oscillates (measured for
  // architecture 1: W still 1.5 x Wmax after 4 s).
  DrillingCase none;
  none.architecture = Architecture::kNone;
  none.convention = model::StringConvention::kThesis;
  none.top_drive = TopDrive::kPi;
  const DrillingRun open = RunDrilling(none);
  // Without a limiter the driller's references give 3 x Wmax (the scenario's premise).
  CHECK(open.MaxWob(4.0) > 2.9);
  for (Architecture a : {Architecture::kRop, Architecture::kRpm, Architecture::kCombined}) {
    DrillingCase c = none;
    c.architecture = a;
    // Architecture 2 can at most multiply ω by ωmax/ωref = 2.2, so its scenario asks for 1.5 x Wmax
    // (150 rpm); architectures 1 and 3 get 3 x Wmax, where 3 must go to 220 rpm and then cut the ROP.
    c.excess = a == Architecture::kRpm ? 1.5 : 3.0;
    // Tolerance after 4 s: measured excess ≤ 4e-5 (once the ROP ramp ends at 1 s the references are
    // held, and the limiter's σ converges geometrically); 0.2 % leaves room for a slower approach.
    CheckArchitecture(c, RunDrilling(c), 4.0, 2e-3);
  }
  // Architecture 2 alone on the 3 x Wmax rock stops at ωmax = 220 rpm, which leaves W = 3·100/220 =
  // 1.36 x Wmax: why (5.75) exists. Within 1 %.
  DrillingCase hard = none;
  hard.architecture = Architecture::kRpm;
  const DrillingRun r = RunDrilling(hard);
  CHECK(r.rotary_ref.back() == Approx(kOmegaMax).epsilon(1e-12));
  CHECK(r.wob.back() / kWmax == Approx(3.0 * kDrillRpm / kOmegaMax).epsilon(0.01));
}

TEST_CASE("9.2.5 WOB limiter, physical convention, soft-torque top drive: W held at 650 lb by each architecture",
          "[control][closed_loop][wob]") {
  // In the physical convention the string's first mode (ω0 = 4.35 rad/s) has C = 0.473 N·m·s/rad
  // of damping and the bit friction with W ∝ 1/ωb adds a little negative damping, so a stiff PI
  // top drive leaves it undamped: every change of the RPM reference makes ωb ring, through zero for
  // the changes (5.74)–(5.75) ask for, and W ∝ 1/ωb (with the guard ε0) then jumps to ~1500 x Wmax (printed below).
  // The soft-torque controller damps that mode (ζ = 1), so it runs the top drive here. The lags:
  // hook-speed loop 1/wc = 0.05 s (g = 0.02 for 1 and 3, whose last actuator is the hook speed); the
  // bit speed follows the soft-torque reference with τ ≈ Ib·kt = 0.46 s (the top drive is a damper
  // 1/kt to the string), so g = 1e-3/0.46 ≈ 0.002 for 2.
  for (Architecture a : {Architecture::kRop, Architecture::kRpm, Architecture::kCombined}) {
    DrillingCase c;
    c.architecture = a;
    c.excess = a == Architecture::kRpm ? 1.5 : 3.0;
    c.gain = a == Architecture::kRpm ? 0.002 : 0.02;
    // Tolerances: 1 and 3 settle after 4 s within 0.11 % (measured), bounded by 0.5 %; 2 is slower
    // (the 0.46 s lag and g = 0.002): measured 1.0101 over 6–8 s and 1.0018 after 8 s, bounded by 1 %.
    if (a == Architecture::kRpm) {
      CheckArchitecture(c, RunDrilling(c), 8.0, 1e-2);
    } else {
      CheckArchitecture(c, RunDrilling(c), 4.0, 5e-3);
    }
  }
  // For the record (not asserted): the stiff PI of the stick-slip scenario on the top drive.
  for (Architecture a : {Architecture::kRpm, Architecture::kCombined}) {
    DrillingCase c;
    c.architecture = a;
    c.excess = a == Architecture::kRpm ? 1.5 : 3.0;
    c.top_drive = TopDrive::kPi;
    const DrillingRun r = RunDrilling(c);
    WARN("9.2.5 architecture " << static_cast<int>(a) << " with the PI top drive (physical convention, g = "
         << c.gain << "): peak W " << r.MaxWob(0.0) << " x Wmax, max W after 4 s " << r.MaxWob(4.0) << " x Wmax");
  }
}

}  // namespace
}  // namespace derrick::control
